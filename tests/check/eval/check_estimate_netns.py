#!/usr/bin/env python3
# SPDX-License-Identifier: LGPL-2.1-or-later
"""The TWCC estimate's bounds over a kernel link: tools/rtp-server in one
network namespace, tools/rtp-client in another, a veth pair between them
shaped by tc tbf on the server side (as eval-bench's netns link, at MTU 1500
for rtpbalancepay's 1400-byte packets).  balanceenc starts 4x too high; the
estimate of each balanceenc-frame message (rtp-server --print-frames) from
1 s on must be within 0.5 .. 2 of the link's payload rate for 95 % of the
frames, and from 4 s on within 30 % of it at the median and for 90 % of the
frames (tests/check/steer/test_twcc_loopback.cpp has the same bounds on
balanceshaper), in every case (ASSERT).
Cases: 60 kB/s with volraysrc steered by balanceenc (a flood of minimal
frames without the payloader's pacing) and 2 MB/s, wider
than a 0.45 MB/s stream; each with an idle receiver, with a busy one (the
client pinned to the last core, sharing it with one `while :; do :; done`
shell loop per core at nice 0 for the whole run, the server on the other
cores: the receiver is loaded, not the sender) and on a loaded machine (the
same loops, nothing pinned: the sender's renderer is starved too, and its
stream falls below the link).

Usage: check_estimate_netns.py RTP_SERVER RTP_CLIENT [--case NAME ...] [--seconds S] [--print]
Skipped (77) where namespaces cannot be made (not root, no iproute2, no veth
or tbf).  With --print, every case's estimate / payload rate per 0.5 s and
the figures of docs/results/bandwidth.md."""
import argparse
import os
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import time

SERVER, CLIENT = "192.0.2.1", "192.0.2.2"
MTU = 1500
# tbf counts what goes on the wire, TWCC (and so the estimate) the RTP
# payload: rtpbalancepay mtu=1400 packets carry 1380 payload bytes (its
# 20-byte packet and 16-byte chunk headers included) of 1442 on the wire
# (RTP header, TWCC extension, UDP, IP, Ethernet: 62 bytes).  A stream of
# minimal frames (one packet of some 60 bytes each) gets half the link's
# rate as payload, so the reference is the payload rate of the packets sent:
# the link's rate x payload / wire bytes over the last 20 frames.
PACKET_PAYLOAD, HEADERS, PAY_HEADERS = 1380, 62, 36
WINDOW = 20


