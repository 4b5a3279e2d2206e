// SPDX-License-Identifier: LGPL-2.1-or-later
// render-bench frame: the phases of volraysrc's frame-time=0 render, timed
// apart, beside the direct cast that render-bench peer reports.
//
// Per volume and transfer function (render-bench peer's scene: orbit camera,
// shading, step; peer_bench.cpp's "sparse" and "dense"), round-robin, --repeat
// times each, medians in seconds:
//   frame      begin_frame + refine_within(0) + resolve, as render-bench peer
//              times "volraysrc frame-time=0"
//   begin      begin_frame alone
//   refine     refine_within(0) alone (the task list and the cast)
//   cast       the cast inside refine (its CastStats: upload, dispatches, finish)
//   resolve    resolve into the RGBA8 image (dispatch and readback)
//   direct     one cast of every pass in raster order (render-bench peer's
//              "direct cast")
//   frame CPU, direct CPU  the process's CPU time of frame and direct (all
//              threads; less moved by other load than wall time)
//
//   render-bench frame --volumes a.nhdr,b.nii.gz [--size 1024x600] [--tfs sparse,dense]
//                      [--repeat 5] [--camera 30,20,2.2,35]
#include "tools/render-bench/frame_bench.h"

#include <chrono>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <stdexcept>
#include <string>
#include <vector>

#include "render/egl_context.h"
#include "render/io/volume.h"
#include "render/renderer.h"
#include "tools/common/cli.h"
#include "tools/render-bench/bench_stats.h"
#include "tools/render-bench/peer_bench.h"

namespace balance {

namespace {

using clock_type = std::chrono::steady_clock;

double since(clock_type::time_point t0) { return std::chrono::duration<double>(clock_type::now() - t0).count(); }

// CPU time of the whole process (llvmpipe's threads included): on a shared
// machine it moves less with the load than wall time.
double cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

}  // namespace

int run_frame_bench(int argc, char **argv) {
  std::string volumes, size = "1024x600", tfs = "sparse,dense";
  int repeat = 5;
  OrbitCamera camera;
  camera.azimuth = 30, camera.elevation = 20, camera.distance = 2.2, camera.fov = 35;
  for (int i = 1; i < argc; ++i) {
    auto next = [&](const char *name) -> std::string {
      if (i + 1 >= argc) throw std::invalid_argument(std::string(name) + " needs a value");
      return argv[++i];
    };
    const std::string a = argv[i];
    if (a == "--volumes")
      volumes = next("--volumes");
    else if (a == "--size")
      size = next("--size");
    else if (a == "--tfs")
      tfs = next("--tfs");
    else if (a == "--repeat")
      repeat = std::max(1, std::stoi(next("--repeat")));
    else if (a == "--camera") {
      const auto v = split_list(next("--camera"), ',');
      if (v.size() != 4) throw std::invalid_argument("--camera needs AZ,EL,DIST,FOV");
      camera.azimuth = std::stof(v[0]), camera.elevation = std::stof(v[1]);
      camera.distance = std::stof(v[2]), camera.fov = std::stof(v[3]);
    } else {
      std::fprintf(stderr,
                   "usage: render-bench frame --volumes A,B [--size WxH] [--tfs sparse,dense] [--repeat N] "
                   "[--camera AZ,EL,DIST,FOV]\n");
      return a == "--help" ? 0 : 2;
    }
  }
  const auto wh = split_list(size, 'x');
  if (volumes.empty() || wh.size() != 2) {
    std::fprintf(stderr, "render-bench frame: --volumes and a WxH --size are needed\n");
    return 2;
  }
  const int w = std::stoi(wh[0]), h = std::stoi(wh[1]);
  try {
    EglContext egl(-1);
    EglContext::ScopedCurrent current(egl);
    std::printf("# render-bench frame\n\n%s; %dx%d, shading on, step 0.5, median of %d.  Seconds.\n\n",
                egl.description().c_str(), w, h, repeat);
    std::printf(
        "| volume | TF | frame | begin | refine | cast in refine | resolve | direct (raster order) | "
        "frame CPU | direct CPU | samples (M) |\n|---|---|---|---|---|---|---|---|---|---|---|\n");
    ProgressiveRenderer r;
    for (const std::string &item : split_list(volumes, ',')) {
      const Volume vol = load_volume(item);
      r.set_volume(vol);
      for (const std::string &tfname : split_list(tfs, ',')) {
        r.set_transfer_function(peer_tf(tfname));
        r.resize(w, h);
        Scene scene;
        scene.camera = camera;
        scene.window_low = vol.window_low;
        scene.window_high = vol.window_high;
        scene.features.shading = true;
        scene.step_voxels = 0.5;
        std::vector<uint32_t> raster;
        for (int y = 0; y < ((h + 7) / 8) * 8; ++y)
          for (int x = 0; x < ((w + 7) / 8) * 8; ++x)
            for (uint32_t p = 0; p < 4; ++p) raster.push_back(pack_task(x, y, p));
        std::vector<uint8_t> image(size_t(w) * h * 4);
        std::vector<double> frame, begin, refine, cast, resolve, direct, frame_cpu, direct_cpu;
        uint64_t samples = 0;
        for (int k = 0; k <= repeat; ++k) {  // k = 0: warm-up
          double c0 = cpu_seconds();
          auto t0 = clock_type::now();
          r.begin_frame(scene);
          r.refine_within(0.0);
          r.resolve(image.data());
          const double f = since(t0), fc = cpu_seconds() - c0;
          t0 = clock_type::now();
          r.begin_frame(scene);
          const double b = since(t0);
          t0 = clock_type::now();
          const IterationStats s = r.refine_within(0.0);
          const double rf = since(t0);
          t0 = clock_type::now();
          r.resolve(image.data());
          const double rs = since(t0);
          r.begin_frame(scene);
          c0 = cpu_seconds();
          const CastStats d = r.raycaster().cast(raster, scene);
          const double dc = cpu_seconds() - c0;
          samples = d.samples;
          if (k == 0) continue;
          frame.push_back(f), begin.push_back(b), refine.push_back(rf), cast.push_back(s.seconds);
          resolve.push_back(rs), direct.push_back(d.seconds);
          frame_cpu.push_back(fc), direct_cpu.push_back(dc);
        }
        std::printf("| %s | %s | %.3f | %.4f | %.3f | %.3f | %.4f | %.3f | %.3f | %.3f | %.2f |\n",
                    stem_of(item).c_str(), tfname.c_str(), bench_median(frame), bench_median(begin),
                    bench_median(refine), bench_median(cast), bench_median(resolve), bench_median(direct),
                    bench_median(frame_cpu), bench_median(direct_cpu), samples * 1e-6);
        std::fflush(stdout);
      }
    }
  } catch (const std::exception &e) {
    std::fprintf(stderr, "render-bench frame: %s\n", e.what());
    return 1;
  }
  return 0;
}

}  // namespace balance
