// SPDX-License-Identifier: LGPL-2.1-or-later
// See scales.h.
#include "tools/eval-bench/scales.h"

#include <glib.h>

#include <algorithm>

#include "tools/eval-bench/configurations.h"
#include "tools/eval-bench/pipelines.h"

#ifndef EVAL_BENCH_SOURCE_ROOT
#define EVAL_BENCH_SOURCE_ROOT "."
#endif

namespace balance::eval {
namespace {

constexpr double kPaperT = 0.150;
constexpr int kPaperPixels = 1024 * 600;
// Below this the per-iteration overhead of the pipeline (a round trip per
// refinement step) would dominate the budget.
constexpr double kMinLatency = 0.040;

}  // namespace

bool scale_named(const std::string &name, Scale &sc) {
  const std::vector<std::string> three = {"supernova", "marschner-lobb", "rayleigh-taylor"};
  // The CI smoke test stays on the in-process shaper unless netns is asked for.
  if (name == "quick") sc = {"quick", 128, 72, 32, 3, 0.0, {"supernova"}, default_frame_time_fractions(), "shaper"};
  // The scales of 20 poses answer 5 warm-up requests first, so that the
  // delivery loop (5 reports) is running from pose 0 on, as it is in a
  // session past its first frames; with the source's first frame alone a
  // quarter of the scored frames (the first 5 of each run) planned without
  // it (docs/results/evaluation.md).  About 5 T more per run.  cpu1024 has
  // none: its 3 poses are a session's first three frames, the margin still
  // without reports (--warm-up N adds them).
  else if (name == "cpu") {
    sc = {"cpu", 256, 150, 64, 20, 0.0, three, default_frame_time_fractions()};
    sc.warm_up_requests = 5;
  } else if (name == "paper") {
    sc = {"paper", 1024, 600, 128, 20, kPaperT, three, default_frame_time_fractions()};
    sc.warm_up_requests = 5;
  }
  // The paper's frame on this CPU: T follows the measured full render at 1024x600
  // (2.4-2.8 s here, not 128 ms).  A run costs about its poses times T plus
  // 2.5 s, so that the table finishes within 20 minutes on 2 cores it has 3
  // poses, sweeps the baselines' split at 0.4 .. 0.8 T in steps of 0.1 (the
  // range where their best splits lie at the cpu scale), leaves the ablation rows (a:, c:, budget:) to the cpu
  // scale, and runs on the in-process link unless --link says otherwise (the
  // netns link's two child pipelines cost ~4 s more per run).  Built-in volumes
  // at the cpu scale's 64^3, the MRI head at its own 128x128x84.
  else if (name == "cpu1024") {
    sc = {"cpu1024",
          1024,
          600,
          64,
          3,
          0.0,
          {"tests/data/cache/brainsmall.nhdr", "supernova", "marschner-lobb"},
          {0.4, 0.5, 0.6, 0.7, 0.8},
          "shaper"};
    sc.ablations = false;
  } else
    return false;
  return true;
}

std::string scale_names() { return "quick|cpu|cpu1024|paper"; }

const std::vector<double> &paper_bandwidths() {
  static const std::vector<double> b = {2e6, 16e6, 64e6};
  return b;
}

std::vector<double> bytes_per_pixel_per_frame() {
  std::vector<double> v;
  for (double b : paper_bandwidths()) v.push_back(b * kPaperT / kPaperPixels);
  return v;
}

void derive_targets(Dataset &ds, const Scale &sc) {
  ds.latency_s = sc.latency_s > 0 ? sc.latency_s : std::max(kMinLatency, ds.full_render_s * 150.0 / 128.0);
  ds.bandwidths.clear();
  for (double bpp : bytes_per_pixel_per_frame())
    ds.bandwidths.push_back(sc.latency_s > 0 ? bpp * kPaperPixels / kPaperT
                                             : bpp * sc.width * sc.height / ds.latency_s);
}

bool resolve_dataset(const std::string &name, const Scale &sc, Dataset &ds, std::string &err) {
  ds.name = name;
  const bool is_file = name.find('.') != std::string::npos || name.find('/') != std::string::npos;
  std::string path = name;
  if (is_file && !g_file_test(path.c_str(), G_FILE_TEST_EXISTS) && !g_path_is_absolute(name.c_str())) {
    const std::string in_tree = std::string(EVAL_BENCH_SOURCE_ROOT) + "/" + name;
    if (g_file_test(in_tree.c_str(), G_FILE_TEST_EXISTS)) path = in_tree;
  }
  if (is_file && !g_file_test(path.c_str(), G_FILE_TEST_EXISTS)) {
    err = "volume file " + name +
          " not found (here or in " EVAL_BENCH_SOURCE_ROOT "); the real volumes come with `sh tests/data/fetch.sh`";
    return false;
  }
  ds.source = volume_source(name, path, sc.volume_size);
  return true;
}

}  // namespace balance::eval
