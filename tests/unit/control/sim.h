// SPDX-License-Identifier: LGPL-2.1-or-later
// A small simulated renderer, codec and network for controller tests: error
// decays geometrically with the block level, compressed size grows like
// log(1 + detail / alpha) per frequency, the link is a bottleneck of a
// scripted rate.  Everything is deterministic and runs on a virtual clock.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <random>
#include <vector>

#include "control/bandwidth_estimator.h"
#include "control/frame_controller.h"
#include "control/training_set.h"

namespace sim {

using namespace balance;

constexpr double kDecay = 0.5;  // error ratio per level

// Per-block content: `detail` is what refinement resolves, `dc` the flat part
// (exact from level 0 on).
struct Scene {
  std::vector<double> detail, dc;
  std::vector<std::array<double, kNumLevels>> noise;  // per-block, per-level factor
  // Error of a block at level l relative to its detail; geometric by default.
  std::array<double, kNumLevels> profile = geometric_profile();
  // Quantization error relative to quant_err's default: a scene whose blocks
  // quantize with more (> 1) or less error than the model was trained on.
  double quant_scale = 1.0;
  static std::array<double, kNumLevels> geometric_profile() {
    std::array<double, kNumLevels> p{};
    for (int l = 0; l < kNumLevels; ++l) p[l] = std::pow(kDecay, l) - std::pow(kDecay, kMaxLevel);
    return p;
  }
};

// The shape of frames at 1024x600, taken to its extreme: the image-space
// levels 1..5 do not improve a block at all (measured: mean sigma_r 0.120,
// 0.115, 0.106, 0.097, 0.095 for supernova and brainsmall,
// docs/results/error-model-fit.md), the ray-step levels 6 and 7 do.
inline std::array<double, kNumLevels> plateau_profile() {
  return {0.164, 0.120, 0.120, 0.120, 0.120, 0.120, 0.040, 0.0};
}

inline Scene random_scene(size_t blocks, unsigned seed, double lo = 2.0, double hi = 40.0) {
  Scene s;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(lo, hi), c(0.0, 50.0);
  std::normal_distribution<double> g(0.0, 0.1);
  for (size_t b = 0; b < blocks; ++b) {
    s.detail.push_back(u(rng));
    s.dc.push_back(c(rng));
    std::array<double, kNumLevels> n;
    for (auto &f : n) f = std::exp(g(rng));
    s.noise.push_back(n);
  }
  return s;
}

inline Scene flat_scene(size_t blocks, double detail, double dc) {
  Scene s;
  s.detail.assign(blocks, detail);
  s.dc.assign(blocks, dc);
  s.noise.assign(blocks, {1, 1, 1, 1, 1, 1, 1, 1});
  return s;
}

// Unquantized error of block b at level l against level 7.
inline double err(const Scene &s, size_t b, int l) {
  if (l >= kMaxLevel) return 0.0;
  return s.detail[b] * s.profile[l] * s.noise[b][l];
}
inline double sigma_l(const Scene &s, size_t b, int l) {
  if (l <= 0) return s.dc[b] + s.detail[b];
  return std::fabs(err(s, b, l - 1) - err(s, b, l));
}
inline double sigma_lm1(const Scene &s, size_t b, int l) { return l <= 0 ? 0.0 : sigma_l(s, b, l - 1); }
inline double quant_err(const Scene &s, size_t b, double alpha) {
  const double m = s.detail[b] + s.dc[b];
  return s.quant_scale * 0.29 * alpha * m / (m + alpha);
}
inline double err_q(const Scene &s, size_t b, int l, double alpha) {
  const double e = err(s, b, l), q = quant_err(s, b, alpha);
  return std::sqrt(e * e + q * q);
}

// Training samples of every block at every level of a scene.
inline void add_training(TrainingSet &set, const Scene &s) {
  const auto &grid = alpha_grid();
  for (size_t b = 0; b < s.detail.size(); ++b)
    for (int l = 0; l < kNumLevels; ++l) {
      BlockSample x;
      x.level = l;
      x.sigma_l = static_cast<float>(sigma_l(s, b, l));
      x.sigma_lm1 = static_cast<float>(sigma_lm1(s, b, l));
      for (int m = l; m < kNumLevels; ++m) {
        x.sigma_r_at[m] = static_cast<float>(err(s, b, m));
        for (int k = 0; k < kNumAlphas; ++k) x.sigma_r_q_at[m][k] = static_cast<float>(err_q(s, b, m, grid[k]));
      }
      set.add(x);
    }
}

inline ErrorModel trained_model(const std::array<double, kNumLevels> &profile = Scene::geometric_profile()) {
  TrainingSet set;
  for (unsigned seed = 1; seed <= 3; ++seed) {
    Scene s = random_scene(400, seed);
    s.profile = profile;
    add_training(set, s);
  }
  add_training(set, flat_scene(50, 0.0, 0.0));
  return set.fit().model;
}

// The progressive frame as the encoder sees it.
struct Frame {
  const Scene *scene;
  std::vector<uint8_t> levels;
  std::vector<float> sl, slm1;
  // The measured quantization floor of level-7 blocks (BlockView::floor), as
  // the encoder's SigmaTracker has it.
  std::vector<float> floor;

