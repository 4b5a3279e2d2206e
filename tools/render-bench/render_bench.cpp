// SPDX-License-Identifier: LGPL-2.1-or-later
// render-bench: what accuracy costs in time, for the progressive raycaster.
//
// For each dataset and frame size it prints
//   - throughput: samples/s and ray passes/s of a direct level-7 render;
//   - the cost of each effect: render time with shading off/on, jitter, a clip
//     box, and ray steps 1, 0.5 and 0.25 voxel, as ratios to the plain render;
//   - per level l = 0..7: the cumulative render time of uniform refinement to l
//     and the PSNR of the level-l image against the level-7 reference.
// Times are medians of --repeat runs (default 5), the variants measured
// round-robin so that machine noise hits them alike.  Markdown on stdout.
//
//   render-bench [--sizes 128x96,256x192] [--datasets a,b] [--volume-size 64]
//                [--repeat 3] [--device -1]
//   render-bench peer [...]   against VTK's volume mappers (peer_bench.h)
//   render-bench scale [...]  the costs as the volume grows (scale_bench.h)
//   render-bench frame [...]  the phases of a frame-time=0 render (frame_bench.h)
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <sstream>
#include <string>
#include <vector>

#include "render/egl_context.h"
#include "render/io/datasets.h"
#include "render/io/transfer_function.h"
#include "render/renderer.h"
#include "tools/common/cli.h"
#include "tools/render-bench/bench_stats.h"
#include "tools/render-bench/frame_bench.h"
#include "tools/render-bench/peer_bench.h"
#include "tools/render-bench/scale_bench.h"

using namespace balance;

namespace {

double median(std::vector<double> v) { return bench_median(std::move(v)); }

double psnr(const std::vector<uint8_t> &a, const std::vector<uint8_t> &b) { return rgba_psnr(a, b); }

struct Timing {
  double seconds = 0;
  uint64_t samples = 0, rays = 0;
};

// Direct render: all blocks to level 7 in one iteration.
Timing direct(ProgressiveRenderer &r, const Scene &scene) {
  std::vector<uint32_t> tasks;
  const int w = r.grid().width(), h = r.grid().height();
  for (int y = 0; y < ((h + 7) / 8) * 8; ++y)
    for (int x = 0; x < ((w + 7) / 8) * 8; ++x)
      for (uint32_t p = 0; p < 4; ++p) tasks.push_back(pack_task(x, y, p));
  r.begin_frame(scene);
  const CastStats s = r.raycaster().cast(tasks, scene);
  return {s.seconds, s.samples, s.rays};
}

}  // namespace

void print_usage(FILE *out, const char *argv0) {
  std::fprintf(out,
               "usage: %s [--sizes WxH,...] [--datasets a,b] [--volume-size N] [--repeat N] [--device N]\n"
               "       %s peer [options]   (%s peer --help)\n"
               "       %s scale [options]  (%s scale --help)\n"
               "       %s frame --volumes A,B [--size WxH] [--tfs a,b] [--repeat N]   (frame_bench.cpp)\n",
               argv0, argv0, argv0, argv0, argv0, argv0);
}

