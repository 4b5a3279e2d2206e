#!/usr/bin/env python3
"""Smoke test of the kernel-shaped link: eval-bench --quick --link netns on one
configuration per method.  Skipped (77) where the bench cannot make network
namespaces (not root, no iproute2, no veth/tbf); otherwise the JSON must say
link netns, every configuration run must have finite numbers and frames shown,
and the bench's namespaces must be gone when it has exited."""
import json
import math
import os
import subprocess
import sys

CONFIGS = ["b:adaptive@mid", "x264@mid", "jpeg-q50@mid"]
FIELDS = ["ms_ssim", "psnr", "sigma_r", "render_s", "transfer_s", "within_target", "latency_s", "bytes"]


def main():
    exe, out = sys.argv[1], sys.argv[2]
    os.makedirs(out, exist_ok=True)
    proc = subprocess.Popen([exe, "--quick", "--link", "netns", "--only", ",".join(CONFIGS), "--out", out],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        stdout, stderr = proc.communicate(timeout=240)
    except subprocess.TimeoutExpired:
        proc.terminate()  # the bench deletes its namespaces on SIGTERM
        stdout, stderr = proc.communicate()
        print("eval-bench --link netns timed out")
        return 1
    sys.stdout.write(stdout)
    sys.stderr.write(stderr)
    if proc.returncode == 77:
        print("skipped: network namespaces unavailable")
        return 77
    if proc.returncode != 0:
        print(f"eval-bench exited with {proc.returncode}")
        return 1
    bad = []
    left = [n for n in os.listdir("/run/netns") if n.endswith(f"-{proc.pid}")] if os.path.isdir("/run/netns") else []
    if left:
        bad.append(f"namespaces left behind: {left}")
    with open(os.path.join(out, "results.json")) as f:
        data = json.load(f)
    if data["link"] != "netns":
        bad.append(f"link {data['link']}")
    configs = {c["name"]: c for c in data["configurations"]}
    for name in CONFIGS:
        c = configs.get(name)
        if c is None or not c["available"]:
            bad.append(f"{name}: {c and c.get('reason')}")
            continue
        for k in FIELDS:
            if c[k] is None or not math.isfinite(c[k]):
                bad.append(f"{name}.{k} = {c[k]}")
        if c["shown"] < 1 or c["transfer_s"] <= 0:
            bad.append(f"{name}: shown {c['shown']}, transfer {c['transfer_s']}")
    if bad:
        print("FAILED:", *bad, sep="\n  ")
        return 1
    print(f"ok: {len(CONFIGS)} configurations over netns, {data['seconds']} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
