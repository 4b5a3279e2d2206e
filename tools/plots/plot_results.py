#!/usr/bin/python3
# SPDX-License-Identifier: LGPL-2.1-or-later
"""Figures of gst-balance's benches, drawn with matplotlib from their JSON.

  plot_results.py results RESULTS.json [--out DIR]
      eval-bench's results.json (tools/eval-bench/report_json.h) ->
      DIR/quality-vs-bandwidth.png  MS-SSIM and PSNR against the link bandwidth
      DIR/quality-vs-latency.png    MS-SSIM and PSNR against the latency budget
      DIR/fig1-errors.png           the paper's Fig. 1: one frame's predicted and
                                    measured error per refinement iteration
  plot_results.py fit FIT.json --out FILE.png
      an error-model fit: one panel per level, the training blocks as points
      (x sigma_l, y sigma_r, colour sigma_l-1) and the fitted curves on top.
      {"title": str, "levels": [{"level": int, "points": [[sigma_l, sigma_lm1, sigma_r], ...],
                                 "curves": [{"label": str, "x": [...], "y": [...]}]}]}
  plot_results.py series SERIES.json --out FILE.png
      line series: {"title", "xlabel", "ylabel", "logx"?: bool, "logy"?: bool,
                    "band"?: [lo, hi] (shaded, with a line at 1),
                    "series": [{"label", "x": [...], "y": [...], "panel"?: str}]}
      (one subplot per distinct "panel")
  plot_results.py floor RESULTS.json... --out FILE.png
      eval-bench results: per adaptive frame the controller's E of the frame sent
      (error_predicted) against its measured luma sigma_r, log-log, y = x and +-30 %
  plot_results.py steps STEPS.json --out FILE.png [--dataset NAME]
      eval-bench --steps' steps.json (tools/eval-bench/steps_report.h): one column
      per method, rows latency, MS-SSIM, and link rate (tbf's and its payload
      share) with balanceenc's estimate against the time of the request; the
      rate changes marked

Only matplotlib, json and argparse.  Run it with /usr/bin/python3 (Debian's
python3-matplotlib); exit status 3 when matplotlib cannot be imported.
"""
import argparse
import json
import math
import os
import sys

NO_MATPLOTLIB = 3

try:
    import matplotlib
    matplotlib.use("Agg")  # files only, no display
    import matplotlib.pyplot as plt
    from matplotlib.ticker import FixedLocator, FuncFormatter, NullFormatter, NullLocator
except ImportError as e:  # the caller (eval-bench) reports this status
    sys.stderr.write(f"plot_results.py: matplotlib is not available to {sys.executable}: {e}\n")
    sys.exit(NO_MATPLOTLIB)

DPI = 120
# One colour per method, the same in every figure.
COLOURS = {"adaptive": "#d62728", "q10": "#1f77b4", "q20": "#2ca02c", "q90": "#9467bd",
           "x264": "#ff7f0e", "jpeg-q50": "#7f7f7f", "x264-best": "#8c564b", "jpeg-best": "#17becf"}


def finite(v):
    return isinstance(v, (int, float)) and math.isfinite(v)


def log_ticks(ax, values, fmt):
    """Ticks exactly at `values` on a log x axis, labelled with fmt(v)."""
    ax.xaxis.set_major_locator(FixedLocator(values))
    ax.xaxis.set_minor_locator(NullLocator())
    ax.xaxis.set_minor_formatter(NullFormatter())
    ax.set_xticklabels([fmt(v) for v in values])


def save(fig, path):
    fig.savefig(path, dpi=DPI)
    plt.close(fig)
    print(f"plot {path}")


# --- results --------------------------------------------------------------------------


def describe_run(data):
    names = ", ".join(os.path.basename(d["name"]) for d in data["datasets"])
    reps = data.get("repetitions", 1)
    return (f"scale {data['scale']}, {data['width']}x{data['height']}, link {data['link']}; "
            f"{names} x {data.get('poses', '?')} poses"
            + (f", median of {reps} repetitions" if reps > 1 else ""))


def per_dataset(data, key, scale=1.0, unit=""):
    return " / ".join(f"{d[key] * scale:.3g}" for d in data["datasets"] if finite(d.get(key))) + unit


def repetition_range(row, key):
    vals = [r[key] for r in row.get("repetitions", []) if finite(r.get(key))]
    return (min(vals), max(vals)) if len(vals) > 1 else None


