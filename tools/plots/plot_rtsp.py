#!/usr/bin/python3
# SPDX-License-Identifier: LGPL-2.1-or-later
"""Figures of tools/rtsp-bench (N viewers of one volray-server), from its JSON.

  plot_rtsp.py bench RTSP-BENCH.json --out FILE.png
      four panels against the number of clients: each client's share of
      requests answered within T (dots, one per client; line: the mean),
      each client's MS-SSIM against the level-7 view, and the server's CPU
      time per wall second (cores) with the frames per second per client, and
      each client's median request-to-frame latency against T.
  plot_rtsp.py views A.png B.png --out FILE.png [--titles "A" "B"]
      two client frames side by side (docs/user/remote-sessions.md's screenshot).

Only matplotlib, json and argparse.  Run with /usr/bin/python3; exit status 3
when matplotlib cannot be imported (the style of plot_results.py).
"""
import argparse
import json
import sys

NO_MATPLOTLIB = 3
try:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import matplotlib.image as mpimg
except ImportError as e:
    sys.stderr.write(f"plot_rtsp.py: matplotlib is not available to {sys.executable}: {e}\n")
    sys.exit(NO_MATPLOTLIB)

DPI = 120
COLOUR = "#d62728"      # balanceenc adaptive, as in plot_results.py
COLOUR_2 = "#1f77b4"


def save(fig, path):
    fig.savefig(path, dpi=DPI)
    plt.close(fig)
    print(f"plot {path}")


def bench(args):
    with open(args.json) as f:
        data = json.load(f)
    runs = data["runs"]
    ns = [r["clients"] for r in runs]
    fig, axes = plt.subplots(1, 4, figsize=(18, 4.6))
    for ax, key, label in ((axes[0], "share_within", f"share of requests answered within T = {data['latency_ms']} ms"),
                           (axes[1], "ms_ssim", "MS-SSIM of answering frames (1 = level-7 view)")):
        for r in runs:
            ys = [c[key] for c in r["per_client"]]
            ax.scatter([r["clients"]] * len(ys), ys, s=18, color=COLOUR, alpha=0.6)
        means = [sum(c[key] for c in r["per_client"]) / len(r["per_client"]) for r in runs]
        ax.plot(ns, means, color=COLOUR, lw=1.5, marker="o", label="mean over clients")
        ax.set_xscale("log", base=2)
        ax.set_xticks(ns)
        ax.set_xticklabels([str(n) for n in ns])
        ax.set_xlabel("clients (sessions) on one server")
        ax.set_ylabel(label)
        ax.set_ylim(0, 1.02)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    ax = axes[2]
    ax.plot(ns, [r["server_cpu_cores"] for r in runs], color=COLOUR, marker="o", label="server CPU (cores)")
    ax.set_xscale("log", base=2)
    ax.set_xticks(ns)
    ax.set_xticklabels([str(n) for n in ns])
    ax.set_xlabel("clients (sessions) on one server")
    ax.set_ylabel("server CPU time per second (cores)")
    ax.grid(alpha=0.3)
    ax2 = ax.twinx()
    ax2.plot(ns, [min(c["fps"] for c in r["per_client"]) for r in runs], color=COLOUR_2, marker="s", ls="--",
             label="frames/s, slowest client")
    ax2.set_ylabel("frames per second per client", color=COLOUR_2)
    ax2.set_ylim(0, max(1.0, 1.2 * max(c["fps"] for r in runs for c in r["per_client"])))
    ax.set_ylim(0, max(0.5, 1.2 * max(r["server_cpu_cores"] for r in runs)))
    h1, l1 = ax.get_legend_handles_labels()
    h2, l2 = ax2.get_legend_handles_labels()
    ax.legend(h1 + h2, l1 + l2, fontsize=8, loc="upper left")
    ax = axes[3]
    for r in runs:
        ys = [1e3 * c["latency_median_s"] for c in r["per_client"]]
        ax.scatter([r["clients"]] * len(ys), ys, s=18, color=COLOUR, alpha=0.6)
    ax.plot(ns, [1e3 * sum(c["latency_median_s"] for c in r["per_client"]) / len(r["per_client"]) for r in runs],
            color=COLOUR, lw=1.5, marker="o", label="median latency per client (mean)")
    ax.axhline(data["latency_ms"], color="#7f7f7f", ls=":", label=f"T = {data['latency_ms']} ms")
    ax.set_xscale("log", base=2)
    ax.set_xticks(ns)
    ax.set_xticklabels([str(n) for n in ns])
    ax.set_xlabel("clients (sessions) on one server")
    ax.set_ylabel("request sent to answering frame shown (ms)")
    ax.set_ylim(0, None)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.suptitle(f"volray-server, {data['dataset']} {data['width']}x{data['height']}, a request every "
                 f"{data['interval_ms']} ms per client for {data['seconds']:.0f} s (llvmpipe, this machine)",
                 fontsize=10)
    fig.tight_layout()
    save(fig, args.out)


def views(args):
    titles = args.titles or ["client 1", "client 2"]
    fig, axes = plt.subplots(1, len(args.images), figsize=(5 * len(args.images), 3.4))
    for ax, path, title in zip(axes, args.images, titles):
        ax.imshow(mpimg.imread(path))
        ax.set_title(title, fontsize=10)
        ax.axis("off")
    fig.tight_layout()
    save(fig, args.out)


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = p.add_subparsers(dest="cmd")
    b = sub.add_parser("bench")
    b.add_argument("json")
    b.add_argument("--out", required=True)
    v = sub.add_parser("views")
    v.add_argument("images", nargs="+")
    v.add_argument("--out", required=True)
    v.add_argument("--titles", nargs="+")
    args = p.parse_args()
    if args.cmd == "bench":
        bench(args)
    elif args.cmd == "views":
        views(args)
    else:
        p.print_help()
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
