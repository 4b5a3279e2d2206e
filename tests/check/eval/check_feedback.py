#!/usr/bin/env python3
# SPDX-License-Identifier: LGPL-2.1-or-later
"""Smoke test of the netns link with feedback: eval-bench --quick --feedback on
balanceenc (two wrong start guesses) and x264, the client beside a spinning
process on its CPU (--client-load 1, where there are two), then the steps scenario with 4
requests per step.  Skipped (77) where the bench cannot make network
namespaces.  results.json must say feedback, have both start guesses of the
balanceenc row with frames planned from a TWCC estimate, every frame of a row
its request's answer (bench_check.check_answers); steps.json must have
every method's run with five steps at the dataset's high, low, middle, 10 % of
high and high rate, and frames in time order; no namespace of the bench left."""
import json
import math
import os
import sys

from bench_check import check_answers, namespaces_left, run_bench, verdict


def run(exe, args, out):
    os.makedirs(out, exist_ok=True)
    status, pid = run_bench(exe, args + ["--out", out], 240)
    if status is None:
        return None, f"eval-bench {' '.join(args)} timed out"
    left = namespaces_left(pid)
    if left:
        return status, f"namespaces left behind: {left}"
    return status, None


def check_feedback(out, bad, client_load):
    with open(os.path.join(out, "results.json")) as f:
        data = json.load(f)
    if data["link"] != "netns" or not data.get("feedback"):
        bad.append(f"link {data['link']}, feedback {data.get('feedback')}")
    if data.get("client_load") != client_load:
        bad.append(f"client_load {data.get('client_load')}, wanted {client_load}")
    configs = {c["name"]: c for c in data["configurations"]}
    for name in ("b:adaptive@mid/start4x", "b:adaptive@mid/start0.25x", "x264@mid"):
        c = configs.get(name)
        if c is None or not c["available"] or c["shown"] < 1:
            bad.append(f"{name}: {c and c.get('reason')}")
            continue
        check_answers(name, c, bad)
        if name.startswith("b:"):
            if "estimate" not in c:
                bad.append(f"{name}: no estimate")
            if not any(f.get("estimate_source") == "twcc" for f in c["frames"]):
                bad.append(f"{name}: no frame planned with a TWCC estimate")


def check_steps(out, bad):
    with open(os.path.join(out, "steps.json")) as f:
        data = json.load(f)
    runs = {r["configuration"]: r for r in data["runs"]}
    for name in ("steps:adaptive", "steps:x264", "steps:jpeg-q50"):
        r = runs.get(name)
        if r is None or not r["available"]:
            bad.append(f"{name}: {r and r.get('reason')}")
            continue
        rates = [s["rate_bps"] for s in r["steps"]]
        if len(rates) != 5 or not (rates[1] < rates[2] < rates[0] == rates[4]) or \
                abs(rates[3] - 0.1 * rates[0]) > 0.01 * rates[0]:
            bad.append(f"{name}: step rates {rates}")
        times = [fr["time_s"] for fr in r["frames"]]
        if len(times) < 10 or any(not math.isfinite(t) for t in times) or times != sorted(times):
            bad.append(f"{name}: frame times {times}")
        ats = [s["at_s"] for s in r["steps"]]
        if ats != sorted(ats):
            bad.append(f"{name}: step times {ats}")


def main():
    exe, out = sys.argv[1], sys.argv[2]
    bad = []
    # With the client beside a spinning process on its CPU where there are two
    # (--client-load; as a viewer's busy machine): the run must still answer.
    load = ["--client-load", "1"] if len(os.sched_getaffinity(0)) > 1 else []
    rc, err = run(exe, ["--quick", "--link", "netns", "--feedback", "--only", "b:adaptive@mid,x264@mid"] + load,
                  os.path.join(out, "feedback"))
    if rc == 77:
        print("skipped: network namespaces unavailable")
        return 77
    if err or rc != 0:
        print(f"FAILED: --feedback: status {rc} {err or ''}")
        return 1
    check_feedback(os.path.join(out, "feedback"), bad, 1 if load else 0)
    rc, err = run(exe, ["--quick", "--steps", "--step-requests", "4"], os.path.join(out, "steps"))
    if err or rc != 0:
        bad.append(f"--steps: status {rc} {err or ''}")
    else:
        check_steps(os.path.join(out, "steps"), bad)
    return verdict(bad, "--feedback and --steps over netns")


if __name__ == "__main__":
    sys.exit(main())