def draw_points(ax, xs, rows, key, label, colour, note=None, style="-", marker="o"):
    """One line per method; error bars over the repetitions' range; hollow
    markers where fewer than the target share of frames were within T."""
    pts = [(x, r) for x, r in zip(xs, rows) if r and r.get("available") and finite(r.get(key))]
    if not pts:
        return
    x = [p[0] for p in pts]
    y = [p[1][key] for p in pts]
    lo, hi = [], []
    for xv, r in pts:
        rng = repetition_range(r, key)
        lo.append(r[key] - rng[0] if rng else 0)
        hi.append(rng[1] - r[key] if rng else 0)
    ax.errorbar(x, y, yerr=[lo, hi] if any(lo) or any(hi) else None, color=colour, marker=marker, ms=5,
                capsize=3, lw=1.5, ls=style, label=label)
    for xv, r in pts:
        if r.get("target_share_met") is False:
            ax.plot([xv], [r[key]], marker, ms=9, mfc="white", mec=colour, zorder=5)
        if note:
            ax.annotate(note(r), (xv, r[key]), textcoords="offset points", xytext=(4, -11), fontsize=7,
                        color=colour)


def plot_bandwidth(data, rows, path):
    mbs = data.get("paper_bandwidths_mb_s", [2, 16, 64])
    bpp = data.get("bytes_per_pixel_per_frame")
    bw = ("low", "mid", "high")
    methods = [("adaptive", "b:adaptive@{}", "balanceenc adaptive"),
               ("q10", "b:q10@{}", "balanceenc q10"),
               ("q20", "b:q20@{}", "balanceenc q20"),
               ("q90", "b:q90@{}", "balanceenc q90"),
               ("x264", "x264@{}", "x264, render T/2"),
               ("jpeg-q50", "jpeg-q50@{}", "JPEG q50, render T/2"),
               ("x264-best", "x264-best@{}", "x264, best render split"),
               ("jpeg-best", "jpeg-best@{}", "JPEG q50, best render split")]
    fig, axes = plt.subplots(1, 2, figsize=(12, 6.2))
    for ax, key, ylabel in ((axes[0], "ms_ssim", "MS-SSIM of the luma (1 = the level-7 reference)"),
                            (axes[1], "psnr", "PSNR over RGB (dB)")):
        for colour_key, pattern, label in methods:
            rs = [rows.get(pattern.format(b)) for b in bw]
            best = "best" in colour_key
            note = (lambda r: f"{r['frame_time_fraction']:.1f}T") if best else None
            draw_points(ax, mbs, rs, key, label, COLOURS[colour_key], note, "--" if best else "-",
                        "s" if best else "o")
        ax.set_xscale("log")
        log_ticks(ax, mbs, lambda v: f"{v:g}")
        ax.set_xlim(mbs[0] / 1.5, mbs[-1] * 1.5)
        ax.set_xlabel("link bandwidth, paper-equivalent (MB/s = 10^6 B/s at 1024x600, T = 150 ms)")
        ax.set_ylabel(ylabel)
        ax.grid(True, alpha=0.3)
        if bpp and len(bpp) == len(mbs):
            top = ax.secondary_xaxis("top", functions=(lambda x: x * bpp[0] / mbs[0], lambda b: b * mbs[0] / bpp[0]))
            top.set_xlabel("bytes per pixel per frame")
            top.xaxis.set_major_locator(FixedLocator(bpp))
            top.xaxis.set_minor_locator(NullLocator())
            top.set_xticklabels([f"{b:.2f}" for b in bpp])
    handles, labels = axes[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=4, fontsize=8)
    fig.suptitle("Quality against link bandwidth\n" + describe_run(data), fontsize=10)
    fig.text(0.5, 0.105, "T/2: volraysrc renders for half the latency target T.  Best split: the frame-time (label, "
             "fraction of T) with the highest MS-SSIM that keeps 95 % of frames within T; hollow: no split did.",
             ha="center", fontsize=8)
    fig.tight_layout(rect=(0, 0.13, 1, 1))
    save(fig, path)