def payload_share(frame_bytes):
    payload = wire = 0.0
    for b in frame_bytes:
        packets = max(1, -(-b // (PACKET_PAYLOAD - PAY_HEADERS)))
        p = b + PAY_HEADERS * packets
        payload += p
        wire += p + HEADERS * packets
    return payload / wire if wire else PACKET_PAYLOAD / (PACKET_PAYLOAD + HEADERS)

CASES = {
    "slow-idle": (60000, "volray", None),
    "slow-busy": (60000, "volray", "receiver"),
    "slow-loaded": (60000, "volray", "machine"),
    "wide-idle": (2000000, "snow", None),
    "wide-busy": (2000000, "snow", "receiver"),
    "wide-loaded": (2000000, "snow", "machine"),
}
# What is asserted per case: (share of the frames from 1 s on within lo .. hi,
# lo, hi, largest median error from 4 s on, share of the frames from 4 s on
# within 30 %): the bounds of the loopback test.  The busy receiver reads in
# batches, every 3.75 ms on its shared core, and its datagrams sit in the
# socket for up to 11 ms; rtp-client reports the kernel's arrival times
# (tools/common/kernel_receive_time.h), without which (--read-time, in
# ESTIMATE_NETNS_CLIENT_ARGS) a 2 MB/s frame read as up to 1.4-1.6 times the
# link and only 69-97 % of the frames from 4 s on were within 30 %
# (docs/results/bandwidth.md).
ASSERT = {
    "slow-idle": (0.95, 0.5, 2.0, 0.3, 0.9),
    "slow-busy": (0.95, 0.5, 2.0, 0.3, 0.9),
    "slow-loaded": (0.95, 0.5, 2.0, 0.3, 0.9),
    "wide-idle": (0.95, 0.5, 2.0, 0.3, 0.9),
    "wide-busy": (0.95, 0.5, 2.0, 0.3, 0.9),
    "wide-loaded": (0.95, 0.5, 2.0, 0.3, 0.9),
}


def run(cmd):
    return subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


class Link:
    def __init__(self):
        pid = os.getpid()
        self.s, self.c = f"est-s-{pid}", f"est-c-{pid}"
        self.made = []

    def make(self):
        for ns in (self.s, self.c):
            r = run(["ip", "netns", "add", ns])
            if r.returncode != 0:
                return r.stderr.strip()
            self.made.append(ns)
        steps = [
            ["ip", "-n", self.s, "link", "add", "est0", "type", "veth", "peer", "name", "est1", "netns", self.c],
            ["ip", "-n", self.s, "addr", "add", SERVER + "/30", "dev", "est0"],
            ["ip", "-n", self.c, "addr", "add", CLIENT + "/30", "dev", "est1"],
            ["ip", "-n", self.s, "link", "set", "lo", "up"],
            ["ip", "-n", self.c, "link", "set", "lo", "up"],
            ["ip", "-n", self.s, "link", "set", "est0", "mtu", str(MTU), "up"],
            ["ip", "-n", self.c, "link", "set", "est1", "mtu", str(MTU), "up"],
        ]
        for cmd in steps:
            r = run(cmd)
            if r.returncode != 0:
                return r.stderr.strip()
        return None

    def shape(self, rate):
        # eval-bench's tbf (tools/eval-bench/netns_link.cpp): a bucket of two
        # packets or 0.2 ms at the rate, no peak rate, a 2 s queue.
        burst = max(2 * (MTU + 14), int(rate * 0.0002))
        # A fresh qdisc per case: `replace` with the same rate keeps the queue,
        # and up to 2 s of the last case's packets in it reached the next
        # case's client, whose TWCC feedback on them the new server then read
        # (at 60 kB/s: 8 times the link for seconds, in 2 of 27 runs).
        run(["tc", "-n", self.s, "qdisc", "del", "dev", "est0", "root"])
        r = run(["tc", "-n", self.s, "qdisc", "replace", "dev", "est0", "root", "tbf", "rate", f"{int(rate * 8)}bit",
                 "burst", str(burst), "mtu", str(MTU + 14), "latency", "2s"])
        return None if r.returncode == 0 else r.stderr.strip()

    def remove(self):
        for ns in self.made:
            run(["ip", "netns", "delete", ns])
        self.made = []


def source(kind, rate, path):
    pay = " ! rtpbalancepay pt=96 mtu=1400"
    if kind == "volray":
        return (f"volraysrc is-live=true dataset-size=16 camera-path={path} "
                f"! video/x-raw,width=64,height=48,framerate=20/1 "
                f"! balanceenc name=enc quality=0 latency=50 bandwidth={4 * rate}" + pay)
    return ("videotestsrc is-live=true pattern=snow ! video/x-raw,format=RGBA,width=256,height=150,framerate=20/1 "
            f"! balanceenc name=enc quality=50 bandwidth={4 * rate}" + pay)


def run_case(link, exes, name, seconds, path):
    rate, kind, load = CASES[name]
    err = link.shape(rate)
    if err:
        return None, err
    # The client's RTCP (its TWCC feedback) as the session tools send it for
    # T = 50 ms: at least every T / 4, within an RTCP budget of 5 % of 2 MB/s
    # (16 Mbit/s).  The server's own RTCP (sender reports, which serve the
    # round trip only) at rtp-server's default interval of 100 ms: it shares
    # the shaped link with the stream, and every 12 ms it took 18 % of the
    # 60 kB/s link (tc's counters less the packets TWCC reported: 750 of 1520
    # packets, 94 of 526 kB; at 100 ms 99 of 738 packets, 13 of 528 kB).
    common = ["--no-rtx", "--bandwidth", "16000000"]
    # A busy receiver: the client's core shared with spinning shell loops,
    # the server's cores left alone (the sender is not what is loaded).
    cores = sorted(os.sched_getaffinity(0))
    pin_client, pin_server = [], []
    if load == "receiver" and len(cores) > 1 and shutil.which("taskset"):
        pin_client = ["taskset", "-c", str(cores[-1])]
        pin_server = ["taskset", "-c", ",".join(str(c) for c in cores[:-1])]
    hogs = []
    if load:
        for _ in range(len(cores)):
            hogs.append(subprocess.Popen(pin_client + ["ip", "netns", "exec", link.c, "sh", "-c", "while :; do :; done"]))
    # The logs of both ends (e.g. with GST_DEBUG=balancelink:7 for the
    # estimator's reports); the client's options may be added to (e.g.
    # --read-time, to compare with udpsrc's own arrival times).
    log_dir = os.environ.get("ESTIMATE_NETNS_LOG_DIR")
    client_log = open(os.path.join(log_dir, name + ".client.log"), "w") if log_dir else subprocess.DEVNULL
    client = subprocess.Popen(pin_client + ["ip", "netns", "exec", link.c, exes[1], "--host", SERVER, "-p", "5000",
                                            "-o", "fake", "--rtcp-min-interval", "12"] + common +
                              os.environ.get("ESTIMATE_NETNS_CLIENT_ARGS", "").split(),
                              stdout=subprocess.DEVNULL, stderr=client_log)
    if client_log is not subprocess.DEVNULL:
        client_log.close()
    time.sleep(0.5)
    log = open(os.path.join(log_dir, name + ".log"), "w") if log_dir else subprocess.DEVNULL
    server = subprocess.Popen(pin_server + ["ip", "netns", "exec", link.s, exes[0], "--host", CLIENT, "-p", "5000",
                                            "--status", "0", "--print-frames", "-s", source(kind, rate, path)] + common,
                              stdout=subprocess.PIPE, stderr=log, text=True)
    if log is not subprocess.DEVNULL:
        log.close()
    start = time.monotonic()
    frames = []  # (seconds since the server started, estimate B/s)
    os.set_blocking(server.stdout.fileno(), False)
    buf = ""
    while time.monotonic() - start < seconds + 1.0:
        try:
            chunk = server.stdout.read()
        except (BlockingIOError, TypeError):
            chunk = None
        if chunk:
            buf += chunk
            lines = buf.split("\n")
            buf = lines.pop()
            now = time.monotonic() - start
            for line in lines:
                m = re.search(r"bandwidth=\(double\)([0-9.e+-]+)", line)
                n = re.search(r"[ ,]bytes=\(guint64\)([0-9]+)", line)
                if m and n and line.startswith("balanceenc-frame"):
                    frames.append((now, float(m.group(1)), int(n.group(1))))
        elif server.poll() is not None:
            break
        else:
            time.sleep(0.005)
    for p in [server, client] + hogs:
        if p.poll() is None:
            p.send_signal(signal.SIGINT if p in (server, client) else signal.SIGTERM)
    for p in [server, client] + hogs:
        try:
            p.wait(timeout=5)
        except subprocess.TimeoutExpired:
            p.kill()
            p.wait()
    # The first frame message marks the stream's start, as PLAYING does in the loopback test.
    if not frames:
        return None, "no frame messages"
    t0 = frames[0][0]
    sizes = [b for _, _, b in frames]
    return [(t - t0, bw / (rate * payload_share(sizes[max(0, i - WINDOW + 1):i + 1])))
            for i, (t, bw, _) in enumerate(frames)], None


def bounds(series, lo=0.5, hi=2.0):
    after1 = [x for t, x in series if t >= 1.0]
    err4 = sorted(abs(x - 1.0) for t, x in series if t >= 4.0)
    if not after1 or not err4:
        return None
    return {
        "frames": len(after1),
        "min1": min(after1),
        "max1": max(after1),
        "in1": sum(1 for x in after1 if 0.5 <= x <= 2.0) / len(after1),
        "in_asserted": sum(1 for x in after1 if lo <= x <= hi) / len(after1),
        "med4": err4[len(err4) // 2],
        "max4": err4[-1],
        "in4": sum(1 for e in err4 if e <= 0.3) / len(err4),
    }


def per_half_second(series):
    out, t_end, cur = [], 0.5, []
    for t, x in series:
        while t >= t_end:
            out.append(sorted(cur)[len(cur) // 2] if cur else None)
            cur, t_end = [], t_end + 0.5
        cur.append(x)
    if cur:
        out.append(sorted(cur)[len(cur) // 2])
    return " ".join("-" if v is None else f"{v:.2f}" for v in out)


def run_and_judge(link, a, name, path):
    """One run of a case: what it missed of its bounds (empty: none)."""
    series, err = run_case(link, (a.server, a.client), name, a.seconds, path)
    if err:
        return [f"{name}: {err}"]
    share1, lo, hi, med4, share4 = ASSERT[name]
    b = bounds(series, lo, hi)
    if b is None:
        return [f"{name}: the run ended after {len(series)} frames"]
    if a.print:
        print(f"{name}: estimate / payload rate, median per 0.5 s: {per_half_second(series)}")
    print(f"{name}: {b['frames']} frames from 1 s: min {b['min1']:.2f} max {b['max1']:.2f}, "
          f"{100 * b['in1']:.1f} % within 0.5 .. 2; from 4 s: median error {100 * b['med4']:.1f} %, "
          f"largest {100 * b['max4']:.1f} %, {100 * b['in4']:.1f} % within 30 %")
    misses = []
    if b["in_asserted"] < share1:
        misses.append(f"{name}: {100 * b['in_asserted']:.1f} % of the frames from 1 s on within {lo:.2f} .. {hi:.2f}")
    if b["med4"] > med4 or b["in4"] < share4:
        misses.append(f"{name}: from 4 s on median error {100 * b['med4']:.1f} %, {100 * b['in4']:.1f} % within 30 %")
    return misses


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("server")
    ap.add_argument("client")
    ap.add_argument("--case", action="append", choices=sorted(CASES))
    ap.add_argument("--seconds", type=float, default=8.0)
    ap.add_argument("--print", action="store_true")
    a = ap.parse_args()
    if os.geteuid() != 0:
        print("skipped: not root (network namespaces)")
        return 77
    link = Link()
    err = link.make()
    if err:
        link.remove()
        print(f"skipped: network namespaces unavailable ({err})")
        return 77
    fd, path = tempfile.mkstemp(prefix="estimate-netns-path-")
    os.write(fd, b"0 0 20 2\n60 2160 20 2\n")
    os.close(fd)
    bad = []
    try:
        err = link.shape(1e6)
        if err:
            print(f"skipped: tc tbf unavailable ({err})")
            return 77
        for name in a.case or list(CASES):
            # A case that misses its bounds runs once more, and both runs are
            # printed: the link is a kernel one on a shared machine, and a run
            # of 8 s now and then meets a scheduling pattern that none of the
            # rules describes (docs/results/bandwidth.md, "Pacing and the
            # estimate's bounds").  Two misses in a row fail.
            for attempt in (1, 2):
                misses = run_and_judge(link, a, name, path)
                if not misses:
                    break
                print(f"{name}: run {attempt} missed: " + "; ".join(misses))
            bad.extend(misses)
    finally:
        link.remove()
        os.unlink(path)
    for line in bad:
        print("FAIL " + line)
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