int main(int argc, char **argv) {
  if (argc > 1 && (!std::strcmp(argv[1], "peer") || !std::strcmp(argv[1], "--peer")))
    return run_peer_bench(argc - 1, argv + 1);
  if (argc > 1 && !std::strcmp(argv[1], "scale")) return run_scale_bench(argc - 1, argv + 1);
  if (argc > 1 && !std::strcmp(argv[1], "frame")) return run_frame_bench(argc - 1, argv + 1);
  std::string sizes = "128x96,256x192", datasets = "marschner-lobb,supernova,rayleigh-taylor";
  int volume_size = 64, repeat = 5, device = -1;
  for (int i = 1; i < argc; ++i) {
    auto next = [&](const char *name) -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "render-bench: %s needs a value\n", name);
        std::exit(2);
      }
      return argv[++i];
    };
    if (!std::strcmp(argv[i], "--sizes"))
      sizes = next("--sizes");
    else if (!std::strcmp(argv[i], "--datasets"))
      datasets = next("--datasets");
    else if (!std::strcmp(argv[i], "--volume-size"))
      volume_size = std::stoi(next("--volume-size"));
    else if (!std::strcmp(argv[i], "--repeat"))
      repeat = std::max(1, std::stoi(next("--repeat")));
    else if (!std::strcmp(argv[i], "--device"))
      device = std::stoi(next("--device"));
    else if (!std::strcmp(argv[i], "--help") || !std::strcmp(argv[i], "-h")) {
      print_usage(stdout, argv[0]);
      return 0;
    } else {
      print_usage(stderr, argv[0]);
      return 2;
    }
  }
  try {
    EglContext egl(device);
    EglContext::ScopedCurrent current(egl);
    std::printf("# render-bench\n\nDevice: %s. Volume size %d^3 (dataset edge), median of %d runs.\n\n",
                egl.description().c_str(), volume_size, repeat);
    ProgressiveRenderer r;
    for (const std::string &ds : split_list(datasets, ',')) {
      const Volume vol = make_dataset(ds, volume_size);
      r.set_volume(vol);
      r.set_transfer_function(tf_preset(dataset_default_tf(ds)));
      for (const std::string &sz : split_list(sizes, ',')) {
        const auto wh = split_list(sz, 'x');
        if (wh.size() != 2) throw std::runtime_error("bad size " + sz);
        const int w = std::stoi(wh[0]), h = std::stoi(wh[1]);
        r.resize(w, h);
        Scene base;
        base.window_low = vol.window_low;
        base.window_high = vol.window_high;
        base.features.shading = false;

        std::printf("## %s, %dx%d\n\n", ds.c_str(), w, h);
        // Effects.
        struct Variant {
          const char *name;
          Scene scene;
        };
        std::vector<Variant> variants;
        variants.push_back({"plain (step 0.5)", base});
        Scene s = base;
        s.features.shading = true;
        variants.push_back({"+ shading", s});
        s = base;
        s.features.jitter = true;
        variants.push_back({"+ jitter", s});
        s = base;
        s.features.clip = true;
        s.clip_lo = glm::vec3(0.0f);
        s.clip_hi = glm::vec3(1.0f, 1.0f, 0.5f);
        variants.push_back({"+ clip box (half)", s});
        s = base;
        s.step_voxels = 1.0;
        variants.push_back({"step 1.0", s});
        s = base;
        s.step_voxels = 0.25;
        variants.push_back({"step 0.25", s});
        std::printf("| variant | render ms | ratio | Msamples/s | Mrays/s |\n|---|---|---|---|---|\n");
        // Round-robin over the variants, so machine noise hits them alike.
        std::vector<std::vector<double>> t(variants.size());
        std::vector<Timing> last(variants.size());
        for (const Variant &v : variants) direct(r, v.scene);  // compile, warm caches
        for (int k = 0; k < repeat; ++k)
          for (size_t i = 0; i < variants.size(); ++i) {
            last[i] = direct(r, variants[i].scene);
            t[i].push_back(last[i].seconds);
          }
        const double plain = median(t[0]);
        for (size_t i = 0; i < variants.size(); ++i) {
          const double m = median(t[i]);
          std::printf("| %s | %.1f | %.2f | %.1f | %.2f |\n", variants[i].name, 1e3 * m, m / plain,
                      last[i].samples / m / 1e6, last[i].rays / m / 1e6);
        }
        // Levels.
        std::vector<uint8_t> ref(size_t(w) * h * 4), img(ref.size());
        direct(r, base);
        r.raycaster().resolve(std::vector<int8_t>(size_t(r.grid().block_count()), 7), base, ref.data());
        std::vector<std::vector<double>> cum(8);
        std::vector<double> quality(8);
        for (int k = 0; k < repeat; ++k) {
          r.begin_frame(base);
          double t = r.advance({}, 0).seconds;
          for (int l = 0; l <= 7; ++l) {
            if (l > 0) t += r.advance_uniform(0).seconds;
            cum[l].push_back(t);
            r.resolve(img.data());
            quality[l] = psnr(img, ref);
          }
        }
        std::printf(
            "\n| level | cumulative render ms | share of level 7 | PSNR vs level 7 (dB) |\n|---|---|---|---|\n");
        const double full = median(cum[7]);
        for (int l = 0; l <= 7; ++l)
          std::printf("| %d | %.1f | %.3f | %s |\n", l, 1e3 * median(cum[l]), median(cum[l]) / full,
                      std::isinf(quality[l]) ? "inf (reference)" : std::to_string(quality[l]).substr(0, 5).c_str());
        std::printf("\n");
      }
    }
  } catch (const std::exception &e) {
    std::fprintf(stderr, "render-bench: %s\n", e.what());
    return 1;
  }
  return 0;
}
