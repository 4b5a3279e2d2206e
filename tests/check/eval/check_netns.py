#!/usr/bin/env python3
# SPDX-License-Identifier: LGPL-2.1-or-later
"""Smoke test of the kernel-shaped link: eval-bench --quick --link netns on one
configuration per method.  Skipped (77) where the bench cannot make network
namespaces (not root, no iproute2, no veth/tbf); otherwise the JSON must say
link netns, every configuration run must have finite numbers and frames shown,
and the bench's namespaces must be gone when it has exited."""
import json
import os
import sys

from bench_check import check_numbers, namespaces_left, run_bench, verdict

CONFIGS = ["b:adaptive@mid", "x264@mid", "jpeg-q50@mid"]


def main():
    exe, out = sys.argv[1], sys.argv[2]
    os.makedirs(out, exist_ok=True)
    status, pid = run_bench(exe, ["--quick", "--link", "netns", "--only", ",".join(CONFIGS), "--out", out], 240)
    if status is None:
        print("eval-bench --link netns timed out")
        return 1
    if status == 77:
        print("skipped: network namespaces unavailable")
        return 77
    if status != 0:
        print(f"eval-bench exited with {status}")
        return 1
    bad = []
    left = namespaces_left(pid)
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
        check_numbers(name, c, bad)
        if c["transfer_s"] <= 0:
            bad.append(f"{name}: transfer {c['transfer_s']}")
    return verdict(bad, f"{len(CONFIGS)} configurations over netns, {data['seconds']} s")


if __name__ == "__main__":
    sys.exit(main())