  explicit Frame(const Scene &s) : scene(&s), levels(s.detail.size(), 0) { measure(); }
  void measure() {
    sl.resize(levels.size());
    slm1.resize(levels.size());
    floor.resize(levels.size() * kNumAlphas);
    for (size_t b = 0; b < levels.size(); ++b) {
      sl[b] = static_cast<float>(sigma_l(*scene, b, levels[b]));
      slm1[b] = static_cast<float>(sigma_lm1(*scene, b, levels[b]));
      if (levels[b] >= kMaxLevel)
        for (int k = 0; k < kNumAlphas; ++k)
          floor[b * kNumAlphas + k] = static_cast<float>(quant_err(*scene, b, alpha_grid()[k]));
    }
  }
  uint64_t advance(const std::vector<uint32_t> &blocks) {
    uint64_t rays = 0;
    for (uint32_t b : blocks) {
      rays += advance_cost_rays(levels[b]);
      levels[b] = static_cast<uint8_t>(std::min<int>(levels[b] + 1, kMaxLevel));
    }
    measure();
    return rays;
  }
  BlockView view() const { return {levels.size(), levels.data(), sl.data(), slm1.data(), floor.data()}; }
  // Entropy-coder-like size: per frequency k of a block, log2(1 + 4 s_k /
  // alpha) bits for a coefficient of scale s_k = m e^(-k/8), three channels;
  // each simulated block stands for 16 blocks of a 1024x600 frame.
  double bytes(double alpha) const {
    alpha = clamp_alpha(alpha);
    double total = 64.0;
    for (size_t b = 0; b < levels.size(); ++b) {
      const double m = scene->detail[b] + 0.1 * scene->dc[b];
      double bits = 0.0;
      const int n = level_sample_count(levels[b]);
      for (int k = 0; k < n; ++k) bits += std::log2(1.0 + 4.0 * m * std::exp(-k / 8.0) / alpha);
      total += 16.0 * (0.5 + 3.0 * bits / 8.0);
    }
    return total;
  }
  double true_error(double alpha) const {
    if (levels.empty()) return 0.0;
    double s = 0.0;
    for (size_t b = 0; b < levels.size(); ++b) {
      const double e = err_q(*scene, b, levels[b], alpha);
      s += e * e;
    }
    return std::sqrt(s / levels.size());
  }
};

struct Link {
  double bandwidth_Bps = 16e6;
  double latency_s = 0.005;
};

// A link of one rate and an estimator that starts from that rate.
struct FixedLink {
  explicit FixedLink(double bw) : est(start_at(bw)) { link.bandwidth_Bps = bw; }
  BandwidthEstimator est;
  Link link;

