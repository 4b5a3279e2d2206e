#!/usr/bin/env python3
# SPDX-License-Identifier: LGPL-2.1-or-later
"""The session scripts end to end: pipelines/server-*.sh and client-*.sh run
as subprocesses, as a user starts them, for a few seconds.

  udp  on 127.0.0.1, free ports: the client writes frames (PNGs), the server's
       balanceenc-frame messages name "twcc" as the source of the estimate.
  tcp  through a rate limit: the server in a network namespace, the client in
       a second one, a veth pair between them and tc tbf on the server's end
       (server -> client); the client writes frames, the estimate comes from
       "tcp" (TCP_INFO) and the last ones are within bounds of the link rate.
       TCP has to fill a link to measure it, so this needs the namespaces
       (unshare, nsenter, ip, tc, root): exit 77 without them.

Both assert that no process reported an error and that each stopped cleanly
on SIGINT.  Waits are on counts (frames, messages) with generous timeouts, not
on the machine's speed.  Exit status: 0 passed, 1 failed, 77 skipped.

  test_session_scripts.py udp|tcp [--rate B/s] [--size WxH] [--frames N] [--keep DIR]
Environment: BALANCE_SOURCE_ROOT, BALANCE_BUILD_ROOT (set by meson).
"""
import argparse
import os
import re
import shutil
import signal
import socket
import statistics
import subprocess
import sys
import tempfile
import time

SKIP = 77
TIMEOUT_S = 90  # for the counts below; a loaded 2-core machine needs ~15 s

SRC = os.environ.get("BALANCE_SOURCE_ROOT", os.path.join(os.path.dirname(__file__), "..", "..", ".."))
BUILD = os.environ.get("BALANCE_BUILD_ROOT", os.path.join(SRC, "build"))
PIPELINES = os.path.join(SRC, "pipelines")


def skip(why):
    print("SKIP: " + why)
    sys.exit(SKIP)


def bindable(port, kind):
    s = socket.socket(socket.AF_INET, kind)
    try:
        s.bind(("127.0.0.1", port))
        return True
    except OSError:
        return False
    finally:
        s.close()


def free_base(offsets, kinds):
    """A base port whose base + offsets are all free (as tests/check/remote's
    free_port: free a moment ago), from the kernel's ephemeral choices."""
    for _ in range(200):
        s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        s.bind(("127.0.0.1", 0))
        base = s.getsockname()[1]
        s.close()
        if base + max(offsets) > 65535:
            continue
        if all(bindable(base + o, k) for o in offsets for k in kinds):
            return base
    raise RuntimeError("no free block of ports")


def field(line, name):
    m = re.search(r"[ ,]" + re.escape(name) + r"=\([a-z0-9]+\)([^,;]+)", line)
    return m.group(1).strip('"') if m else None


class Proc:
    """A script as a subprocess, its output in files under `tmp`."""

    def __init__(self, name, argv, env, tmp, prefix=()):
        self.name = name
        self.out_path = os.path.join(tmp, name + ".out")
        self.err_path = os.path.join(tmp, name + ".err")
        self.out = open(self.out_path, "w")
        self.err = open(self.err_path, "w")
        # A process group of its own: SIGINT reaches the program the script execs.
        self.p = subprocess.Popen(list(prefix) + argv, env=env, stdout=self.out, stderr=self.err,
                                  start_new_session=True)

    def alive(self):
        return self.p.poll() is None

    def stop(self):
        """SIGINT as Ctrl-C; the exit status (None if it had to be killed)."""
        if self.alive():
            os.killpg(self.p.pid, signal.SIGINT)
            try:
                self.p.wait(timeout=20)
            except subprocess.TimeoutExpired:
                os.killpg(self.p.pid, signal.SIGKILL)
                self.p.wait()
                self.close()
                return None
        self.close()
        return self.p.returncode

    def close(self):
        self.out.close()
        self.err.close()

    def text(self, which="out"):
        with open(self.out_path if which == "out" else self.err_path, errors="replace") as f:
            return f.read()


def frame_messages(proc):
    return [l for l in proc.text().splitlines() if l.startswith("balanceenc-frame")]


def pngs(out_dir):
    return len([f for f in os.listdir(out_dir) if f.endswith(".png")]) if os.path.isdir(out_dir) else 0


def orbit_file(tmp):
    """A camera path that keeps turning for 10 minutes (tests/data/orbit.cam
    stops after 8 s); docs/user/volumes.md has the format."""
    path = os.path.join(tmp, "orbit.cam")
    with open(path, "w") as f:
        for i in range(301):
            f.write("%d %d %d 2.0\n" % (2 * i, 60 * i, 20 + (10 if i % 2 else -10)))
    return path


