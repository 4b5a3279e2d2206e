#!/usr/bin/env python3
# SPDX-License-Identifier: LGPL-2.1-or-later
"""The command-line tools as a newcomer first meets them:

  help    every tool given as TOOL... answers --help on stdout with status 0,
          writing nothing where it runs;
  plugin  a tool started without GST_PLUGIN_PATH finds the build's plugin
          (state-cycles on one volraysrc cycle);
  mounts  volray-server refuses to start, naming the mount and why, for a
          missing file, an unknown dataset and a series without files;
  rtp     rtp-client with only --port decodes the stream of
          pipelines/server-udp.sh (its defaults are that stream's).

Usage: check_tool_cli.py MODE ARGS...  (see main)."""
import os
import re
import socket
import subprocess
import sys
import tempfile
import time


def env_without_plugin_path():
    env = dict(os.environ)
    for k in ("GST_PLUGIN_PATH", "GST_PLUGIN_PATH_1_0"):
        env.pop(k, None)
    return env


def check_help(tools):
    bad = []
    for exe in tools:
        with tempfile.TemporaryDirectory() as cwd:
            r = subprocess.run([exe, "--help"], capture_output=True, text=True, timeout=60, cwd=cwd,
                               env=env_without_plugin_path())
            left = os.listdir(cwd)
        name = os.path.basename(exe)
        if r.returncode != 0:
            bad.append(f"{name} --help: status {r.returncode}: {r.stderr.strip()[:200]}")
        elif "usage" not in r.stdout.lower():
            bad.append(f"{name} --help: no usage on stdout: {r.stdout[:200]!r}")
        if left:
            bad.append(f"{name} --help wrote {left}")
    return bad, f"{len(tools)} tools answer --help"


def check_plugin(state_cycles):
    r = subprocess.run([state_cycles, "--cycles", "1", "--only", "volraysrc"], capture_output=True, text=True,
                       timeout=120, env=env_without_plugin_path())
    sys.stdout.write(r.stdout)
    sys.stderr.write(r.stderr)
    if r.returncode != 0:
        return [f"state-cycles without GST_PLUGIN_PATH: status {r.returncode}"], ""
    return [], "the build's plugin found without GST_PLUGIN_PATH"


def check_mounts(server):
    bad = []
    cases = [("head=/nonexistent/head.nii.gz", "mount /head: no volume file /nonexistent/head.nii.gz"),
             ("x=dataset:no-such-set", 'mount /x: no built-in dataset "no-such-set"'),
             ("no-such-set", 'mount /no-such-set: no built-in dataset "no-such-set"'),
             ("ts=/nonexistent/t%03d.nii", "mount /ts: /nonexistent/t%03d.nii: no file of the series")]
    for arg, expected in cases:
        r = subprocess.run([server, "--port", "0", "--status", "0", "ok=dataset:sphere", arg], capture_output=True,
                           text=True, timeout=60)
        if r.returncode != 1 or expected not in r.stderr or "rtsp://" in r.stderr:
            bad.append(f"volray-server {arg}: status {r.returncode}, {r.stderr.strip()[:300]!r}")
    return bad, f"volray-server refuses {len(cases)} bad mounts"


def free_port_block(n):
    """A port p with p..p+n free for UDP on loopback (as far as binding tells)."""
    for _ in range(50):
        s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        s.bind(("127.0.0.1", 0))
        p = s.getsockname()[1]
        s.close()
        if p + n >= 65536:
            continue
        socks = []
        try:
            for q in range(p, p + n + 1):
                t = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
                socks.append(t)
                t.bind(("127.0.0.1", q))
            return p
        except OSError:
            pass
        finally:
            for t in socks:
                t.close()
    raise RuntimeError("no block of free UDP ports")


def check_rtp(source_root, build_root, client):
    port = free_port_block(10)
    env = dict(os.environ, BUILD_DIR=build_root, WIDTH="128", HEIGHT="96", VOLRAY_OPTS="dataset-size=32", STATUS="0")
    server = subprocess.Popen(["sh", os.path.join(source_root, "pipelines", "server-udp.sh"), "127.0.0.1", str(port)],
                              stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, env=env)
    try:
        time.sleep(0.5)
        r = subprocess.run([client, "--port", str(port), "--frames", "3"], capture_output=True, text=True,
                           timeout=60)
    finally:
        server.terminate()
        out, _ = server.communicate(timeout=30)
    sys.stderr.write(r.stderr)
    m = re.search(r"rtp-client: (\d+) frames decoded", r.stderr)
    if r.returncode != 0 or not m or int(m.group(1)) < 3:
        return [f"rtp-client with its defaults: status {r.returncode}, {m and m.group(0)}; server said:\n{out}"], ""
    return [], f"rtp-client's defaults decode server-udp.sh's stream ({m.group(1)} frames)"


def main():
    mode = sys.argv[1]
    # Executables come relative to the build directory; the checks run elsewhere.
    args = [os.path.abspath(a) for a in sys.argv[2:]]
    if mode == "help":
        bad, ok = check_help(args)
    elif mode == "plugin":
        bad, ok = check_plugin(args[0])
    elif mode == "mounts":
        bad, ok = check_mounts(args[0])
    elif mode == "rtp":
        bad, ok = check_rtp(*args)
    else:
        print(f"unknown mode {mode}")
        return 2
    if bad:
        print("FAILED:", *bad, sep="\n  ")
        return 1
    print(f"ok: {ok}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
