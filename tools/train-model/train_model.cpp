// train-model: trains the error model of the controller (paper, sec. 4).
//
// Renders representative frames fully to level 7 along a camera path, one
// resolved image per level, computes every block's table-weighted luma
// frequencies at every level (codec/level_deviation.h), turns them into the
// per-level training samples of control/training_set.h (sigma_l, sigma_{l-1}
// -> sigma_r, sigma_r->, and both quantized at the 16 alphas), fits the ridge
// regressions, writes the model file, prints the fit quality per level (R^2,
// residual spread) and draws scatter plots like the paper's Fig. 4.
//
// The encoder must compute sigma the same way: luma (Y) weighted frequencies,
// 64 per block, 0 beyond the level's count (SigmaTracker).
//
//   train-model [--out model.bin] [--plot fig4.png] [--datasets a,b,c]
//               [--volume FILE]... [--size 256x160] [--volume-size 64]
//               [--poses 8] [--device -1] [--lambda 1e-6]   (defaults: 320x192, volume 96)
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <sstream>
#include <string>
#include <vector>

#include "codec/block_levels.h"
#include "codec/level_deviation.h"
#include "control/error_model.h"
#include "control/training_set.h"
#include "render/egl_context.h"
#include "render/io/camera_path.h"
#include "render/io/datasets.h"
#include "render/io/transfer_function.h"
#include "render/io/volume.h"
#include "render/renderer.h"
#include "tools/common/cli.h"
#include "tools/common/png_write.h"

using namespace balance;

namespace {

// Adds the samples of every block of `images` (one per level 0..7).
void collect(const std::vector<std::vector<uint8_t>> &images, int w, int h, TrainingSet &set) {
  const int bx = (w + 7) / 8, by = (h + 7) / 8;
  std::array<std::vector<float>, kNumLevels> freqs;
  for (auto &f : freqs) f.resize(192);
  for (int y = 0; y < by; ++y)
    for (int x = 0; x < bx; ++x) {
      std::array<const float *, kNumLevels> ptr{};
      for (int l = 0; l < kNumLevels; ++l) {
        ImageView v{images[l].data(), static_cast<size_t>(w) * 4, w, h};
        block_weighted_frequencies(v, x, y, l, freqs[l].data());
        ptr[l] = freqs[l].data();  // the first 64 are luma
      }
      for (const BlockSample &s : block_samples(ptr)) set.add(s);
    }
}

// Fig. 4-like scatter plots: one panel per level 0..6, x = sigma_l, y = sigma_r,
// colour = sigma_{l-1} (blue low, red high), black curves = the fit at the 25th,
// 50th and 75th percentile of sigma_{l-1}.  Axes start at 0 and end at the
// 99th percentile of each variable.
void plot(const TrainingSet &set, const ErrorModel &model, const std::string &path) {
  const int pw = 260, ph = 220, pad = 10, panels = 7;
  const int W = panels * (pw + pad) + pad, H = ph + 2 * pad;
  std::vector<uint8_t> img(static_cast<size_t>(W) * H * 3, 255);
  auto put = [&](int x, int y, uint8_t r, uint8_t g, uint8_t b) {
    if (x < 0 || y < 0 || x >= W || y >= H) return;
    uint8_t *p = &img[(static_cast<size_t>(y) * W + x) * 3];
    p[0] = r;
    p[1] = g;
    p[2] = b;
  };
  auto pct = [](std::vector<float> v, double q) {
    if (v.empty()) return 1.0f;
    std::sort(v.begin(), v.end());
    return v[std::min(v.size() - 1, static_cast<size_t>(q * (v.size() - 1)))];
  };
  for (int l = 0; l < panels; ++l) {
    const auto &samples = set.samples(l);
    std::vector<float> xs, ys, cs;
    for (const auto &s : samples) {
      xs.push_back(s.sigma_l);
      ys.push_back(s.sigma_r);
      cs.push_back(s.sigma_lm1);
    }
    const float xmax = std::max(pct(xs, 0.99), 1e-6f), ymax = std::max(pct(ys, 0.99), 1e-6f);
    const float cmax = std::max(pct(cs, 0.95), 1e-6f);
    const int ox = pad + l * (pw + pad), oy = pad;
    for (int i = 0; i < pw; ++i) put(ox + i, oy + ph - 1, 0, 0, 0), put(ox + i, oy, 200, 200, 200);
    for (int j = 0; j < ph; ++j) put(ox, oy + j, 0, 0, 0), put(ox + pw - 1, oy + j, 200, 200, 200);
    for (const auto &s : samples) {
      const int px = ox + static_cast<int>(s.sigma_l / xmax * (pw - 1));
      const int py = oy + ph - 1 - static_cast<int>(s.sigma_r / ymax * (ph - 1));
      if (px >= ox + pw || py < oy) continue;
      const float t = std::min(1.0f, s.sigma_lm1 / cmax);
      put(px, py, static_cast<uint8_t>(40 + 215 * t), 60, static_cast<uint8_t>(255 - 215 * t));
    }
    for (double q : {0.25, 0.5, 0.75}) {
      const double c = pct(cs, q);
      const uint8_t shade = static_cast<uint8_t>(q == 0.5 ? 0 : 90);
      for (int i = 0; i < pw; ++i) {
        const double x = xmax * i / (pw - 1);
        const double y = model.sigma_r(l, x, c);
        const int py = oy + ph - 1 - static_cast<int>(y / ymax * (ph - 1));
        if (py >= oy && py < oy + ph) put(ox + i, py, shade, shade, shade), put(ox + i, py + 1, shade, shade, shade);
      }
    }
  }
  write_png(path, img.data(), W, H, 3);
}

}  // namespace