def plot_latency(data, rows, path):
    factors = [0.5, 1.0, 2.0]
    names = ["budget:x0.5", "b:adaptive@mid", "budget:x2.0"]
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.8))
    drawn = False
    for ax, key, ylabel in ((axes[0], "ms_ssim", "MS-SSIM of the luma (1 = the level-7 reference)"),
                            (axes[1], "psnr", "PSNR over RGB (dB)")):
        rs = [rows.get(n) for n in names]
        draw_points(ax, factors, rs, key, "balanceenc adaptive, middle bandwidth", COLOURS["adaptive"])
        drawn = drawn or any(r and r.get("available") for r in rs)
        ax.set_xscale("log")
        log_ticks(ax, factors, lambda v: f"{v:g} T")
        ax.set_xlim(0.35, 2.9)
        ax.set_xlabel("latency budget (multiple of T; T = " + per_dataset(data, "latency_target_s", 1000, " ms") + ")")
        ax.set_ylabel(ylabel)
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8, loc="lower right")
    fig.suptitle("Quality against the latency budget\n" + describe_run(data), fontsize=10)
    fig.tight_layout()
    if drawn:
        save(fig, path)
    else:
        plt.close(fig)
        print(f"plot {path}: not drawn, no adaptive or budget configuration in the results")


def plot_fig1(data, path):
    f = data.get("fig1") or {}
    its = f.get("iterations") or []
    if not its:
        why = f" ({f['error']})" if f.get("error") else ""
        print(f"plot {path}: not drawn, no Fig. 1 frame in the results{why}")
        return
    x = [it["iteration"] for it in its]
    fig, ax = plt.subplots(figsize=(8, 5))
    lines = [("unquantized", "measured, iteration i unquantized", "#9ab0c8", "-", "s"),
             ("measured_now", "measured, iteration i at alpha_i", "#1f77b4", "-", "o"),
             ("measured_next", "measured, iteration i+1 at alpha->_i", "#2ca02c", "--", "o"),
             ("predicted_now", "predicted E_now (send now, alpha_i)", "#d62728", "-", "^"),
             ("predicted_next", "predicted E_next (after one more iteration, alpha->_i)", "#ff7f0e", "--", "^")]
    for key, label, colour, style, marker in lines:
        pts = [(xi, it[key]) for xi, it in zip(x, its) if finite(it.get(key))]
        # The unquantized curve is drawn first and wider: where the frame fits at a
        # small alpha it lies under the measured one.
        wide = key == "unquantized"
        if pts:
            ax.plot([p[0] for p in pts], [p[1] for p in pts], style, color=colour, marker=marker, ms=9 if wide else 5,
                    lw=4 if wide else 1.5, label=label)
    sent = f.get("sent_iteration", -1)
    if sent is not None and sent >= 0:
        ax.axvline(sent, color="#7f7f7f", lw=1.5, label=f"sent: iteration {sent} (stop: {f.get('stop_reason') or '?'})")
    ax.set_xticks(x)
    ax.set_xlabel("refinement iteration i (one controller decision each)")
    ax.set_ylabel("frame error sigma (RMS over blocks, weighted-DCT luma)")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    ds = os.path.basename(f.get("dataset", "?"))
    ax.set_title(f"Fig. 1: predicted and measured error per iteration\n{f.get('configuration', 'b:adaptive@mid')}, "
                 f"{ds}, pose {f.get('pose', '?')}, request {f.get('request', '?')}; "
                 f"{data['scale']} scale {data['width']}x{data['height']}", fontsize=10)
    fig.tight_layout()
    save(fig, path)


def cmd_results(args):
    with open(args.json) as fh:
        data = json.load(fh)
    out = args.out or os.path.dirname(os.path.abspath(args.json))
    os.makedirs(out, exist_ok=True)
    rows = {c["name"]: c for c in data["configurations"]}
    plot_bandwidth(data, rows, os.path.join(out, "quality-vs-bandwidth.png"))
    plot_latency(data, rows, os.path.join(out, "quality-vs-latency.png"))
    plot_fig1(data, os.path.join(out, "fig1-errors.png"))


# --- fit ------------------------------------------------------------------------------


def percentile(values, q):
    if not values:
        return 0.0
    s = sorted(values)
    return s[min(len(s) - 1, int(q * (len(s) - 1) + 0.5))]