 private:
  static BandwidthConfig start_at(double bw) {
    BandwidthConfig c;
    c.start_bandwidth_Bps = bw;
    return c;
  }
};

struct FrameResult {
  std::vector<Decision> decisions;
  std::vector<double> if_sent_error, if_sent_latency;  // per iteration
  double alpha = 0, bytes = 0, latency_s = 0, render_s = 0, true_error = 0;
  double end_s = 0;  // when the next request reaches the server
  int probes = 0;
};

struct Setup {
  double throughput = 1.2e6;  // pass rays / s
  double iteration_overhead = 0.0005;
  double encode_s = 0.002;
  double probe_s = 0.0005;  // time one pair of probe encodes takes
  // A loaded machine: one iteration in four renders 1 + jitter times slower
  // than its ray cost (seeded by jitter_seed; 0 = exact).
  double jitter = 0.0;
  unsigned jitter_seed = 1;
  // A stall of the machine: the iteration `stall_iteration` of the frame
  // takes `stall_s` longer than it should (a preempted process, a page-cache
  // flush); 0 = none.
  double stall_s = 0.0;
  int stall_iteration = 1;
};

// Runs one frame from request time t0 and delivers the network feedback.
inline FrameResult run_frame(FrameController &ctl, BandwidthEstimator &est, const Scene &scene, double t0,
                             const Link &link, const Setup &setup = {}) {
  FrameResult r;
  Frame f(scene);
  ctl.begin_frame(t0);
  uint64_t rays = f.levels.size();  // the level-0 pass volraysrc renders first
  double t = t0;
  std::mt19937 rng(setup.jitter_seed);
  std::bernoulli_distribution slow(0.25);
  for (;;) {
    const double render = rays / setup.throughput * (slow(rng) ? 1.0 + std::max(setup.jitter, 0.0) : 1.0);
    t += render + setup.iteration_overhead;
    if (static_cast<int>(r.decisions.size()) == setup.stall_iteration) t += setup.stall_s;
    r.render_s += render;
    IterationInput in;
    in.now_s = t;
    in.blocks = f.view();
    in.rays = rays;
    in.render_s = render;
    in.link = est.estimate(t);
    bool probed = false;
    Decision d = ctl.iterate(in, [&](double a) {
      probed = true;
      return f.bytes(a);
    });
    if (probed) {
      ++r.probes;
      t += setup.probe_s;
    }
    r.decisions.push_back(d);
    // What sending at this iteration would have given.
    r.if_sent_error.push_back(f.true_error(d.alpha));
    r.if_sent_latency.push_back(t + setup.encode_s + link.latency_s +
                                f.bytes(d.alpha) / std::max(link.bandwidth_Bps, 1e-3) - t0);
    if (d.done) {
      r.alpha = d.alpha;
      break;
    }
    rays = f.advance(d.blocks);
  }
  r.bytes = f.bytes(r.alpha);
  ctl.report_sent(r.bytes);
  r.true_error = f.true_error(r.alpha);
  const double send = t + setup.encode_s;
  const double bw = std::max(link.bandwidth_Bps, 1e-3);
  const double arrival = send + link.latency_s + r.bytes / bw;
  r.latency_s = arrival - t0;
  // Feedback of the frame's packets reaches the sender one latency later,
  // together with the next request.
  std::vector<PacketFeedback> pk;
  double sent = 0.0;
  for (int i = 0; sent < r.bytes && i < 20000; ++i) {
    PacketFeedback p;
    p.bytes = static_cast<uint32_t>(std::min(1200.0, std::max(1.0, r.bytes - sent)));
    sent += p.bytes;
    p.send_s = send + i * 1e-6;
    p.recv_s = 77.0 + send + link.latency_s + sent / bw;
    pk.push_back(p);
  }
  r.end_s = arrival + link.latency_s;
  est.on_packets(pk, r.end_s);
  est.on_rtcp(2.0 * link.latency_s, 0.0, r.end_s);
  return r;
}

}  // namespace sim
