# SPDX-License-Identifier: LGPL-2.1-or-later
"""A 95 % bootstrap interval of a mean over frames that resamples whole runs.

The frames of one pipeline run (one repetition and dataset) are not independent:
the renderer's throughput differs from run to run and moves them together
(docs/results/evaluation.md), so the resampling unit is the run.  Shared by claims.py and
paired.py."""


def run_interval(diffs_by_run, rng, resamples=2000):
    """diffs_by_run: {run: [per-frame difference, ...]}; rng: something with
    choices() (random.Random, or the random module).  Returns (lo, hi, runs) of
    the mean per frame over resampled runs, or None with fewer than two runs."""
    sums = [(sum(v), len(v)) for v in diffs_by_run.values() if v]
    if len(sums) < 2:
        return None
    boot = []
    for _ in range(resamples):
        pick = rng.choices(sums, k=len(sums))
        boot.append(sum(x for x, _ in pick) / sum(n for _, n in pick))
    boot.sort()
    return boot[resamples // 40], boot[resamples - resamples // 40], len(sums)