def cmd_fit(args):
    with open(args.json) as fh:
        data = json.load(fh)
    levels = data["levels"]
    if not levels:
        raise ValueError("no levels in " + args.json)
    n = len(levels)
    cols = min(n, 4)
    rows = (n + cols - 1) // cols
    fig, axes = plt.subplots(rows, cols, figsize=(3.6 * cols + 1.2, 3.4 * rows + 0.8), squeeze=False)
    all_lm1 = [p[1] for lv in levels for p in lv["points"] if finite(p[1])]
    cmax = percentile(all_lm1, 0.99) or 1.0
    scatter = None
    for i, lv in enumerate(levels):
        ax = axes[i // cols][i % cols]
        pts = [p for p in lv["points"] if all(finite(v) for v in p[:3])]
        if pts:
            scatter = ax.scatter([p[0] for p in pts], [p[2] for p in pts], c=[p[1] for p in pts], cmap="coolwarm",
                                 vmin=0, vmax=cmax, s=3, alpha=0.5, linewidths=0, rasterized=True)
        for k, curve in enumerate(lv.get("curves", [])):
            ax.plot(curve["x"], curve["y"], color="black" if k == 0 else "#606060", lw=1.8 if k == 0 else 1.2,
                    label=curve.get("label", ""))
        xs = [p[0] for p in pts]
        ys = [p[2] for p in pts]
        ax.set_xlim(0, (percentile(xs, 0.99) or 1.0) * 1.05)
        ax.set_ylim(0, (percentile(ys, 0.99) or 1.0) * 1.05)
        ax.set_title(f"level {lv['level']} ({len(pts)} blocks)", fontsize=9)
        ax.set_xlabel("sigma_l (level l against l-1)")
        ax.set_ylabel("sigma_r (against level 7)")
        ax.grid(True, alpha=0.3)
        if lv.get("curves"):
            ax.legend(fontsize=7, loc="upper left")
    for j in range(n, rows * cols):
        axes[j // cols][j % cols].set_visible(False)
    fig.suptitle(data.get("title", "error-model fit") + "\n(axes to the 99th percentile)", fontsize=10)
    fig.tight_layout(rect=(0, 0, 0.92, 1))
    if scatter is not None:
        cax = fig.add_axes((0.935, 0.12, 0.015, 0.72))
        fig.colorbar(scatter, cax=cax).set_label("sigma_l-1 (level l-1 against l-2)")
    save(fig, args.out)


# --- steps ----------------------------------------------------------------------------

STEP_METHODS = [("balance", "adaptive", "balanceenc adaptive (TWCC estimate)"),
                ("x264", "x264", "x264, fixed bitrate"),
                ("jpeg", "jpeg-q50", "JPEG q50")]


def mark_steps(ax, steps, label_rates=False):
    """A dotted line where the link's rate changed; with label_rates each step's
    rate written above it (the rate panel)."""
    for st in steps[1:]:
        ax.axvline(st["at_s"], color="#555555", ls=":", lw=1)
    if label_rates:
        for st in steps:
            ax.annotate(f"{st['rate_bps'] / 1e6:.3g}", (st["at_s"], st["rate_bps"] / 1e6), xytext=(3, 3),
                        textcoords="offset points", fontsize=7, color="#333333")


def plain_log_axis(axis):
    """Log axis ticks as plain numbers (20, 50, 100), not powers of ten; of the
    minor ticks only the 2s and 5s are labelled."""
    def label(v, _):
        mantissa = v / 10 ** math.floor(math.log10(v) + 1e-9) if v > 0 else 0
        return f"{v:g}" if any(abs(mantissa - m) < 1e-6 for m in (1, 2, 5)) else ""
    axis.set_major_formatter(FuncFormatter(label))
    axis.set_minor_formatter(FuncFormatter(label))


def cmd_steps(args):
    with open(args.json) as fh:
        data = json.load(fh)
    runs = [r for r in data["runs"] if r.get("available")]
    datasets = [r["dataset"] for r in runs]
    dataset = args.dataset or (datasets[0] if datasets else None)
    chosen = []
    for method, key, label in STEP_METHODS:
        mine = [r for r in runs if r["method"] == method and r["dataset"] == dataset]
        if mine:
            chosen.append((mine[0], key, label))
    if not chosen:
        raise ValueError(f"no available run{' of ' + dataset if dataset else ''} in {args.json}")
    fig, axes = plt.subplots(3, len(chosen), figsize=(5.2 * len(chosen), 9), sharex="col", sharey="row",
                             squeeze=False)
    for col, (run, key, label) in enumerate(chosen):
        colour = COLOURS[key]
        frames = [f for f in run["frames"] if finite(f.get("time_s"))]
        t = [f["time_s"] for f in frames]
        T_ms = run["latency_target_s"] * 1000
        steps = run["steps"]
        ax = axes[0][col]
        ax.plot(t, [f["latency_s"] * 1000 for f in frames], "o-", ms=3, lw=1, color=colour, label=label)
        ax.axhline(T_ms, color="black", ls="--", lw=1, label=f"T = {T_ms:.0f} ms")
        ax.axhline(2 * T_ms, color="black", ls=":", lw=1, label="2 T")
        ax.set_yscale("log")
        plain_log_axis(ax.yaxis)
        ax.set_ylabel("latency (ms, log)")
        ax.set_title(label, fontsize=10)
        mark_steps(ax, steps)
        ax.legend(fontsize=7, loc="upper right")
        ax = axes[1][col]
        ax.plot(t, [f["ms_ssim"] for f in frames], "o-", ms=3, lw=1, color=colour, label=label)
        ax.set_ylabel("MS-SSIM (1 = the reference)")
        mark_steps(ax, steps)
        ax.legend(fontsize=7, loc="lower right")
        ax = axes[2][col]
        end = max(t + [steps[-1]["at_s"]]) if t else steps[-1]["at_s"]
        st_x = [st["at_s"] for st in steps] + [end]
        st_y = [st["rate_bps"] / 1e6 for st in steps] + [steps[-1]["rate_bps"] / 1e6]
        ax.step(st_x, st_y, where="post", color="black", lw=1.5, label="tc tbf rate")
        share = run.get("payload_share")
        if finite(share) and share < 1:
            # What TWCC measures and the encoders are told: the payload tbf leaves.
            ax.step(st_x, [y * share for y in st_y], where="post", color="#777777", lw=1, ls="--",
                    label=f"payload rate (x {share:.3f})")
        est = [(f["time_s"], f["estimate_bps"] / 1e6) for f in frames if finite(f.get("estimate_bps"))]
        if est:
            ax.plot([e[0] for e in est], [e[1] for e in est], "o", ms=3, color=colour,
                    label="balanceenc's estimate")
        if finite(run.get("fixed_bitrate_bps")):
            ax.axhline(run["fixed_bitrate_bps"] / 1e6, color=colour, ls="--", lw=1.2, label="x264 bitrate (fixed)")
        ax.set_yscale("log")
        plain_log_axis(ax.yaxis)
        ax.set_ylabel("rate (MB/s, log)")
        ax.set_xlabel("time of the request since the run's first (s)")
        mark_steps(ax, steps, label_rates=True)
        ax.legend(fontsize=7, loc="best")
        for row in axes:
            row[col].grid(True, alpha=0.3)
    first = chosen[0][0]
    fig.suptitle(f"Latency and quality while the link's rate steps ({data['step_requests']} requests per step; "
                 f"dotted: the rate changes)\n{dataset}, scale {data['scale']} {data['width']}x{data['height']}, "
                 f"link {data['link']} with TWCC feedback, T = {first['latency_target_s'] * 1000:.0f} ms",
                 fontsize=10)
    fig.tight_layout(rect=(0, 0, 1, 0.96))
    save(fig, args.out)


# --- series ---------------------------------------------------------------------------


def cmd_series(args):
    with open(args.json) as fh:
        data = json.load(fh)
    # Series with a "panel" name go to one subplot per panel (in order of appearance).
    panels = []
    for s in data["series"]:
        if s.get("panel", "") not in panels:
            panels.append(s.get("panel", ""))
    panels = panels or [""]
    fig, axes = plt.subplots(1, len(panels), figsize=(8 if len(panels) == 1 else 6 * len(panels), 5),
                             squeeze=False, sharey=True)
    for ax, panel in zip(axes[0], panels):
        for s in data["series"]:
            if s.get("panel", "") != panel:
                continue
            pts = [(x, y) for x, y in zip(s["x"], s["y"]) if finite(x) and finite(y)]
            ax.plot([p[0] for p in pts], [p[1] for p in pts], marker="o", ms=4, label=s.get("label", ""))
        if data.get("band"):
            lo, hi = data["band"]
            ax.axhspan(lo, hi, color="grey", alpha=0.15, lw=0)
            ax.axhline(1.0, color="black", lw=0.8)
        if data.get("logx"):
            ax.set_xscale("log")
        if data.get("logy"):
            ax.set_yscale("log")
        ax.set_xlabel(data.get("xlabel", "x"))
        ax.set_title(panel, fontsize=9)
        ax.grid(True, alpha=0.3)
        if any(s.get("panel", "") == panel for s in data["series"]):
            ax.legend(fontsize=7)
    axes[0][0].set_ylabel(data.get("ylabel", "y"))
    fig.suptitle(data.get("title", ""), fontsize=10)
    fig.tight_layout()
    save(fig, args.out)


# --- the floor in the pipeline -------------------------------------------------------


def cmd_floor(args):
    """eval-bench results: per adaptive frame the controller's E of the frame sent
    (error_predicted) against the luma sigma_r of the frame shown (sigma_r_luma, the
    same unit), one panel per results file."""
    fig, axes = plt.subplots(1, len(args.json), figsize=(6 * len(args.json), 5), squeeze=False)
    markers = {"low": "v", "mid": "o", "high": "^"}
    for ax, path in zip(axes[0], args.json):
        with open(path) as fh:
            data = json.load(fh)
        names = []
        for c in data["configurations"]:
            if not c["name"].startswith("b:adaptive@"):
                continue
            bw = c["name"].split("@")[1]
            for f in c.get("frames", []):
                x, y = f.get("sigma_r_luma"), f.get("error_predicted")
                if not (finite(x) and finite(y)) or x <= 0 or y <= 0:
                    continue
                ds = os.path.basename(f["dataset"])
                if ds not in names:
                    names.append(ds)
                ax.scatter([x], [y], s=10, marker=markers.get(bw, "o"), color=f"C{names.index(ds)}", alpha=0.6)
        lim = ax.get_xlim()[0], ax.get_xlim()[1]
        ax.set_xscale("log")
        ax.set_yscale("log")
        xs = [1e-3, 10]
        ax.plot(xs, xs, color="black", lw=0.8)
        ax.fill_between(xs, [0.7 * v for v in xs], [1.3 * v for v in xs], color="grey", alpha=0.15, lw=0)
        ax.set_xlim(min(lim[0], 1e-3) if lim[0] > 0 else 1e-3, max(lim[1], 1.0))
        ax.set_ylim(ax.get_xlim())
        for i, n in enumerate(names):
            ax.scatter([], [], color=f"C{i}", label=n)
        for bw, m in markers.items():
            ax.scatter([], [], color="black", marker=m, label=bw)
        ax.legend(fontsize=7)
        ax.set_xlabel("measured luma sigma_r of the frame shown")
        ax.set_ylabel("controller's E of the frame sent")
        ax.set_title(f"{data.get('scale', '')} {data.get('width', '')}x{data.get('height', '')}, "
                     f"{data.get('link', '')}", fontsize=9)
        ax.grid(True, alpha=0.3)
    fig.tight_layout()
    save(fig, args.out)


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    sub = p.add_subparsers(dest="command", required=True)
    r = sub.add_parser("results", help="eval-bench's results.json: quality plots and Fig. 1")
    r.add_argument("json")
    r.add_argument("--out", help="directory for the PNGs (default: beside the JSON)")
    f = sub.add_parser("fit", help="an error-model fit, one panel per level")
    f.add_argument("json")
    f.add_argument("--out", required=True, help="the PNG to write")
    s = sub.add_parser("series", help="generic line series")
    s.add_argument("json")
    s.add_argument("--out", required=True, help="the PNG to write")
    fl = sub.add_parser("floor", help="eval-bench results: predicted against measured frame error")
    fl.add_argument("json", nargs="+")
    fl.add_argument("--out", required=True, help="the PNG to write")
    t = sub.add_parser("steps", help="eval-bench --steps' steps.json: latency, quality and rate against time")
    t.add_argument("json")
    t.add_argument("--out", required=True, help="the PNG to write")
    t.add_argument("--dataset", help="the dataset to draw (default: the first run's)")
    args = p.parse_args()
    try:
        {"results": cmd_results, "fit": cmd_fit, "series": cmd_series, "floor": cmd_floor,
         "steps": cmd_steps}[args.command](args)
    except (OSError, ValueError, KeyError, TypeError) as e:
        sys.stderr.write(f"plot_results.py {args.command}: {type(e).__name__}: {e}\n")
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
