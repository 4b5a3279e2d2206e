#!/usr/bin/env python3
# SPDX-License-Identifier: LGPL-2.1-or-later
"""Plots measure_still_exact's lines (docs/results/still-views.md): bytes and
time from the camera stopping to the exact image, per frame size and bandwidth,
against the level-7 image sent once as PNG and as lossless WebP.
usage: plot_still_views.py MEASUREMENTS.txt OUT.png"""
import re
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

LINE = re.compile(r"size (\d+)x(\d+) bandwidth (\d+) .*?exact at ([\d.]+) s after (\d+) B.*?png (\d+) B.*?webp lossless (\d+) B")


def main():
    rows = []
    for line in open(sys.argv[1]):
        m = LINE.search(line)
        if m:
            w, h, bw, t, b, png, webp = m.groups()
            rows.append((f"{w}x{h}", int(bw), float(t), int(b), int(png), int(webp)))
    fig, (ax_b, ax_t) = plt.subplots(1, 2, figsize=(11, 4))
    labels = [f"{s}\n{bw / 1e6:.2f} MB/s" for s, bw, *_ in rows]
    x = range(len(rows))
    ax_b.bar([i - 0.27 for i in x], [r[3] / 1e3 for r in rows], 0.27, label="balance, to exact")
    ax_b.bar(x, [r[4] / 1e3 for r in rows], 0.27, label="PNG once")
    ax_b.bar([i + 0.27 for i in x], [r[5] / 1e3 for r in rows], 0.27, label="lossless WebP once")
    ax_b.set_ylabel("kB")
    ax_b.set_yscale("log")
    ax_t.bar([i - 0.2 for i in x], [r[2] for r in rows], 0.4, label="balance: camera stop to exact")
    ax_t.bar([i + 0.2 for i in x], [r[4] / r[1] for r in rows], 0.4, label="PNG transfer at the bandwidth")
    ax_t.set_ylabel("s")
    ax_t.set_yscale("log")
    for ax in (ax_b, ax_t):
        ax.set_xticks(list(x))
        ax.set_xticklabels(labels, fontsize=7, rotation=45)
        ax.legend(fontsize=7)
    fig.suptitle("A still view of brainsmall to the exact level-7 image (latency 150 ms, balanceshaper link)")
    fig.tight_layout()
    fig.savefig(sys.argv[2], dpi=110)


if __name__ == "__main__":
    main()
