#!/usr/bin/env python3
# SPDX-License-Identifier: LGPL-2.1-or-later
"""Frame-by-frame comparison of adaptive against other rows of one eval-bench run.

    python3 tools/eval-bench/paired.py DIR/results.json

Pairs the frames of b:adaptive@BW with those of another configuration at the same
bandwidth by (repetition, dataset, pose) and prints the per-frame MS-SSIM difference:
median, mean with a 95 % bootstrap interval (2000 resamples, fixed seed), how often
adaptive is higher / lower, and the median PSNR difference; then, per adaptive, q90
and ablation row, its time-up stops and frames below MS-SSIM 0.995. Used for the
8-repetition A/Bs of docs/results/evaluation.md ("What the runs show"): a table mean over 60
frames is decided by one to three of them, the pairs show where adaptive is better.

The frame interval treats frames as independent; they are not.  Each (repetition,
dataset) is one pipeline run, and the renderer's throughput differs from run to run
(llvmpipe's two threads on the VM's two cores: 1.1-2.0 Mrays/s for the same row six
times over, docs/results/evaluation.md), which moves every frame of the run together.  So the
second interval resamples whole runs (cluster bootstrap over the pairs of runs of
the same repetition and dataset, 2000 resamples): the one to judge a table's claim by.
"""
import json
import random
import statistics as st

from run_interval import run_interval
import sys

OTHERS = ['b:q90', 'd:full-iterations', 'd:model-floor', 'x264-best', 'jpeg-best']


def main(path):
    random.seed(1)
    with open(path) as f:
        d = json.load(f)
    c = {x['name']: x for x in d['configurations']}
    for bw in ['low', 'mid', 'high']:
        a = c.get(f'b:adaptive@{bw}')
        if not a or 'frames' not in a:
            continue
        fa = {(f['repetition'], f['dataset'], f['pose']): f for f in a['frames']}
        for other in OTHERS:
            n = f'{other}@{bw}'
            if n not in c or 'frames' not in c[n]:
                continue
            fb = {(f['repetition'], f['dataset'], f['pose']): f for f in c[n]['frames']}
            ks = sorted(set(fa) & set(fb))
            if not ks:
                continue
            m = [fa[k]['ms_ssim'] - fb[k]['ms_ssim'] for k in ks]
            boot = sorted(st.mean(random.choices(m, k=len(m))) for _ in range(2000))
            runs = {}
            for k, x in zip(ks, m):
                runs.setdefault(k[:2], []).append(x)
            rlo, rhi, nruns = run_interval(runs, random) or (float('nan'), float('nan'), len(runs))
            dpsnr = st.median(fa[k]['psnr'] - fb[k]['psnr'] for k in ks)
            print(f"{bw:4s} adaptive - {n:22s} n {len(m):3d} MS-SSIM per frame: median {st.median(m):+.5f} "
                  f"mean {st.mean(m):+.5f} (95% CI frames {boot[50]:+.5f}..{boot[1950]:+.5f}, "
                  f"runs {rlo:+.5f}..{rhi:+.5f} over {nruns}) "
                  f"adaptive higher in {sum(x > 0 for x in m)}, lower in {sum(x < 0 for x in m)}; "
                  f"PSNR median {dpsnr:+.2f} dB")
    for n in sorted(c):
        if not (n.startswith('b:adaptive') or n.startswith('d:') or n.startswith('b:q90')) or 'frames' not in c[n]:
            continue
        fs = c[n]['frames']
        low = [f for f in fs if f['ms_ssim'] < 0.995]
        print(f"  {n:24s} frames {len(fs)} time-up {sum(f['stop_reason'] == 'time-up' for f in fs)} "
              f"below 0.995 {len(low)} (of them time-up {sum(f['stop_reason'] == 'time-up' for f in low)})")


if __name__ == '__main__':
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    main(sys.argv[1])