def session_env(tmp, size, extra=None):
    env = dict(os.environ)
    for k in ("DISPLAY", "WAYLAND_DISPLAY"):
        env.pop(k, None)  # frames as PNGs, never a window
    env.update({
        "BUILD_DIR": BUILD,
        "WIDTH": size.split("x")[0], "HEIGHT": size.split("x")[1], "FPS": "20",
        # Every frame a new view, as a user who keeps moving: refined frames,
        # not repeats of a finished one.
        "VOLRAY_OPTS": "dataset-size=32 camera-path=" + orbit_file(tmp),
        "OUT_DIR": os.path.join(tmp, "frames"),
        "FRAME_MESSAGES": "1", "STATUS": "0", "LATENCY_MESSAGES": "0",
    })
    env.update(extra or {})
    return env


def wait_for(cond, procs, timeout=TIMEOUT_S):
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if cond():
            return True
        if not all(p.alive() for p in procs):
            return False
        time.sleep(0.2)
    return False


def finish(procs, failures):
    for p in procs:
        rc = p.stop()
        if rc != 0:
            failures.append("%s exited with %s" % (p.name, rc))
        # gst-launch's "ERROR: from element", the programs' "error from", GLib's
        # criticals; stdout holds the frame messages (with error-* fields).
        for line in p.text("err").splitlines():
            if re.search(r"ERROR: |\berror from\b|: error\b|CRITICAL|assertion", line):
                failures.append("%s: %s" % (p.name, line.strip()))
                break


def report(failures, procs, summary):
    print(summary)
    if failures:
        for f in failures:
            print("FAIL: " + f)
        for p in procs:
            print("--- %s stderr (tail)" % p.name)
            print("\n".join(p.text("err").splitlines()[-15:]))
        return 1
    print("PASS")
    return 0


def run_udp(args, tmp):
    base = free_base([0, 1, 5, 10], [socket.SOCK_DGRAM])
    env = session_env(tmp, args.size)
    client = Proc("client-udp", [os.path.join(PIPELINES, "client-udp.sh"), "127.0.0.1", str(base)], env, tmp)
    time.sleep(0.3)  # listening before the first key frame goes out
    server = Proc("server-udp", [os.path.join(PIPELINES, "server-udp.sh"), "127.0.0.1", str(base)], env, tmp)
    procs = [client, server]
    out_dir = env["OUT_DIR"]

    def enough():
        twcc = [m for m in frame_messages(server) if field(m, "bandwidth-source") == "twcc"]
        return len(twcc) >= args.frames and pngs(out_dir) >= args.frames

    ok = wait_for(enough, procs)
    finish(procs, failures := [])
    msgs = frame_messages(server)
    twcc = [m for m in msgs if field(m, "bandwidth-source") == "twcc"]
    if not ok:
        failures.append("not %d frames at the client and %d planned with TWCC within %d s" %
                        (args.frames, args.frames, TIMEOUT_S))
    rtcp = max([int(field(m, "rtcp-reports") or 0) for m in msgs] or [0])
    if rtcp == 0:
        failures.append("no RTCP receiver report reached balanceenc")
    last = twcc[-1] if twcc else ""
    return report(failures, procs,
                  "udp: %d frames sent, %d planned with TWCC, %d RTCP reports, %d PNGs at the client; last "
                  "estimate %s B/s, latency estimate %s s" %
                  (len(msgs), len(twcc), rtcp, pngs(out_dir), field(last, "bandwidth"),
                   field(last, "latency-estimate")))


def netns_available():
    for tool in ("unshare", "nsenter", "ip", "tc"):
        if shutil.which(tool) is None:
            return "%s not found" % tool
    r = subprocess.run(["unshare", "-n", "ip", "link", "set", "lo", "up"], capture_output=True)
    if r.returncode != 0:
        return "cannot create a network namespace: " + r.stderr.decode(errors="replace").strip()
    return None


def sh(*argv):
    subprocess.run(list(argv), check=True, capture_output=True)


