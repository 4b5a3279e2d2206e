# SPDX-License-Identifier: LGPL-2.1-or-later
"""What the eval-bench checks (check_*.py beside this file) share: running the
bench with a time limit, finding the network namespaces it left behind, the
numbers of a configuration row, and the verdict line."""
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


def check_numbers(name, c, bad, fields=FIELDS):
    """Every figure of row `c` finite and a frame shown; what is not, in `bad`."""
    for k in fields:
        v = c.get(k)
        if v is None or not math.isfinite(v):
            bad.append(f"{name}.{k} = {v}")
    if c["shown"] < 1:
        bad.append(f"{name}: no frame shown")


def verdict(bad, ok):
    """Prints the failures or the `ok` line; returns the exit status."""
    if bad:
        print("FAILED:", *bad, sep="\n  ")
        return 1
    print(f"ok: {ok}")
    return 0
