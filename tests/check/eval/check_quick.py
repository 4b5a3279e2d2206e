#!/usr/bin/env python3
# SPDX-License-Identifier: LGPL-2.1-or-later
"""CI smoke test: eval-bench --quick must finish and its JSON must hold every
configuration; each available one with finite numbers and frames shown, each
unavailable one with a reason (only allowed while balanceenc lacks its controller);
the -best baseline rows with their whole sweep and the split they chose; and
Fig. 1's frame with finite predicted and measured errors per iteration.  The
output directory does not exist beforehand (the bench makes it).  The plots are
checked where /usr/bin/python3 has matplotlib; elsewhere the bench must say that
it drew none."""
import json
import math
import os
import shutil
import subprocess
import sys

from bench_check import check_numbers, verdict

BANDWIDTHS = ("low", "mid", "high")
EXPECTED = (["a:predicted-error", "a:level-error", "a:error-gradient", "a:level-only"]
            + [f"b:{q}@{b}" for b in BANDWIDTHS for q in ("adaptive", "q10", "q20", "q90")]
            + ["c:standard", "c:bias-0.5", "c:bias-2", "c:half-time"]
            + [f"{m}@{b}" for b in BANDWIDTHS for m in ("x264", "jpeg-q50")]
            + [f"{m}-best@{b}" for b in BANDWIDTHS for m in ("x264", "jpeg")]
            + ["budget:x0.5", "budget:x2.0"])
PLOTS = ["quality-vs-bandwidth.png", "quality-vs-latency.png", "fig1-errors.png"]


def reject_constant(name):
    raise ValueError(f"non-JSON number {name}")


def has_matplotlib():
    python = "/usr/bin/python3"
    return os.access(python, os.X_OK) and subprocess.run([python, "-c", "import matplotlib"],
                                                         capture_output=True).returncode == 0


def check_sweep(name, c, fractions, bad):
    sweep = c.get("sweep", [])
    got = [s.get("frame_time_fraction") for s in sweep]
    if got != fractions:
        bad.append(f"{name}: sweep fractions {got}, expected {fractions}")
    best = c.get("best_split")
    if not isinstance(best, int) or not 0 <= best < len(sweep):
        bad.append(f"{name}: best_split {best}")
        return
    if not isinstance(c.get("target_share_met"), bool):
        bad.append(f"{name}: target_share_met {c.get('target_share_met')}")
    if c.get("frame_time_fraction") != sweep[best]["frame_time_fraction"] or c["ms_ssim"] != sweep[best]["ms_ssim"]:
        bad.append(f"{name}: row is not its best split {best}")
    for s in sweep:
        check_numbers(s["name"], s, bad)
        if not s.get("frames"):
            bad.append(f"{s['name']}: no frames")
    if c.get("target_share_met"):
        better = [s["name"] for s in sweep
                  if s["within_target"] >= 0.95 and s["ms_ssim"] > sweep[best]["ms_ssim"]]
        if better:
            bad.append(f"{name}: {better} better than the chosen split")


def main():
    exe, out = sys.argv[1], sys.argv[2]
    shutil.rmtree(out, ignore_errors=True)
    out = os.path.join(out, "made-by-the-bench")
    run = subprocess.run([exe, "--quick", "--out", out], capture_output=True, text=True, timeout=280)
    sys.stdout.write(run.stdout)
    sys.stderr.write(run.stderr)
    if run.returncode != 0:
        print(f"eval-bench exited with {run.returncode}")
        return 1
    with open(os.path.join(out, "results.json")) as f:
        data = json.load(f, parse_constant=reject_constant)
    configs = {c["name"]: c for c in data["configurations"]}
    bad = [n for n in EXPECTED if n not in configs]
    for name in EXPECTED:
        c = configs.get(name)
        if c is None:
            continue
        if not c["available"]:
            if data["controller"] or c["method"] != "balance" or not c.get("reason"):
                bad.append(f"{name} unavailable: {c.get('reason')}")
            continue
        check_numbers(name, c, bad)
        if "-best@" in name:
            check_sweep(name, c, data["frame_time_fractions"], bad)
        elif c["method"] != "balance" and c.get("frame_time_fraction") != 0.5:
            bad.append(f"{name}: frame_time_fraction {c.get('frame_time_fraction')}, expected 0.5")
    fig1 = data["fig1"]
    if data["controller"]:
        its = fig1["iterations"]
        if not its or fig1["sent_iteration"] < 0 or fig1["error"]:
            bad.append(f"fig1: {len(its)} iterations, sent {fig1['sent_iteration']}, error {fig1['error']!r}")
        for it in its:
            for k in ("predicted_now", "predicted_next", "measured_now", "unquantized"):
                if it[k] is None or not math.isfinite(it[k]):
                    bad.append(f"fig1 iteration {it['iteration']}.{k} = {it[k]}")
    if has_matplotlib():
        plots = PLOTS if data["controller"] else PLOTS[:2]
        for png in plots:
            path = os.path.join(out, png)
            if not os.path.exists(path) or os.path.getsize(path) < 1000:
                bad.append(f"{png} missing")
    elif "plots: not drawn" not in run.stdout:
        bad.append("no matplotlib, and the bench did not say that it drew no plots")
    return verdict(bad, f"{len(EXPECTED)} configurations, controller {data['controller']}, {data['seconds']} s")


if __name__ == "__main__":
    sys.exit(main())