def run_tcp(args, tmp):
    """Runs inside `unshare -n` (see main): this namespace is the server's."""
    inner = subprocess.Popen(["unshare", "-n", "sleep", "600"])  # the client's namespace
    try:
        time.sleep(0.2)
        pid = str(inner.pid)
        ns = ["nsenter", "-t", pid, "-n"]
        sh("ip", "link", "set", "lo", "up")
        sh("ip", "link", "add", "bs0", "type", "veth", "peer", "name", "bs1", "netns", pid)
        sh("ip", "addr", "add", "192.0.2.1/30", "dev", "bs0")  # TEST-NET-1, these namespaces only
        sh("ip", "link", "set", "bs0", "up")
        sh(*ns, "ip", "link", "set", "lo", "up")
        sh(*ns, "ip", "addr", "add", "192.0.2.2/30", "dev", "bs1")
        sh(*ns, "ip", "link", "set", "bs1", "up")
        rate = int(args.rate)
        # A small bucket (2 ms of the rate, at least two packets): the link
        # spreads a frame instead of passing its head at line rate.
        burst = max(3000, rate // 500)
        tbf = ["tc", "qdisc", "replace", "dev", "bs0", "root", "tbf", "rate", "%dbit" % (rate * 8),
               "burst", str(burst), "latency", "400ms"]
        if args.peakrate:  # no burst above the rate (eval-bench's link): a pacer
            tbf += ["peakrate", "%dbit" % int(rate * 8 * 1.02), "mtu", "1600"]
        sh(*tbf)
        env = session_env(tmp, args.size)
        server = Proc("server-tcp", [os.path.join(PIPELINES, "server-tcp.sh"), "0.0.0.0", "5000"], env, tmp)
        # The server listens once PLAYING; tcpclientsrc gives up on a refused connect.
        listening = wait_for(lambda: "listening" in server.text("err"), [server], 30)
        time.sleep(0.5)
        client = Proc("client-tcp", [os.path.join(PIPELINES, "client-tcp.sh"), "192.0.2.1", "5000"], env, tmp,
                      prefix=ns)
        # The client stops first: a server stopping first closes the socket, the
        # client's gst-launch ends on that EOS and removes its SIGINT handler, and
        # the SIGINT then arriving kills it (exit -2).
        procs = [client, server]
        out_dir = env["OUT_DIR"]

        def tcp_frames():
            return [m for m in frame_messages(server) if field(m, "bandwidth-source") == "tcp"]

        ok = listening and wait_for(lambda: len(tcp_frames()) >= args.frames and pngs(out_dir) >= 10, procs)
        finish(procs, failures := [])
        stats = subprocess.run(["tc", "-s", "qdisc", "show", "dev", "bs0"], capture_output=True, text=True).stdout
    finally:
        inner.kill()
        inner.wait()
    msgs = frame_messages(server)
    tcp = [m for m in msgs if field(m, "bandwidth-source") == "tcp"]
    if not ok:
        failures.append("not %d frames planned with the TCP estimate and 10 at the client within %d s" %
                        (args.frames, TIMEOUT_S))
    last = [float(field(m, "bandwidth")) for m in tcp[-10:]]
    med = statistics.median(last) if last else 0.0
    # The estimate is TCP's payload delivery rate; tbf counts whole Ethernet
    # frames (1448 of 1514 bytes are payload).
    payload = rate * 1448.0 / 1514.0
    lo, hi = args.low * payload, args.high * payload
    if last and not (lo <= med <= hi):
        failures.append("median estimate of the last %d frames %.3g B/s, not within [%.3g, %.3g] for a "
                        "%.3g B/s link" % (len(last), med, lo, hi, rate))
    lat = [float(field(m, "frame-latency")) for m in tcp[-10:]]
    summary = ("tcp through tbf %d B/s (payload %.3g B/s): %d frames sent, %d planned with the TCP estimate, "
               "%d PNGs at the client; last 10 estimates %s B/s (median %.3g, %.2f of the payload rate); "
               "frame latency (est.) %s s\n%s" %
               (rate, payload, len(msgs), len(tcp), pngs(out_dir), " ".join("%.3g" % b for b in last), med,
                med / payload if payload else 0, " ".join("%.3f" % x for x in lat), stats.strip()))
    return report(failures, procs, summary)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("transport", choices=["udp", "tcp"])
    ap.add_argument("--rate", type=float, default=300e3, help="tcp: the tbf rate, bytes/s (default 300e3)")
    ap.add_argument("--low", type=float, default=0.7, help="tcp: least estimate / payload rate (0.7)")
    ap.add_argument("--high", type=float, default=1.3, help="tcp: largest estimate / payload rate (1.3)")
    ap.add_argument("--frames", type=int, default=30, help="frames to wait for (30)")
    ap.add_argument("--peakrate", action="store_true", help="tcp: tbf with peakrate 1.02 x rate (no bursts)")
    ap.add_argument("--size", default="320x192", help="frame size WxH (320x192)")
    ap.add_argument("--keep", help="keep the outputs in this directory")
    ap.add_argument("--in-netns", action="store_true", help=argparse.SUPPRESS)
    args = ap.parse_args()
    for prog in ("tools/rtp-server/rtp-server", "tools/rtp-client/rtp-client", "gst/libgstbalance.so",
                 "gst/libgstvolray.so"):
        if not os.path.exists(os.path.join(BUILD, prog)):
            skip("%s is not built" % prog)
    for el in ("rtpbin", "rtprtxsend", "rtprtxreceive", "rtpstreampay", "tcpserversink", "pngenc"):
        if subprocess.run(["gst-inspect-1.0", "--exists", el]).returncode != 0:
            skip("GStreamer element %s is not installed" % el)
    tmp = args.keep or tempfile.mkdtemp(prefix="session-scripts-")
    os.makedirs(tmp, exist_ok=True)
    try:
        if args.transport == "udp":
            return run_udp(args, tmp)
        if args.in_netns:
            return run_tcp(args, tmp)
        why = netns_available()
        if why:
            skip(why)
        argv = [sys.executable, os.path.abspath(__file__)] + sys.argv[1:] + ["--in-netns", "--keep", tmp]
        return subprocess.run(["unshare", "-n"] + argv).returncode
    finally:
        if not args.keep and not args.in_netns:
            shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    sys.exit(main())
