// SPDX-License-Identifier: LGPL-2.1-or-later
// train-model: trains the error model of the controller (paper, sec. 4).
//
// Renders representative frames fully to level 7 -- every combination of
// frame size, volume (built-in datasets and real volume files) and transfer
// function, along a short camera orbit -- one resolved image per level,
// computes every block's table-weighted luma frequencies at every level
// (codec/level_deviation.h), turns them into the per-level training samples
// of control/training_set.h (sigma_l, sigma_{l-1} -> sigma_r at every level
// the block can reach, unquantized and at the 16 alphas), fits the ridge
// regressions, writes the model file, reads it back, and reports the fit per
// level and per frame size on poses held out of the fit.
//
// Balance: every frame contributes at most --blocks-per-frame blocks (evenly
// spaced), so that a 1920x1080 frame (32400 blocks) does not outweigh a
// 256x150 one (600) a fiftyfold; the last pose of every source is held out
// for the per-size report.
//
// The encoder must compute sigma the same way: luma (Y) weighted frequencies,
// 64 per block, 0 beyond the level's count (SigmaTracker).
//
//   train-model [--out model.bin] [--report-json fit.json] [--plot fig.png]
//               [--sizes 256x150,512x300,...] [--datasets a,b,c] [--volume FILE]...
//               [--tfs auto,bone,...] [--volume-size 96] [--poses 4]
//               [--blocks-per-frame 1200] [--device -1] [--lambda 1e-6]
//               [--floor-json floor.json] [--floor-plot floor.png] [--model FILE]
//
// --model FILE evaluates that model file on the rendered frames instead of
// fitting and writing one (the per-size and floor tables only).  The floor
// table (floor_report.h) compares the predicted quantization floor with the
// measured one per size and source.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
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
#include "tools/common/json_writer.h"
#include "tools/train-model/floor_report.h"

using namespace balance;