int main(int argc, char **argv) {
  std::string out = "model.bin", plot_path, datasets = "marschner-lobb,supernova,rayleigh-taylor", size = "320x192";
  std::vector<std::string> files;
  int volume_size = 96, poses = 8, device = -1;
  double lambda_rel = FitOptions{}.lambda_rel;
  for (int i = 1; i < argc; ++i) {
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "train-model: %s needs a value\n", argv[i]);
        std::exit(2);
      }
      return argv[++i];
    };
    const std::string a = argv[i];
    if (a == "--out") out = next();
    else if (a == "--plot") plot_path = next();
    else if (a == "--datasets") datasets = next();
    else if (a == "--volume") files.push_back(next());
    else if (a == "--size") size = next();
    else if (a == "--volume-size") volume_size = std::stoi(next());
    else if (a == "--poses") poses = std::max(1, std::stoi(next()));
    else if (a == "--device") device = std::stoi(next());
    else if (a == "--lambda") lambda_rel = std::stod(next());
    else {
      std::fprintf(stderr, "usage: %s [--out F] [--plot F.png] [--datasets a,b] [--volume FILE]... "
                           "[--size WxH] [--volume-size N] [--poses N] [--device N]\n", argv[0]);
      return 2;
    }
  }
  try {
    const auto wh = split_list(size, 'x');
    if (wh.size() != 2) throw std::runtime_error("--size must be WxH");
    const int w = std::stoi(wh[0]), h = std::stoi(wh[1]);
    EglContext egl(device);
    EglContext::ScopedCurrent current(egl);
    ProgressiveRenderer r;
    r.resize(w, h);
    TrainingSet set(200000);
    // A short orbit standing for a user's interaction: around and a little up.
    std::vector<CameraKey> keys;
    for (int k = 0; k <= 4; ++k)
      keys.push_back({static_cast<double>(k), {k * 80.0 + 10.0, 10.0 + 12.0 * (k % 3), 2.4 - 0.15 * k, 35.0}});
    const CameraPath path = CameraPath::from_keys(keys, "training orbit");

    std::vector<std::pair<std::string, Volume>> sources;
    for (const auto &d : split_list(datasets, ',')) sources.emplace_back(d, make_dataset(d, volume_size));
    for (const auto &f : files) sources.emplace_back(f, load_volume(f));
    for (const auto &[name, vol] : sources) {
      r.set_volume(vol);
      r.set_transfer_function(tf_preset(dataset_default_tf(name)));
      for (int p = 0; p < poses; ++p) {
        const CameraPose pose = path.at(path.duration() * p / std::max(1, poses - 1));
        Scene scene;
        scene.camera.azimuth = pose.azimuth;
        scene.camera.elevation = pose.elevation;
        scene.camera.distance = pose.distance;
        scene.camera.fov = pose.fov;
        scene.window_low = vol.window_low;
        scene.window_high = vol.window_high;
        scene.features.shading = true;
        std::vector<std::vector<uint8_t>> images(kNumLevels, std::vector<uint8_t>(static_cast<size_t>(w) * h * 4));
        r.begin_frame(scene);
        r.advance({}, 0);
        for (int l = 0; l < kNumLevels; ++l) {
          if (l > 0) r.advance_uniform(0);
          r.resolve(images[l].data());
        }
        collect(images, w, h, set);
      }
      std::fprintf(stderr, "train-model: %s done\n", name.c_str());
    }
    FitOptions fo;
    fo.lambda_rel = lambda_rel;
    const FitResult fit = set.fit(fo);
    fit.model.save(out);
    std::printf("# Error model fit (%s)\n\n%s; %zu sources x %d poses at %dx%d.\n\n", out.c_str(),
                egl.description().c_str(), sources.size(), poses, w, h);
    std::printf("| level | samples | R^2 sigma_r | RMSE | p90 abs | R^2 sigma_r-> | R^2 sigma_r at alpha 1.0 | condition |\n|---|---|---|---|---|---|---|---|\n");
    int k_alpha1 = 0;
    for (int k = 0; k < kNumAlphas; ++k)
      if (std::abs(alpha_grid()[k] - 1.0) < std::abs(alpha_grid()[k_alpha1] - 1.0)) k_alpha1 = k;
    for (int l = 0; l < kNumLevels; ++l) {
      const LevelFitStats &s = fit.stats[l];
      std::printf("| %d | %zu | %.3f | %.4f | %.4f | %.3f | %.3f | %.3g |\n", l, s.samples, s.current.r2,
                  s.current.rmse, s.current.p90_abs, s.next.r2, s.q_current[k_alpha1].r2, s.condition);
    }
    // Consistency along refinement: the mean predicted and true sigma_r per level
    // (a controller compares levels, so predictions should fall as the truth does).
    std::printf("\n| level | mean true sigma_r | mean predicted | mean predicted sigma_r-> | mean true sigma_r-> |\n|---|---|---|---|---|\n");
    for (int l = 0; l < kNumLevels; ++l) {
      double t = 0, p = 0, pn = 0, tn = 0;
      const auto &ss = set.samples(l);
      for (const auto &x : ss) {
        t += x.sigma_r;
        p += fit.model.sigma_r(l, x.sigma_l, x.sigma_lm1);
        pn += fit.model.sigma_r_next(l, x.sigma_l, x.sigma_lm1);
        tn += x.sigma_r_next;
      }
      const double n = std::max<size_t>(1, ss.size());
      std::printf("| %d | %.4f | %.4f | %.4f | %.4f |\n", l, t / n, p / n, pn / n, tn / n);
    }
    // What the controller computes: E = RMS over blocks of the per-block
    // predictions.  A fit of the conditional mean loses the residual spread, so
    // RMS(predicted) < RMS(true) by how much the fit cannot explain; the ratio
    // per level and alpha shows whether E_now and E_next (different levels and
    // alphas) are compared on one footing.
    std::printf("\nRMS true / RMS predicted quantized sigma_r, without -> with the model's RMS factors (in "
                "brackets: RMS true), per level and alpha:\n\n| level");
    const double show[] = {0.02, 0.2, 1.0, 2.5, 5.0, 10.0};
    std::vector<int> ks;
    for (double a : show) {
      int best = 0;
      for (int k = 0; k < kNumAlphas; ++k)
        if (std::abs(std::log(alpha_grid()[k] / a)) < std::abs(std::log(alpha_grid()[best] / a))) best = k;
      ks.push_back(best);
      std::printf(" | alpha %.3g", alpha_grid()[best]);
    }
    std::printf(" |\n|---|---|---|---|---|---|---|\n");
    for (int l = 0; l < kNumLevels; ++l) {
      std::printf("| %d", l);
      const auto &ss = set.samples(l);
      for (int k : ks) {
        double t2 = 0, p2 = 0;
        for (const auto &x : ss) {
          const double pr = fit.model.sigma_r_quantized(l, x.sigma_l, x.sigma_lm1, alpha_grid()[k]);
          t2 += double(x.sigma_r_q[k]) * x.sigma_r_q[k];
          p2 += pr * pr;
        }
        const double f = fit.model.rms_factor(l, alpha_grid()[k], false);
        std::printf(" | %.3f -> %.3f (%.3f)", p2 > 0 ? std::sqrt(t2 / p2) : NAN, p2 > 0 ? std::sqrt(t2 / p2) / f : NAN,
                    std::sqrt(t2 / std::max<size_t>(1, ss.size())));
      }
      std::printf(" |\n");
    }
    if (!plot_path.empty()) plot(set, fit.model, plot_path);
  } catch (const std::exception &e) {
    std::fprintf(stderr, "train-model: %s\n", e.what());
    return 1;
  }
  return 0;
}
