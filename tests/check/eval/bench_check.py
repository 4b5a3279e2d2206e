# SPDX-License-Identifier: LGPL-2.1-or-later
"""What the eval-bench checks (check_*.py beside this file) share: running the
bench with a time limit, finding the network namespaces it left behind, the
numbers of a configuration row, that its frames are their requests' answers,
and the verdict line."""
import math
import os
import subprocess
import sys

# The figures every available configuration row has (results.json).
FIELDS = ["ms_ssim", "psnr", "sigma_r", "render_s", "transfer_s", "within_target", "latency_s", "bytes"]


def namespaces_left(pid):
    """The bench's network namespaces (named ...-PID) still there."""
    if not os.path.isdir("/run/netns"):
        return []
    return [n for n in os.listdir("/run/netns") if n.endswith(f"-{pid}")]


def run_bench(exe, args, timeout):
    """eval-bench ARGS, its output passed on.  Returns (status, pid); status
    None when it ran past `timeout` seconds (it is then stopped with SIGTERM,
    on which it deletes its namespaces)."""
    proc = subprocess.Popen([exe] + args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    status = None
    try:
        stdout, stderr = proc.communicate(timeout=timeout)
        status = proc.returncode
    except subprocess.TimeoutExpired:
        proc.terminate()
        stdout, stderr = proc.communicate()
    sys.stdout.write(stdout)
    sys.stderr.write(stderr)
    return status, proc.pid


# Slack of the answer check below: the clocks are one (CLOCK_MONOTONIC), the
# figures rounded to 0.1 ms in results.json.
ANSWER_SLACK_S = 0.001


def check_answers(name, c, bad):
    """Every frame of row `c` shown as its request's answer: not before the
    request could have been rendered and carried (its latency at least its
    render plus transfer time, the transfer not negative).  A frame the client
    took for the answer although it was already there (a repeat, a refinement,
    a late frame of the previous request) is shown 0-1 ms after the request
    and scored against the wrong pose."""
    early = []
    for f in c.get("frames", []):
        lat, render, transfer = f.get("latency_s"), f.get("render_s"), f.get("transfer_s")
        if not all(isinstance(v, (int, float)) and math.isfinite(v) for v in (lat, render, transfer)):
            continue
        if transfer < -ANSWER_SLACK_S or lat + ANSWER_SLACK_S < render + transfer:
            early.append(f"pose {f.get('pose')}: latency {lat} s, render {render} s, transfer {transfer} s")
    if early:
        bad.append(f"{name}: {len(early)} of {len(c.get('frames', []))} frames shown before their request "
                   f"could be answered, e.g. {early[0]}")


def check_numbers(name, c, bad, fields=FIELDS):
    """Every figure of row `c` finite, a frame shown, and every frame its
    request's answer (check_answers); what is not, in `bad`."""
    for k in fields:
        v = c.get(k)
        if v is None or not math.isfinite(v):
            bad.append(f"{name}.{k} = {v}")
    if c["shown"] < 1:
        bad.append(f"{name}: no frame shown")
    check_answers(name, c, bad)


def verdict(bad, ok):
    """Prints the failures or the `ok` line; returns the exit status."""
    if bad:
        print("FAILED:", *bad, sep="\n  ")
        return 1
    print(f"ok: {ok}")
    return 0
