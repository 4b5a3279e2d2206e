#!/usr/bin/env python3
# SPDX-License-Identifier: LGPL-2.1-or-later
"""The claims of docs/results/evaluation.md from an eval-bench results.json: per bandwidth,
adaptive against the best baseline (in MS-SSIM and in PSNR) among those that keep
at least 95 % of the requests within T, the margin and the repetition ranges.

A margin below 0 is judged against the run-to-run noise: the renderer's
throughput differs between pipeline runs of the same row (llvmpipe on two cores,
docs/results/evaluation.md), and it moves every frame of a run together.  So the verdict
comes with a 95 % bootstrap interval of the mean per-frame difference that
resamples whole runs (the frames of one repetition and dataset, paired by pose
with the baseline's; 2000 resamples, fixed seed):
  HOLDS  margin >= 0,
  TIE    margin < 0 but the interval reaches above 0 (not distinguishable from
         equal at this number of runs),
  FAILS  the whole interval is below 0.

Usage: claims.py DIR/results.json"""
import json, random, sys
from run_interval import run_interval
d = json.load(open(sys.argv[1]))
cfg = {c['name']: c for c in d['configurations'] if c.get('available', True)}
def run_interval_of(a, b, k):
    """95 % interval of the mean per-frame a - b in k, resampling runs; None without frames."""
    fb = {(f['repetition'], f['dataset'], f['pose']): f for f in b.get('frames', [])}
    runs = {}
    for f in a.get('frames', []):
        g = fb.get((f['repetition'], f['dataset'], f['pose']))
        if g is not None:
            runs.setdefault((f['repetition'], f['dataset']), []).append(f[k] - g[k])
    return run_interval(runs, random.Random(1))
def verdict(m, ci):
    if m >= 0: return 'HOLDS'
    if ci and ci[1] > 0: return 'TIE'
    return 'FAILS'
def rng(c, k):
    v = [r[k] for r in c.get('repetitions', [])] or [c[k]]
    return min(v), max(v)
print(f"{d['scale']} {d['width']}x{d['height']} link {d['link']} reps {d['repetitions']} {d['seconds']:.0f} s")
for bw in ('low', 'mid', 'high'):
    a = cfg.get(f'b:adaptive@{bw}')
    if not a: continue
    # Baselines: the fixed qualities (b:qN) and x264 / JPEG; not the method's own
    # ablation rows (d:, the adaptive controller with a part switched off).
    base = [n for n in cfg if n.endswith('@' + bw) and n != f'b:adaptive@{bw}' and '/ft' not in n
            and not n.startswith('d:')]
    print(f"  {bw}: adaptive MS-SSIM {a['ms_ssim']:.4f} ({rng(a,'ms_ssim')[0]:.4f}..{rng(a,'ms_ssim')[1]:.4f}) PSNR {a['psnr']:.2f} "
          f"({rng(a,'psnr')[0]:.2f}..{rng(a,'psnr')[1]:.2f}) within T {100*a['within_target']:.1f}%")
    if not base: print("     no baseline at this bandwidth in this run (--only?)")
    for k in ('ms_ssim', 'psnr') if base else ():
        ok = [n for n in base if cfg[n]['within_target'] >= 0.95] or base
        best = max(ok, key=lambda n: cfg[n][k])
        over = max(base, key=lambda n: cfg[n][k])
        if over != best: print(f"     ({k}: {over} {cfg[over][k]:.4f} is higher but holds T for {100*cfg[over]['within_target']:.0f}%)")
        b = cfg[best]
        m = a[k] - b[k]
        lo, hi = rng(b, k)
        extra = f" frame-time {b.get('frame_time_fraction', '')}" if 'best' in best else ''
        ci = run_interval_of(a, b, k)
        cis = f" (runs {ci[0]:+.4f}..{ci[1]:+.4f} over {ci[2]})" if ci else ''
        print(f"     {k:8s} best baseline {best:18s} {b[k]:.4f} ({lo:.4f}..{hi:.4f}) in-T {100*b['within_target']:.0f}%{extra}  margin {m:+.4f}{cis}  {verdict(m, ci)}")
    for name, prop in (('full-iterations', 'shorter-iterations=false'), ('model-floor', 'measured-floor=false')):
        d_row = cfg.get(f'd:{name}@{bw}')
        if d_row:
            print(f"     ablation d:{name}@{bw} ({prop}): MS-SSIM {d_row['ms_ssim']:.4f} "
                  f"({rng(d_row,'ms_ssim')[0]:.4f}..{rng(d_row,'ms_ssim')[1]:.4f}) PSNR {d_row['psnr']:.2f} "
                  f"in-T {100*d_row['within_target']:.0f}%")