namespace {

struct Options {
  std::string out = "model.bin", report_json, plot, floor_json, floor_plot, model;
  std::vector<std::string> sizes{"256x150", "512x300", "1024x600", "1920x1080"};
  std::vector<std::string> datasets{"marschner-lobb", "supernova", "rayleigh-taylor"};
  std::vector<std::string> volumes, tfs{"auto"};
  int volume_size = 96, poses = 4, blocks_per_frame = 1200, device = -1;
  double lambda_rel = FitOptions{}.lambda_rel;
};

struct Size {
  std::string name;
  int w = 0, h = 0;
};

// Per frame size: its training samples (for its RMS factors) and the samples
// held out of the fit (for the report).
struct SizeReport {
  Size size;
  TrainingSet training{30000}, held_out{20000};
};

// Adds the samples of every `stride`-th block of `images` (one per level 0..7).
void collect(const std::vector<std::vector<uint8_t>> &images, int w, int h, size_t limit, TrainingSet &set) {
  const int bx = (w + 7) / 8, by = (h + 7) / 8;
  const size_t blocks = static_cast<size_t>(bx) * by;
  const double stride = limit > 0 && blocks > limit ? static_cast<double>(blocks) / limit : 1.0;
  std::array<std::vector<float>, kNumLevels> freqs;
  for (auto &f : freqs) f.resize(192);
  for (double pos = 0.0; pos < blocks; pos += stride) {
    const size_t b = static_cast<size_t>(pos);
    std::array<const float *, kNumLevels> ptr{};
    for (int l = 0; l < kNumLevels; ++l) {
      ImageView v{images[l].data(), static_cast<size_t>(w) * 4, w, h};
      block_weighted_frequencies(v, static_cast<int>(b % bx), static_cast<int>(b / bx), l, freqs[l].data());
      ptr[l] = freqs[l].data();  // the first 64 are luma
    }
    for (const BlockSample &s : block_samples(ptr)) set.add(s);
  }
}

// The alpha grid index nearest to `a` (log scale).
int grid_index(double a) {
  int best = 0;
  for (int k = 0; k < kNumAlphas; ++k)
    if (std::abs(std::log(alpha_grid()[k] / a)) < std::abs(std::log(alpha_grid()[best] / a))) best = k;
  return best;
}

double r2(double ss_res, double ss_tot) { return ss_tot > 0.0 ? 1.0 - ss_res / ss_tot : 1.0; }

// Fit quality of one level on a sample set: R^2 of sigma_r (unquantized, at
// the block's level), R^2 of sigma_r at alpha 1, and the calibration of the
// frame error: RMS true / RMS of frame_term() (1 = unbiased) at alpha 0.02 and 1.
struct LevelQuality {
  size_t n = 0;
  double r2_now = 1, r2_q1 = 1, cal_fine = 1, cal_q1 = 1, mean_true = 0, mean_pred = 0;
  double r2_far = 1;   // sigma_r at level 7 (quantized at 0.02) predicted from this level
  double outside = 0;  // share of inputs above the training box
};

LevelQuality level_quality(const ErrorModel &model, const std::vector<BlockSample> &ss, int l) {
  LevelQuality q;
  q.n = ss.size();
  if (ss.empty()) return q;
  const int k1 = grid_index(1.0), k0 = 0;
  double mt = 0, mq = 0;
  for (const auto &s : ss) mt += s.sigma_r_at[l], mq += s.sigma_r_q_at[l][k1];
  mt /= ss.size(), mq /= ss.size();
  double res = 0, tot = 0, res1 = 0, tot1 = 0, t0 = 0, p0 = 0, t1 = 0, p1 = 0, mp = 0, mf = 0;
  double res_far = 0, tot_far = 0;
  for (const auto &s : ss) mf += s.sigma_r_q_at[kMaxLevel][k0];
  mf /= ss.size();
  size_t out = 0;
  for (const auto &s : ss) {
    const BlockFeatures f = model.features(l, s.sigma_l, s.sigma_lm1);
    out += f.scale > 1.0;
    const double p = model.predict(f, l), pq = model.predict_quantized(f, l, alpha_grid()[k1]);
    const double pf = model.predict_quantized(f, kMaxLevel, alpha_grid()[k0]);
    mp += p;
    res += (s.sigma_r_at[l] - p) * (s.sigma_r_at[l] - p), tot += (s.sigma_r_at[l] - mt) * (s.sigma_r_at[l] - mt);
    res1 += (s.sigma_r_q_at[l][k1] - pq) * (s.sigma_r_q_at[l][k1] - pq);
    tot1 += (s.sigma_r_q_at[l][k1] - mq) * (s.sigma_r_q_at[l][k1] - mq);
    const double yf = s.sigma_r_q_at[kMaxLevel][k0];
    res_far += (yf - pf) * (yf - pf), tot_far += (yf - mf) * (yf - mf);
    const double f0 = model.frame_term(f, l, alpha_grid()[k0]), f1 = model.frame_term(f, l, alpha_grid()[k1]);
    t0 += double(s.sigma_r_q_at[l][k0]) * s.sigma_r_q_at[l][k0], p0 += f0 * f0;
    t1 += double(s.sigma_r_q_at[l][k1]) * s.sigma_r_q_at[l][k1], p1 += f1 * f1;
  }
  q.r2_now = r2(res, tot);
  q.r2_q1 = r2(res1, tot1);
  q.r2_far = r2(res_far, tot_far);
  q.cal_fine = p0 > 0 ? std::sqrt(t0 / p0) : NAN;
  q.cal_q1 = p1 > 0 ? std::sqrt(t1 / p1) : NAN;
  q.mean_true = mt;
  q.mean_pred = mp / ss.size();
  q.outside = static_cast<double>(out) / ss.size();
  return q;
}

// JSON for tools/plots/plot_results.py fit: per level a subsample of the
// training points (sigma_l, sigma_{l-1}, sigma_r) and the fitted sigma_r
// against sigma_l at the 25th, 50th and 75th percentile of sigma_{l-1}.
void write_fit_json(const TrainingSet &set, const ErrorModel &model, const std::string &title,
                    const std::string &path) {
  auto pct = [](std::vector<float> v, double q) {
    if (v.empty()) return 0.0f;
    std::sort(v.begin(), v.end());
    return v[std::min(v.size() - 1, static_cast<size_t>(q * (v.size() - 1)))];
  };
  std::ostringstream text;
  JsonWriter j(text, 0);
  j.begin_object().key("title").value(title).key("xlabel").value("sigma_l").key("ylabel").value("sigma_r");
  j.key("levels").begin_array();
  for (int l = 0; l < kMaxLevel; ++l) {
    const auto &ss = set.samples(l);
    // Percentiles over the blocks that changed at all: most blocks of a frame are
    // empty space (every sigma 0), and their percentiles would all be 0.
    std::vector<float> xs, ys;
    for (const auto &s : ss) {
      xs.push_back(s.sigma_l);
      if (s.sigma_lm1 > 1e-4f) ys.push_back(s.sigma_lm1);
    }
    if (ys.empty()) ys.push_back(0.0f);
    const double xmax = std::max(pct(xs, 0.99), 1e-6f);
    j.begin_object().key("level").value(l).key("points").begin_array();
    const size_t step = std::max<size_t>(1, ss.size() / 3000);
    for (size_t i = 0; i < ss.size(); i += step)
      j.begin_array().value(ss[i].sigma_l).value(ss[i].sigma_lm1).value(ss[i].sigma_r()).end_array();
    j.end_array().key("curves").begin_array();
    for (double q : {0.25, 0.5, 0.75}) {
      const double y = pct(ys, q);
      char label[64];
      std::snprintf(label, sizeof label, "fit at sigma_l-1 = %.3g (p%d of changed blocks)", y,
                    static_cast<int>(q * 100));
      j.begin_object().key("label").value(label).key("x").begin_array();
      for (int i = 0; i <= 40; ++i) j.value(xmax * i / 40);
      j.end_array().key("y").begin_array();
      for (int i = 0; i <= 40; ++i) j.value(model.sigma_r(l, xmax * i / 40, y));
      j.end_array().end_object();
    }
    j.end_array().end_object();
  }
  j.end_array().end_object();
  write_text_file(path, text.str());
}

// The per-size table of `model` on the held-out poses (markdown, stdout).
void print_size_table(const ErrorModel &model, const std::vector<SizeReport> &reports) {
  std::printf(
      "\n## Per frame size (held-out poses)\n\nR^2 of sigma_r at the block's level, unquantized and at "
      "alpha 1; R^2 of the level-7 error at alpha 0.02 predicted from level l (the outlook's farthest "
      "prediction); calibration of the frame error with the size's RMS factors, RMS true / RMS "
      "predicted frame term at alpha 0.02 and 1 (1 = unbiased); mean true / predicted sigma_r; share of blocks above "
      "the training box "
      "(predicted by the homogeneous extension, control/error_model.h).\n\n");
  std::printf(
      "| size | level | blocks | R^2 | R^2 a=1 | R^2 far | cal. a=0.02 | cal. a=1 | mean true / pred. | above box |\n"
      "|---|---|---|---|---|---|---|---|---|---|\n");
  for (const auto &rep : reports)
    for (int l = 0; l < kNumLevels; ++l) {
      const ErrorModel sized = model.for_frame(double(rep.size.w) * rep.size.h);
      const LevelQuality q = level_quality(sized, rep.held_out.samples(l), l);
      std::printf("| %s | %d | %zu | %.3f | %.3f | %.3f | %.3f | %.3f | %.4f / %.4f | %.2f %% |\n",
                  rep.size.name.c_str(), l, q.n, q.r2_now, q.r2_q1, q.r2_far, q.cal_fine, q.cal_q1, q.mean_true,
                  q.mean_pred, 100.0 * q.outside);
    }
}

// On stdout for --help (exit 0), else on stderr (exit 2).
int usage(const char *argv0, std::FILE *to = stderr) {
  std::fprintf(to,
               "usage: %s [--out F] [--report-json F.json] [--plot F.png] [--sizes WxH,...] [--size WxH]\n"
               "          [--datasets a,b] [--volume FILE]... [--tfs auto,bone,...] [--volume-size N]\n"
               "          [--poses N] [--blocks-per-frame N] [--device N] [--lambda X]\n"
               "          [--floor-json F.json] [--floor-plot F.png] [--model FILE]\n",
               argv0);
  return to == stdout ? 0 : 2;
}

}  // namespace

