#!/usr/bin/env python3
# SPDX-License-Identifier: LGPL-2.1-or-later
"""tools/plots/plot_results.py on small documents: `results` (a results.json as
eval-bench writes it, with missing values as null and an unavailable
configuration), `fit`, `series` and `steps` (a steps.json with a frame never
shown and x264's fixed bitrate) must each write a PNG.  Run with
/usr/bin/python3 (Debian's matplotlib); skipped (77) where it has none.  Where
the interpreter running this test lacks matplotlib, the script must say so with
exit status 3 (what eval-bench reports as "no matplotlib")."""
import json
import os
import subprocess
import sys

from bench_check import verdict

PYTHON = "/usr/bin/python3"


def has_matplotlib(python):
    return subprocess.run([python, "-c", "import matplotlib"], capture_output=True).returncode == 0


def row(name, method, bw, ms_ssim, psnr, **extra):
    r = {"name": name, "group": "g", "method": method, "bandwidth_index": bw, "available": True,
         "ms_ssim": ms_ssim, "psnr": psnr, "within_target": 1.0,
         "repetitions": [{"ms_ssim": ms_ssim - 0.001, "psnr": psnr}, {"ms_ssim": ms_ssim + 0.001, "psnr": psnr}]}
    r.update(extra)
    return r


def results_doc():
    bw = ("low", "mid", "high")
    configs = []
    for i, b in enumerate(bw):
        configs.append(row(f"b:adaptive@{b}", "balance", i, 0.99 + 0.002 * i, 38 + i))
        configs.append(row(f"b:q20@{b}", "balance", i, 0.985, 33.0))
        configs.append(row(f"x264@{b}", "x264", i, 0.995, None, frame_time_fraction=0.5))
        configs.append(row(f"x264-best@{b}", "x264", i, 0.996, 39.0, frame_time_fraction=0.3 + 0.2 * i,
                           target_share_met=i != 0, best_split=0, sweep=[]))
    configs.append({"name": "jpeg-q50@mid", "method": "jpeg", "available": False,
                    "reason": 'no element "jpegenc"', "ms_ssim": None, "psnr": None})
    configs.append(row("budget:x0.5", "balance", 1, 0.96, 29.0))
    configs.append(row("budget:x2.0", "balance", 1, 1.0, 56.0))
    its = [{"iteration": i, "decision": "continue", "predicted_now": 1.0 / (i + 1), "predicted_next": 0.8 / (i + 1),
            "measured_now": 0.9 / (i + 1), "measured_next": 0.7 / (i + 1) if i < 3 else None,
            "unquantized": 0.9 / (i + 1)} for i in range(4)]
    return {"scale": "quick", "width": 128, "height": 72, "link": "balanceshaper", "poses": 3, "repetitions": 2,
            "paper_bandwidths_mb_s": [2, 16, 64], "bytes_per_pixel_per_frame": [0.4883, 3.9062, 15.625],
            "datasets": [{"name": "tests/data/cache/brainsmall.nhdr", "latency_target_s": 0.04},
                         {"name": "supernova", "latency_target_s": 0.051}],
            "configurations": configs,
            "fig1": {"dataset": "supernova", "pose": 1, "request": 2, "sent_iteration": 3, "stop_reason": "time-up",
                     "error": "", "iterations": its}}


def fit_doc():
    levels = []
    for lv in range(3):
        pts = [[0.01 * k, 0.005 * ((k * 7) % 50), 0.012 * k + 0.01 * lv] for k in range(200)]
        xs = [0.0, 1.0, 2.0]
        levels.append({"level": lv, "points": pts,
                       "curves": [{"label": "fit at median sigma_lm1", "x": xs, "y": [0.01 + 1.1 * x for x in xs]},
                                  {"label": "25th percentile", "x": xs, "y": [0.9 * x for x in xs]}]})
    return {"title": "test fit", "levels": levels}


def series_doc():
    return {"title": "render time per size", "xlabel": "frame width (pixels)", "ylabel": "time (ms)", "logx": True,
            "series": [{"label": "level 7", "x": [128, 256, 512, 1024], "y": [3, 11, 40, 160]},
                       {"label": "with a gap", "x": [128, 256, 512], "y": [1, None, 20]}]}


def steps_doc():
    rates = [4e6, 1.3e5, 1e6, 4e5, 4e6]
    runs = []
    for method in ("balance", "x264", "jpeg"):
        steps = [{"index": i, "rate_bps": r, "at_s": 0.5 * i} for i, r in enumerate(rates)]
        frames = [{"pose": k, "step": k // 4, "time_s": 0.125 * k, "latency_s": 0.05 + 0.2 * (k % 4 == 0),
                   "ms_ssim": 0.99 - 0.001 * (k % 3), "estimate_bps": rates[k // 4] * 0.9 if method == "balance"
                   else None} for k in range(20) if k != 9]
        run = {"configuration": "steps:" + method, "method": method, "dataset": "supernova", "available": True,
               "latency_target_s": 0.051, "payload_share": 0.895, "steps": steps, "frames": frames}
        if method == "x264":
            run["fixed_bitrate_bps"] = 4e6
        runs.append(run)
    runs.append({"configuration": "steps:jpeg-q50", "method": "jpeg", "dataset": "supernova", "available": False,
                 "reason": "no jpegenc"})
    return {"scale": "quick", "width": 128, "height": 72, "link": "netns", "step_requests": 4, "runs": runs}


def main():
    script, out = sys.argv[1], sys.argv[2]
    os.makedirs(out, exist_ok=True)
    bad = []
    if not has_matplotlib(sys.executable):
        r = subprocess.run([sys.executable, script, "series", "x.json", "--out", "x.png"], capture_output=True)
        if r.returncode != 3:
            bad.append(f"without matplotlib ({sys.executable}): status {r.returncode}, expected 3")
    if not (os.access(PYTHON, os.X_OK) and has_matplotlib(PYTHON)):
        print(f"skipped: {PYTHON} has no matplotlib")
        if bad:
            print("FAILED:", *bad, sep="\n  ")
            return 1
        return 77
    docs = {"results.json": results_doc(), "fit.json": fit_doc(), "series.json": series_doc(),
            "steps.json": steps_doc()}
    for name, doc in docs.items():
        with open(os.path.join(out, name), "w") as f:
            json.dump(doc, f)
    runs = [(["results", os.path.join(out, "results.json"), "--out", out],
             ["quality-vs-bandwidth.png", "quality-vs-latency.png", "fig1-errors.png"]),
            (["fit", os.path.join(out, "fit.json"), "--out", os.path.join(out, "fit.png")], ["fit.png"]),
            (["series", os.path.join(out, "series.json"), "--out", os.path.join(out, "series.png")], ["series.png"]),
            (["steps", os.path.join(out, "steps.json"), "--out", os.path.join(out, "steps.png")], ["steps.png"])]
    for args, pngs in runs:
        for p in pngs:
            if os.path.exists(os.path.join(out, p)):
                os.remove(os.path.join(out, p))
        r = subprocess.run([PYTHON, script] + args, capture_output=True, text=True, timeout=120)
        sys.stdout.write(r.stdout)
        sys.stderr.write(r.stderr)
        if r.returncode != 0:
            bad.append(f"{args[0]}: status {r.returncode}")
        for p in pngs:
            path = os.path.join(out, p)
            if not os.path.exists(path) or os.path.getsize(path) < 1000:
                bad.append(f"{args[0]}: {p} missing")
    return verdict(bad, "results, fit, series and steps plots written")


if __name__ == "__main__":
    sys.exit(main())