int main(int argc, char **argv) {
  if (help_asked(argc, argv)) return usage(argv[0], stdout);
  Options o;
  for (int i = 1; i < argc; ++i) {
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "train-model: %s needs a value\n", argv[i]);
        std::exit(2);
      }
      return argv[++i];
    };
    const std::string a = argv[i];
    if (a == "--out")
      o.out = next();
    else if (a == "--report-json")
      o.report_json = next();
    else if (a == "--plot")
      o.plot = next();
    else if (a == "--datasets")
      o.datasets = split_list(next(), ',');
    else if (a == "--volume")
      o.volumes.push_back(next());
    else if (a == "--sizes")
      o.sizes = split_list(next(), ',');
    else if (a == "--size")
      o.sizes = {next()};
    else if (a == "--tfs")
      o.tfs = split_list(next(), ',');
    else if (a == "--volume-size")
      o.volume_size = std::stoi(next());
    else if (a == "--poses")
      o.poses = std::max(1, std::stoi(next()));
    else if (a == "--blocks-per-frame")
      o.blocks_per_frame = std::max(0, std::stoi(next()));
    else if (a == "--device")
      o.device = std::stoi(next());
    else if (a == "--lambda")
      o.lambda_rel = std::stod(next());
    else if (a == "--floor-json")
      o.floor_json = next();
    else if (a == "--floor-plot")
      o.floor_plot = next();
    else if (a == "--model")
      o.model = next();
    else
      return usage(argv[0]);
  }
  try {
    std::vector<Size> sizes;
    for (const auto &s : o.sizes) {
      const auto wh = split_list(s, 'x');
      if (wh.size() != 2) throw std::runtime_error("a size must be WxH, not \"" + s + "\"");
      sizes.push_back({s, std::stoi(wh[0]), std::stoi(wh[1])});
    }
    // A model to evaluate is read before the rendering, so that a bad file fails at once.
    const ErrorModel evaluated = o.model.empty() ? ErrorModel() : ErrorModel::load(o.model);
    EglContext egl(o.device);
    EglContext::ScopedCurrent current(egl);
    ProgressiveRenderer r;
    TrainingSet set(60000);  // the fit: every size's training samples
    std::vector<SizeReport> reports;
    // A short orbit standing for a user's interaction: around and a little up.
    std::vector<CameraKey> keys;
    for (int k = 0; k <= 4; ++k)
      keys.push_back({static_cast<double>(k), {k * 80.0 + 10.0, 10.0 + 12.0 * (k % 3), 2.4 - 0.15 * k, 35.0}});
    const CameraPath path = CameraPath::from_keys(keys, "training orbit");

    std::vector<std::pair<std::string, Volume>> sources;
    for (const auto &d : o.datasets) sources.emplace_back(d, make_dataset(d, o.volume_size));
    for (const auto &f : o.volumes) sources.emplace_back(f, load_volume(f));
    size_t frames = 0;
    // The held-out frames' samples per (size, source) at the floor's levels.
    std::map<std::pair<std::string, std::string>, std::vector<BlockSample>> floor_samples;
    for (const Size &sz : sizes) {
      r.resize(sz.w, sz.h);
      reports.push_back({sz});
      for (const auto &[name, vol] : sources) {
        r.set_volume(vol);
        for (const auto &tf_name : o.tfs) {
          const bool builtin = std::find(o.datasets.begin(), o.datasets.end(), name) != o.datasets.end();
          r.set_transfer_function(tf_preset(tf_name == "auto" ? dataset_default_tf(builtin ? name : "") : tf_name));
          for (int p = 0; p < o.poses; ++p) {
            const CameraPose pose = path.at(path.duration() * p / std::max(1, o.poses - 1));
            Scene scene;
            scene.camera.azimuth = pose.azimuth;
            scene.camera.elevation = pose.elevation;
            scene.camera.distance = pose.distance;
            scene.camera.fov = pose.fov;
            scene.camera.focal = glm::dvec3(pose.focal[0], pose.focal[1], pose.focal[2]);
            scene.window_low = vol.window_low;
            scene.window_high = vol.window_high;
            scene.features.shading = true;
            std::vector<std::vector<uint8_t>> images(kNumLevels,
                                                     std::vector<uint8_t>(static_cast<size_t>(sz.w) * sz.h * 4));
            r.begin_frame(scene);
            r.advance({}, 0);
            for (int l = 0; l < kNumLevels; ++l) {
              if (l > 0) r.advance_uniform(0);
              r.resolve(images[l].data());
            }
            // The last pose of each source is held out for the per-size report
            // (with a single pose it is used for both).
            const bool held_out = o.poses > 1 && p == o.poses - 1;
            collect(images, sz.w, sz.h, static_cast<size_t>(o.blocks_per_frame),
                    held_out ? reports.back().held_out : reports.back().training);
            if (o.poses == 1)
              collect(images, sz.w, sz.h, static_cast<size_t>(o.blocks_per_frame), reports.back().held_out);
            if (held_out || o.poses == 1) {
              TrainingSet frame;
              collect(images, sz.w, sz.h, static_cast<size_t>(o.blocks_per_frame), frame);
              auto &to = floor_samples[{sz.name, name}];
              for (int l = kFloorFirstLevel; l < kNumLevels; ++l)
                to.insert(to.end(), frame.samples(l).begin(), frame.samples(l).end());
            }
            ++frames;
          }
        }
        std::fprintf(stderr, "train-model: %s %s done\n", sz.name.c_str(), name.c_str());
      }
    }
    auto floor_report = [&](const ErrorModel &model) {
      FloorReport floor;
      for (const Size &sz : sizes)
        for (const auto &src : sources) {
          const auto it = floor_samples.find({sz.name, src.first});
          if (it != floor_samples.end())
            floor.add(sz.name, src.first, model.for_frame(double(sz.w) * sz.h), it->second);
        }
      floor.print();
      if (!o.floor_json.empty()) {
        floor.write_series_json(o.floor_json, "The quantization floor: predicted / measured E at level 7");
        if (!o.floor_plot.empty()) {
          const std::string cmd = "/usr/bin/python3 " BALANCE_SOURCE_ROOT "/tools/plots/plot_results.py series '" +
                                  o.floor_json + "' --out '" + o.floor_plot + "'";
          if (std::system(cmd.c_str()) != 0) std::fprintf(stderr, "train-model: plotting failed (%s)\n", cmd.c_str());
        }
      }
    };
    if (!o.model.empty()) {
      std::printf("# Error model evaluation (%s)\n\n%s; %zu frames.\n", o.model.c_str(), egl.description().c_str(),
                  frames);
      print_size_table(evaluated, reports);
      floor_report(evaluated);
      return 0;
    }
    for (const auto &rep : reports)
      for (int l = 0; l < kNumLevels; ++l)
        for (const BlockSample &x : rep.training.samples(l)) set.add(x);
    FitOptions fo;
    fo.lambda_rel = o.lambda_rel;
    FitResult fit = set.fit(fo);
    std::vector<SizeCalibration> calibrations;
    for (const auto &rep : reports)
      calibrations.push_back(calibrate_size(fit.model, double(rep.size.w) * rep.size.h, rep.training));
    std::sort(calibrations.begin(), calibrations.end(),
              [](const SizeCalibration &a, const SizeCalibration &b) { return a.pixels < b.pixels; });
    fit.model.set_sizes(std::move(calibrations));
    fit.model.save(o.out);
    // What balanceenc will read: the file, not the model in memory.
    const ErrorModel loaded = ErrorModel::load(o.out);
    for (int l = 0; l < kNumLevels; ++l)
      for (double x : {0.0, 0.1, 1.0, 10.0})
        if (loaded.sigma_r_quantized(l, x, 0.5 * x, 0.7) != fit.model.sigma_r_quantized(l, x, 0.5 * x, 0.7))
          throw std::runtime_error("the model read back from " + o.out + " differs from the one fitted");

    std::string sources_text, tfs_text;
    for (const auto &s : sources) sources_text += (sources_text.empty() ? "" : ", ") + s.first;
    for (const auto &t : o.tfs) tfs_text += (tfs_text.empty() ? "" : ", ") + t;
    std::printf("# Error model fit (%s)\n\n%s.\n\n%zu frames: sizes", o.out.c_str(), egl.description().c_str(), frames);
    for (const auto &s : sizes) std::printf(" %s", s.name.c_str());
    std::printf(
        "; sources %s; transfer functions %s; %d poses each (the last held out); at most %d blocks per "
        "frame; %zu training samples per level (at most 30000 per size kept, 60000 fitted).\n\n",
        sources_text.c_str(), tfs_text.c_str(), o.poses, o.blocks_per_frame, set.offered(0));

    std::printf(
        "## The fit (training samples)\n\n| level | samples | R^2 sigma_r | RMSE | p90 abs | R^2 sigma_r-> | "
        "R^2 sigma_r at alpha 1.0 | condition |\n|---|---|---|---|---|---|---|---|\n");
    const int k1 = grid_index(1.0);
    for (int l = 0; l < kNumLevels; ++l) {
      const LevelFitStats &s = fit.stats[l];
      std::printf("| %d | %zu | %.3f | %.4f | %.4f | %.3f | %.3f | %.3g |\n", l, s.samples, s.current.r2,
                  s.current.rmse, s.current.p90_abs, s.next.r2, s.q_current[k1].r2, s.condition);
    }
    // Consistency along refinement: the mean true and predicted sigma_r at
    // every level a block of level l can reach.
    std::printf(
        "\nMean sigma_r (true / predicted) at target level m of blocks measured at level l "
        "(the controller's outlook reads these; monotone in m by construction):\n\n| l \\ m |");
    for (int m = 0; m < kNumLevels; ++m) std::printf(" %d |", m);
    std::printf("\n|---|---|---|---|---|---|---|---|---|\n");
    for (int l = 0; l < kNumLevels; ++l) {
      std::printf("| %d |", l);
      const auto &ss = set.samples(l);
      for (int m = 0; m < kNumLevels; ++m) {
        if (m < l) {
          std::printf(" |");
          continue;
        }
        double t = 0, p = 0;
        for (const auto &x : ss) {
          t += x.sigma_r_at[m];
          p += fit.model.predict(fit.model.features(l, x.sigma_l, x.sigma_lm1), m);
        }
        const double n = std::max<size_t>(1, ss.size());
        std::printf(" %.4f / %.4f |", t / n, p / n);
      }
      std::printf("\n");
    }

    print_size_table(fit.model, reports);
    floor_report(fit.model);
    if (!o.report_json.empty()) {
      write_fit_json(set, fit.model, "Error model fit: " + sources_text, o.report_json);
      if (!o.plot.empty()) {
        const std::string cmd = "/usr/bin/python3 " BALANCE_SOURCE_ROOT "/tools/plots/plot_results.py fit '" +
                                o.report_json + "' --out '" + o.plot + "'";
        if (std::system(cmd.c_str()) != 0) std::fprintf(stderr, "train-model: plotting failed (%s)\n", cmd.c_str());
      }
    }
  } catch (const std::exception &e) {
    std::fprintf(stderr, "train-model: %s\n", e.what());
    return 1;
  }
  return 0;
}
