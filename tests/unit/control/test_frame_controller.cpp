// SPDX-License-Identifier: LGPL-2.1-or-later
// The frame controller on a virtual clock against the simulation of sim.h:
// 600 blocks (each standing for 16 of a 1024x600 frame), 1.2 M pass rays/s
// (a full refinement takes 128 ms of the 150 ms target), 5 ms one-way
// latency, the error model trained on the simulation itself.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>

#include "sim.h"

using namespace balance;
using namespace sim;

namespace {

constexpr size_t kBlocks = 600;
constexpr double kTarget = 0.150;

const ErrorModel &model() {
  static const ErrorModel m = trained_model();
  return m;
}

ControllerConfig config(InterruptRule rule = InterruptRule::Standard) {
  ControllerConfig c;
  c.target_latency_s = kTarget;
  c.iteration_time_s = 0.010;
  c.encode_time_s = 0.003;  // the simulated encode takes 2 ms
  c.interrupt = rule;
  return c;
}

const Scene &scene() {
  static const Scene s = random_scene(kBlocks, 42);
  return s;
}

// n frames through one controller and estimator, bandwidth per frame.
std::vector<FrameResult> run_stream(const Scene &sc, int n, const std::function<double(int)> &bw,
                                    const ControllerConfig &cfg = config(), double start_bw = 2e6) {
  FrameController ctl(model(), cfg);
  BandwidthConfig bc;
  bc.start_bandwidth_Bps = start_bw;
  BandwidthEstimator est(bc);
  std::vector<FrameResult> frames;
  double t = 0.0;
  for (int i = 0; i < n; ++i) {
    Link link;
    link.bandwidth_Bps = bw(i);
    frames.push_back(run_frame(ctl, est, sc, t, link));
    t = frames.back().end_s;
  }
  return frames;
}

std::vector<FrameResult> constant(double bw, int n = 6, const ControllerConfig &cfg = config()) {
  return run_stream(
      scene(), n, [bw](int) { return bw; }, cfg);
}

void expect_sane(const FrameResult &f, const char *what) {
  ASSERT_FALSE(f.decisions.empty()) << what;
  EXPECT_TRUE(f.decisions.back().done) << what;
  EXPECT_NE(f.decisions.back().reason, StopReason::IterationLimit) << what;
  EXPECT_TRUE(f.alpha >= kAlphaMin && f.alpha <= kAlphaMax) << what << " alpha " << f.alpha;
  EXPECT_TRUE(std::isfinite(f.latency_s) && std::isfinite(f.true_error)) << what;
  for (const Decision &d : f.decisions) {
    EXPECT_TRUE(std::isfinite(d.error_now) && d.error_now >= 0.0) << what;
    EXPECT_TRUE(std::isfinite(d.error_next) && d.error_next >= 0.0) << what;
    EXPECT_TRUE(std::isfinite(d.budget_now) && std::isfinite(d.budget_next)) << what;
    EXPECT_TRUE(d.alpha_next >= kAlphaMin && d.alpha_next <= kAlphaMax) << what;
  }
}

}  // namespace

TEST(FrameController, RefinementStopsWhereThePredictedErrorCurvesCross) {
  // Two frames to warm up, then the same third frame twice from identical
  // state: with the standard rule and with bias 0.5, which runs further
  // along the same trajectory (plans and alphas do not depend on the rule)
  // and so shows what sending later would have given.  The paper's rule:
  // no shorter last iterations (ShorterLastIterations... below), which
  // change the plan where the full one would stop.
  ControllerConfig paper = config(), paper05 = config(InterruptRule::Bias05);
  paper.shorter_iterations = paper05.shorter_iterations = false;
  FrameController ctl(model(), paper);
  BandwidthEstimator est;
  Link link;
  link.bandwidth_Bps = 16e6;
  double t = 0.0;
  for (int i = 0; i < 2; ++i) t = run_frame(ctl, est, scene(), t, link).end_s;
  FrameController later = ctl;
  BandwidthEstimator later_est = est;
  later.set_config(paper05);
  const FrameResult f = run_frame(ctl, est, scene(), t, link);
  const FrameResult g = run_frame(later, later_est, scene(), t, link);

  ASSERT_EQ(f.decisions.back().reason, StopReason::ErrorCrossing);
  const size_t stop = f.decisions.size() - 1;
  EXPECT_GE(stop, 3u);  // an interior crossing, neither the start nor level 7
  for (size_t i = 0; i < stop; ++i) EXPECT_LT(f.decisions[i].error_next, f.decisions[i].error_now) << i;
  EXPECT_GE(f.decisions[stop].error_next, f.decisions[stop].error_now);
  ASSERT_GT(g.decisions.size(), f.decisions.size());
  for (size_t i = 0; i < stop; ++i) {
    EXPECT_EQ(g.decisions[i].alpha, f.decisions[i].alpha) << i;
    EXPECT_EQ(g.decisions[i].blocks, f.decisions[i].blocks) << i;
  }
  // The true error (of the simulation, not the model) is lowest within one
  // iteration of where the controller stopped, among the choices that meet
  // the latency target.
  size_t best = 0;
  for (size_t i = 0; i < g.if_sent_error.size(); ++i)
    if (g.if_sent_latency[i] <= kTarget && g.if_sent_error[i] < g.if_sent_error[best]) best = i;
  std::printf("stop at iteration %zu (true error %.4f), best %zu (%.4f)\n", stop, f.if_sent_error[stop], best,
              g.if_sent_error[best]);
  EXPECT_LE(std::abs(static_cast<long>(best) - static_cast<long>(stop)), 1);
  EXPECT_LE(f.true_error, 1.1 * g.if_sent_error[best]);
}

// A frame whose budget is far above the render time it needs (3 s for a
// 128 ms refinement; 300 kB/s, so the frame at level 7 fits at a moderate
// alpha) on a scene whose error plateaus over the image-space levels, as real
// frames at 1024x600 do.  The paper's one-step rule sees that refining the
// plateau costs bytes (a larger alpha) and gains nothing, and stops; with the
// outlook the frame is refined to level 7 (or stops where its predicted error
// is at the quantization floor).  Measured: true error 0.087 against 2.78.
TEST(FrameController, APlateauDoesNotStopAFrameWithTimeToSpare) {
  Scene sc = random_scene(kBlocks, 42);
  sc.profile = plateau_profile();
  const ErrorModel m = trained_model(plateau_profile());
  Link link;
  link.bandwidth_Bps = 3e5;
  FrameResult result[2];
  for (bool outlook : {true, false}) {
    ControllerConfig cfg = config();
    cfg.target_latency_s = 3.0;
    cfg.outlook = outlook;
    cfg.shorter_iterations = outlook;  // off: the paper's one-step rule alone
    FrameController ctl(m, cfg);
    BandwidthConfig bc;
    bc.start_bandwidth_Bps = link.bandwidth_Bps;
    BandwidthEstimator est(bc);
    double t = 0.0;
    FrameResult &f = result[outlook ? 0 : 1];
    for (int i = 0; i < 3; ++i) {
      f = run_frame(ctl, est, sc, t, link);
      t = f.end_s;
    }
    const Decision &last = f.decisions.back();
    std::printf("outlook %s: %zu iterations, %s, E_now %.4f, true error %.4f, render %.0f ms, latency %.0f ms\n",
                outlook ? "on" : "off", f.decisions.size(), stop_reason_name(last.reason), last.error_now, f.true_error,
                f.render_s * 1e3, f.latency_s * 1e3);
    EXPECT_LE(f.latency_s, cfg.target_latency_s);
    if (outlook) {
      // Refined to the end, or stopped where nothing reachable beats sending now.
      EXPECT_TRUE(last.reason == StopReason::AllMaxLevel || (last.reason == StopReason::ErrorCrossing &&
                                                             last.error_far >= (1 - kOutlookMinGain) * last.error_now))
          << stop_reason_name(last.reason);
    } else {
      EXPECT_EQ(last.reason, StopReason::ErrorCrossing);  // the plateau stops the one-step rule
    }
  }
  EXPECT_LT(result[0].true_error, 0.1 * result[1].true_error);
}

// Near the end of the budget, the next full iteration would leave time for
// the frame only at a much larger alpha, so the one-step rule stops with
// time left; a shorter last iteration still lowers the error.
// Near the end of the budget the next iteration of delta-t would leave the
// frame only a much larger alpha, so the one-step rule stops with time left
// (at 64 MB/s here, and at 256x150 in eval-bench with 7-9 ms of 40-62 ms).
// With shorter last iterations the frame goes on with a cut plan where that
// is predicted to pay even at twice its planned time.  Measured over 10
// frames after 2 of warm-up (mean true error, on / off): 2 MB/s 1.969 /
// 1.969, 4 MB/s 1.280 / 1.299, 8 MB/s 0.292 / 0.292, 16 MB/s 0.1465 /
// 0.1465, 32 MB/s 0.0748 / 0.0748, 64 MB/s 0.039 / 0.043.
TEST(FrameController, ShorterLastIterationsUseTheTimeLeft) {
  double sum[2] = {0.0, 0.0};
  for (double bw : {2e6, 4e6, 8e6, 16e6, 32e6, 64e6}) {
    double mean[2];
    for (bool shorter : {true, false}) {
      ControllerConfig cfg = config();
      cfg.shorter_iterations = shorter;
      const auto frames = constant(bw, 12, cfg);
      double e = 0.0;
      bool cut = false;
      for (size_t i = 2; i < frames.size(); ++i) {
        const FrameResult &f = frames[i];
        expect_sane(f, "shorter iterations");
        EXPECT_LE(f.latency_s, kTarget) << bw << " frame " << i;
        e += f.true_error;
        // A cut plan: a continuing decision with at most half the rays of the one before.
        for (size_t k = 1; k + 1 < f.decisions.size(); ++k)
          cut = cut || 2 * f.decisions[k].ray_budget <= f.decisions[k - 1].ray_budget;
      }
      mean[shorter ? 0 : 1] = e / (frames.size() - 2);
      sum[shorter ? 0 : 1] += mean[shorter ? 0 : 1];
      if (shorter && bw == 64e6) {
        EXPECT_TRUE(cut);  // (at 64 MB/s: 12000, ..., 11968, 5952 rays, then sent)
      }
    }
    std::printf("%4.0f MB/s: mean true error %.4f with shorter iterations, %.4f without\n", bw / 1e6, mean[0], mean[1]);
    EXPECT_LE(mean[0], 1.05 * mean[1]) << bw;  // never much worse
    if (bw == 64e6) {
      EXPECT_LT(mean[0], 0.95 * mean[1]);  // at the quantization floor: better
    }
  }
  EXPECT_LT(sum[0], sum[1]);
}

// The measured floor (frame_error.h).  A scene whose blocks quantize with a
// fifth (0.2) or five times (5) the error of the blocks the model was trained
// on: at the quantization floor the model's level-7 fits over- or
// under-predict (marschner-lobb at 256x150 is the first kind for the shipped
// model: 0.011 predicted against 0.0023 measured, docs/results/evaluation.md).  With the
// blocks' measured floors the frame error the controller compares is the
// scene's own; on the scene the model was trained on (1) nothing changes.
// Mean true error over 10 frames, measured / model floor (render ms):
//   0.2:  16 MB/s 0.102 / 0.132 (86 / 76),  64 MB/s 0.023 / 0.038 (116 / 108)
//   5:    16 MB/s 0.240 / 0.343 (66 / 76),  64 MB/s 0.052 / 0.069 (106 / 108)
//   1:    16 MB/s 0.146 / 0.146,            64 MB/s 0.039 / 0.039
// An over-predicted floor made every step to a larger alpha look costlier
// than it is (the frame stopped refining early); an under-predicted one made
// refinement look better than a finer alpha.
TEST(FrameController, AMeasuredFloorCorrectsAMispredictedOne) {
  for (double scale : {0.2, 5.0, 1.0}) {
    Scene sc = random_scene(kBlocks, 42);
    sc.quant_scale = scale;
    for (double bw : {16e6, 64e6}) {
      double mean[2], render[2];
      for (bool measured : {true, false}) {
        ControllerConfig cfg = config();
        cfg.measured_floor = measured;
        const auto frames = run_stream(
            sc, 12, [bw](int) { return bw; }, cfg);
        double e = 0.0, r = 0.0;
        for (size_t i = 2; i < frames.size(); ++i) {
          const FrameResult &f = frames[i];
          expect_sane(f, "measured floor");
          EXPECT_LE(f.latency_s, kTarget) << scale << " " << bw << " frame " << i;
          e += f.true_error;
          r += f.render_s;
        }
        mean[measured ? 0 : 1] = e / (frames.size() - 2);
        render[measured ? 0 : 1] = r / (frames.size() - 2);
      }
      std::printf(
          "quantization x%.1f, %2.0f MB/s: mean true error %.4f measured floor, %.4f model floor; "
          "render %.1f / %.1f ms\n",
          scale, bw / 1e6, mean[0], mean[1], 1e3 * render[0], 1e3 * render[1]);
      if (scale == 1.0) {
        EXPECT_NEAR(mean[0], mean[1], 0.02 * mean[1]) << bw;
      } else {
        EXPECT_LT(mean[0], 0.9 * mean[1]) << scale << " " << bw;
        if (scale < 1.0) {
          EXPECT_GT(render[0], render[1]) << bw;
        }
      }
    }
  }
}

TEST(FrameController, AlphaFallsAsBandwidthRises) {
  double previous = kAlphaMax + 1.0;
  std::vector<double> alphas;
  for (double mb : {1.0, 2.0, 4.0, 8.0, 16.0, 32.0, 64.0}) {
    const auto frames = constant(mb * 1e6, 5);
    const double a = frames.back().alpha;
    std::printf("%5.0f MB/s: alpha %.3f (quality %.1f), error %.3f, latency %.1f ms\n", mb, a,
                quality_from_alpha(static_cast<float>(a)) * 1.0, frames.back().true_error,
                frames.back().latency_s * 1e3);
    EXPECT_LE(a, previous * 1.02) << mb;
    previous = a;
    alphas.push_back(a);
  }
  EXPECT_GT(alphas[1], 2.0 * alphas[4]);  // 2 vs 16 MB/s
  EXPECT_GT(alphas[4], 2.0 * alphas[6]);  // 16 vs 64 MB/s
}

TEST(FrameController, LatencyBudgetHoldsAt2_16_64MBps) {
  for (double mb : {2.0, 16.0, 64.0}) {
    const auto frames = constant(mb * 1e6, 8);
    for (size_t i = 0; i < frames.size(); ++i) {
      expect_sane(frames[i], "latency");
      EXPECT_LE(frames[i].latency_s, kTarget) << mb << " MB/s frame " << i;
      // The budget is used, not wasted (after the first feedback).
      if (i > 0) {
        EXPECT_GT(frames[i].latency_s, 0.6 * kTarget) << mb << " MB/s frame " << i;
      }
    }
  }
}

// Render times that jump (a shared machine: one iteration in four 2.5 times
// slower): the controller plans the next iteration with the margin it learned,
// so a slow iteration does not leave the frame without a byte budget (which
// would send it at alpha 10), and the latency target holds.  Without the
// margin: 10 of 40 frames above alpha 1 and 2 late at 64 MB/s (0 and 0 with it).
TEST(FrameController, JitteryRenderTimesNeitherMissTheTargetNorCrushTheFrame) {
  for (double mb : {16.0, 64.0}) {
    FrameController ctl(model(), config());
    BandwidthConfig bc;
    bc.start_bandwidth_Bps = mb * 1e6;
    BandwidthEstimator est(bc);
    Link link;
    link.bandwidth_Bps = mb * 1e6;
    sim::Setup setup;
    setup.jitter = 1.5;        // one iteration in four takes 2.5 times as long
    setup.throughput = 1.0e6;  // a full refinement takes about the whole target
    setup.iteration_overhead = 0.002;
    double t = 0.0;
    int late = 0, crushed = 0;
    const int n = 40;
    for (int i = 0; i < n; ++i) {
      setup.jitter_seed = 100 + i;
      const FrameResult f = run_frame(ctl, est, scene(), t, link, setup);
      expect_sane(f, "jitter");
      t = f.end_s;
      late += f.latency_s > kTarget;
      crushed += f.alpha > 1.0;  // JPEG quality below 50
    }
    std::printf("%g MB/s, jumpy render times: %d of %d frames late, %d at alpha > 1\n", mb, late, n, crushed);
    EXPECT_LE(late, n / 20) << mb << " MB/s";
    EXPECT_LE(crushed, n / 20) << mb << " MB/s";
  }
}

// One stall of the machine in the middle of a frame (300 ms in a 150 ms
// target) must not latch the controller: its learned per-iteration overhead
// and timing margin come back, and frames refine as before within a few
// frames.  (Seen in eval-bench: after one stall every later frame stopped at
// its first iteration, time-up, since a frame that stops there measures no
// iteration to unlearn the stall with.)
TEST(FrameController, RecoversFromAStallWithinAFewFrames) {
  FrameController ctl(model(), config());
  FixedLink l(16e6);
  double t = 0.0;
  std::vector<FrameResult> frames;
  for (int i = 0; i < 20; ++i) {
    sim::Setup setup;
    if (i == 5) {
      setup.stall_s = 0.300;
      setup.stall_iteration = 3;
    }
    frames.push_back(run_frame(ctl, l.est, scene(), t, l.link, setup));
    t = frames.back().end_s;
  }
  const size_t before = frames[4].decisions.size();
  std::printf("stall: iterations per frame");
  for (const auto &f : frames) std::printf(" %zu", f.decisions.size());
  std::printf("\n");
  for (int i = 12; i < 20; ++i) {
    EXPECT_GE(frames[i].decisions.size() + 2, before) << "frame " << i;
    EXPECT_LE(frames[i].latency_s, kTarget) << "frame " << i;
  }
}

// The delivery margin: a delay the plan cannot see (the request's trip and
// the client's decode, 12 to 18 ms here) makes frames that fill their budget
// late at the client.  With the client's reports of what the plan missed, the
// frames after the fifth report plan for T less the 95th percentile of the
// misses and arrive by T, and the margin stays near the delay, not at its cap.
// n frames through ctl on a 16 MB/s link, each shown `offset(i)` after the
// arrival the simulation gives it (a delay the plan cannot see, or < 0 one it
// counts too much), with the client's report of each: the latency shown and
// the true error per frame.
namespace {
struct Reported {
  std::vector<double> shown, error;
};
Reported run_reported(FrameController &ctl, int n, const std::function<double(int)> &offset) {
  FixedLink l(16e6);
  Reported r;
  double t = 0.0;
  for (int i = 0; i < n; ++i) {
    const FrameResult f = run_frame(ctl, l.est, scene(), t, l.link);
    r.shown.push_back(f.latency_s + offset(i));
    r.error.push_back(f.true_error);
    // What the glue reports: shown less the planned arrival, which counts
    // the configured encode time (3 ms; the simulated encode takes 2).
    const double planned = f.latency_s - 0.002 + config().encode_time_s;
    ctl.observe_delivery(r.shown.back() - planned);
    t = f.end_s + 0.004;
  }
  return r;
}
}  // namespace

TEST(FrameController, ClientLatencyReportsHoldTheTargetEndToEnd) {
  auto hidden = [](int i) { return 0.012 + 0.006 * ((i * 7) % 10) / 9.0; };  // 12..18 ms
  ControllerConfig off = config();
  off.delivery_margin = false;
  FrameController open_ctl(model(), off), closed_ctl(model(), config());
  const std::vector<double> open_loop = run_reported(open_ctl, 20, hidden).shown;
  const std::vector<double> closed = run_reported(closed_ctl, 20, hidden).shown;
  const FrameController *ctl = &closed_ctl;
  int late_open = 0, late_closed = 0;
  for (int i = 6; i < 20; ++i) {
    late_open += open_loop[i] > kTarget;
    late_closed += closed[i] > kTarget;
    EXPECT_LE(closed[i], kTarget) << "frame " << i << " with reports";
  }
  std::printf("delivery: late without reports %d of 14, with %d; margin %.2f ms\n", late_open, late_closed,
              ctl->delivery_margin() * 1e3);
  EXPECT_GE(late_open, 7);  // the case is real: the frames fill the budget
  EXPECT_EQ(0, late_closed);
  EXPECT_NEAR(0.017, ctl->delivery_margin(), 1e-6);  // the largest hidden delay less the encode's slack
}

// The other direction: the plan counts more path than there is (without a
// measured round trip the link latency is the estimator's 5 ms start value;
// eval-bench over netns measured misses of -2 to -5 ms, frames landing that
// much before T).  The reports then make the margin negative, down to the q95
// of the misses: the frames plan for more than T, land closer to it and
// still by it, and spend the time on the image.
TEST(FrameController, EarlyArrivalsGiveTheirTimeBackAndStillLandByT) {
  auto over = [](int i) { return -(0.004 - 0.002 * ((i * 7) % 10) / 9.0); };  // the plan over-counts 2..4 ms
  ControllerConfig off = config();
  off.delivery_margin = false;
  FrameController open_ctl(model(), off), closed_ctl(model(), config());
  const Reported open_run = run_reported(open_ctl, 20, over), closed_run = run_reported(closed_ctl, 20, over);
  const std::vector<double> &open_loop = open_run.shown, &closed = closed_run.shown;
  const std::vector<double> &open_error = open_run.error, &closed_error = closed_run.error;
  double open_slack = 0, closed_slack = 0, open_e = 0, closed_e = 0;
  for (int i = 6; i < 20; ++i) {
    EXPECT_LE(closed[i], kTarget) << "frame " << i << " with reports";
    open_slack += (kTarget - open_loop[i]) / 14, closed_slack += (kTarget - closed[i]) / 14;
    open_e += open_error[i] / 14, closed_e += closed_error[i] / 14;
  }
  std::printf("early arrivals: mean slack %.2f ms without reports, %.2f with (margin %.2f ms); true error %.4f, %.4f\n",
              1e3 * open_slack, 1e3 * closed_slack, 1e3 * closed_ctl.delivery_margin(), open_e, closed_e);
  // The q95 of the misses: the least over-count (2 ms) and the encode's 1 ms of slack.
  EXPECT_NEAR(-0.003, closed_ctl.delivery_margin(), 1e-6);
  EXPECT_GT(open_slack, 0.002);  // the case is real: the time is left unused
  EXPECT_LT(closed_slack, open_slack - 0.0009);
  EXPECT_LT(closed_e, open_e);
}

// The margin's degenerate inputs: fewer than five reports, NaN and infinities,
// early frames (negative misses: a negative margin), a suspended client (a
// miss of minutes, either way), and the switch.
// A frame whose last iteration overruns (a stall of the machine) stops for
// lack of time with almost no byte budget left: at the planned T - m only a
// coarse alpha fits.  It may spend the delivery margin down to the median
// miss on its alpha (frame_controller.cpp): with misses mostly 0 and a few
// of 10 ms (m = 10 ms, median 0) it is sent finer than with misses all
// 10 ms (the same m, nothing to release), and still arrives by T.
// Measured (16 MB/s, 40 ms stall in iteration 10): alpha 6.09, true error
// 1.53, 144.7 ms (the kept frame cannot land by T' at any alpha, so it gets
// the late-frame grace below; alpha 10 and 2.32 without it), against alpha
// 4.5, 1.18, 146.9 ms.
TEST(FrameController, ATimeUpFrameSpendsTheMarginDownToTheMedianMiss) {
  auto run = [](bool spread) {
    FrameController ctl(model(), config());
    FixedLink l(16e6);
    double t = 0.0;
    for (int i = 0; i < 3; ++i) t = run_frame(ctl, l.est, scene(), t, l.link).end_s;
    for (int i = 0; i < 32; ++i) ctl.observe_delivery(spread && i % 6 != 0 ? 0.0 : 0.010);
    sim::Setup stall;
    stall.stall_s = 0.040;
    stall.stall_iteration = 10;
    return run_frame(ctl, l.est, scene(), t, l.link, stall);
  };
  const FrameResult kept = run(false), spent = run(true);
  for (const FrameResult *f : {&kept, &spent}) {
    expect_sane(*f, "time-up");
    EXPECT_EQ(f->decisions.back().reason, StopReason::TimeUp);
    EXPECT_NEAR(f->decisions.back().delivery_margin, 0.010, 1e-9);
    EXPECT_LE(f->latency_s, kTarget);
  }
  std::printf(
      "time-up frame: alpha %.3f (true error %.3f, %.1f ms) with the margin kept, %.3f (%.3f, %.1f ms) "
      "with 10 ms of it spent\n",
      kept.alpha, kept.true_error, 1e3 * kept.latency_s, spent.alpha, spent.true_error, 1e3 * spent.latency_s);
  EXPECT_EQ(kept.decisions.back().released_margin, 0.0);
  EXPECT_NEAR(spent.decisions.back().released_margin, 0.010, 1e-9);
  EXPECT_LT(spent.alpha, 0.8 * kept.alpha);
  EXPECT_LT(spent.true_error, kept.true_error);
}

// A frame that cannot land by T at any alpha (a stall of 100 ms in its
// eighth iteration, of a 150 ms target) is late whatever it is sent with;
// at alpha 10 it would arrive a few milliseconds sooner as an image of JPEG
// quality 1.  It takes up to kLateGrace x T (7.5 ms) more transfer for its
// alpha instead (frame_controller.cpp).  Frames that can land in time get no
// grace.  Measured (64 MB/s): alpha 1.59, true error 0.49, 175.8 ms (its
// bytes take 6.3 ms); without the grace alpha 10, 2.33, 172.1 ms.
TEST(FrameController, ALateFrameIsNotCrushed) {
  FrameController ctl(model(), config());
  FixedLink l(64e6);
  double t = 0.0;
  for (int i = 0; i < 3; ++i) {
    const FrameResult f = run_frame(ctl, l.est, scene(), t, l.link);
    for (const Decision &d : f.decisions) EXPECT_EQ(d.late_grace, 0.0) << "frame " << i;
    t = f.end_s;
  }
  sim::Setup stall;
  stall.stall_s = 0.100;
  stall.stall_iteration = 8;
  const FrameResult f = run_frame(ctl, l.est, scene(), t, l.link, stall);
  expect_sane(f, "late frame");
  std::printf("late frame: alpha %.3f, true error %.3f, %.1f ms, transfer %.1f ms\n", f.alpha, f.true_error,
              1e3 * f.latency_s, 1e3 * f.bytes / 64e6);
  const Decision &d = f.decisions.back();
  EXPECT_EQ(d.reason, StopReason::TimeUp);
  EXPECT_GT(f.latency_s, kTarget);  // late at any alpha
  EXPECT_NEAR(d.late_grace, FrameController::kLateGrace * kTarget, 1e-12);
  EXPECT_LT(f.alpha, 0.25 * kAlphaMax);            // not crushed
  EXPECT_LT(f.true_error, 1.0);                    // (2.33 at alpha 10)
  EXPECT_LE(f.bytes / 64e6, d.late_grace + 1e-4);  // and later by at most the grace
}

namespace {
// The first iteration of frame f, 10 ms after its request, on a link of bw.
Decision first_iteration(FrameController &ctl, Frame &f, double bw) {
  IterationInput in;
  in.now_s = 0.01;
  in.blocks = f.view();
  in.rays = f.levels.size();
  in.render_s = 0.009;
  in.link = {bw, 0.005};
  return ctl.iterate(in, [&](double a) { return f.bytes(a); });
}
}  // namespace

TEST(FrameController, DeliveryMarginIsBoundedAndIgnoresGarbage) {
  auto margin_after = [](const std::vector<double> &misses, bool enabled = true) {
    ControllerConfig cfg = config();
    cfg.delivery_margin = enabled;
    FrameController ctl(model(), cfg);
    for (double m : misses) ctl.observe_delivery(m);
    ctl.begin_frame(0.0);
    return ctl.delivery_margin();
  };
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  EXPECT_EQ(0.0, margin_after({0.01, 0.01, 0.01, 0.01}));  // 4: not yet
  EXPECT_DOUBLE_EQ(0.01, margin_after({0.01, 0.01, 0.01, 0.01, 0.01}));
  EXPECT_EQ(0.0, margin_after({nan, inf, -inf, nan, nan, nan}));
  EXPECT_DOUBLE_EQ(0.002, margin_after({nan, 0.001, 0.002, inf, 0.001, 0.001, 0.0015}));
  EXPECT_DOUBLE_EQ(-0.01, margin_after({-0.02, -0.01, -0.03, -0.01, -0.02}));  // early: the q95 given back
  EXPECT_DOUBLE_EQ(0.25 * kTarget, margin_after({600.0, 0.0, 0.0, 0.0, 0.0}));
  EXPECT_DOUBLE_EQ(-0.25 * kTarget, margin_after({-600.0, -600.0, -600.0, -600.0, -600.0}));
  EXPECT_EQ(0.0, margin_after({0.01, 0.01, 0.01, 0.01, 0.01}, false));
  // 32 kept: one old outlier ages out, and with 32 the second largest counts.
  std::vector<double> many(40, 0.001);
  many[0] = 0.03;
  EXPECT_DOUBLE_EQ(0.001, margin_after(many));
  many[39] = 0.03;
  EXPECT_DOUBLE_EQ(0.001, margin_after(many));
  many[38] = 0.02;
  EXPECT_DOUBLE_EQ(0.02, margin_after(many));
  // A frame plans with it: the budget is the one of T less the margin.
  FrameController ctl(model(), config());
  for (int i = 0; i < 5; ++i) ctl.observe_delivery(0.02);
  ctl.begin_frame(0.0);
  Frame f(scene());
  const Decision d = first_iteration(ctl, f, 16e6);
  EXPECT_DOUBLE_EQ(0.02, d.delivery_margin);
  FrameController plain(model(), config());
  plain.begin_frame(0.0);
  const Decision p = first_iteration(plain, f, 16e6);
  EXPECT_LT(d.budget_now, p.budget_now);
}

// Each miss is planned again with today's link estimate (frame_controller.h):
// its transfer term counted bytes / B_plan, today's plan counts bytes / B_now.
// A plan of an estimate well above today's counts at most 0: a start at 4x
// queued the warm-up frames behind the link, and their misses held the margin
// at its cap long after the estimate had come down.
TEST(FrameController, DeliveryMarginPlansMissesAgainWithTodaysEstimate) {
  struct Miss {
    double miss, bandwidth, bytes;
  };
  // One iteration at `bw` (the estimate the next frame plans the misses with),
  // then the margin of the next frame.
  auto margin_after = [](const std::vector<Miss> &misses, double bw) {
    FrameController ctl(model(), config());
    for (const Miss &m : misses) ctl.observe_delivery(m.miss, {m.bandwidth, m.bytes});
    ctl.begin_frame(0.0);
    Frame f(scene());
    first_iteration(ctl, f, bw);
    ctl.begin_frame(1.0);
    return ctl.delivery_margin();
  };
  const double nan = std::numeric_limits<double>::quiet_NaN();
  // Application-limited (loopback): the transfer takes no time, the path 10 ms
  // the plan does not see, and the estimate swings from 5 to 640 MB/s.  A
  // 100 kB frame planned at B missed its plan by 10 ms - 100 kB / B.
  std::vector<Miss> swinging;
  for (int k = 0; k < 8; ++k) {
    const double bw = 5e6 * (1 << k);
    swinging.push_back({0.010 - 1e5 / bw, bw, 1e5});
  }
  // Planned again at 640 MB/s each lands 10 ms after that plan, less 0.16 ms.
  EXPECT_NEAR(0.010 - 1e5 / 640e6, margin_after(swinging, 640e6), 1e-12);
  // At 5 MB/s today's plan counts 20 ms of transfer: every frame 10 ms early.
  EXPECT_NEAR(0.010 - 1e5 / 5e6, margin_after(swinging, 5e6), 1e-12);
  // Link-limited, started 4x too high: 10 kB frames planned at 4 MB/s took
  // 10 ms on the 1 MB/s link and 20 ms more in its queue.
  const std::vector<Miss> warm_up(5, {0.030 - 0.0025 + 0.010, 4e6, 1e4});
  EXPECT_NEAR(0.0375, margin_after(warm_up, 4e6), 1e-12);  // still the link they were planned for
  EXPECT_EQ(0.0, margin_after(warm_up, 1e6));              // an estimate since left: at most 0
  auto mixed = warm_up;
  for (int i = 0; i < 5; ++i) mixed.push_back({0.001, 1.1e6, 1e4});
  EXPECT_NEAR(0.001 - (0.01 - 1e4 / 1.1e6), margin_after(mixed, 1e6), 1e-12);  // the frames since
  // A plan of unknown bandwidth or size is taken as it is, and within the
  // ratio an estimate above today's only moves the miss by its transfer.
  EXPECT_NEAR(
      0.002,
      margin_after({{0.002, nan, 1e4}, {0.002, 1e6, nan}, {0.001, 1e6, 1e4}, {0.0, nan, nan}, {0.001, 1e6, 0.0}}, 1e6),
      1e-12);
  EXPECT_NEAR(
      0.005 - (0.01 - 1e4 / 1.45e6),
      margin_after({{0.005, 1.45e6, 1e4}, {0.0, 1e6, 1e4}, {0.0, 1e6, 1e4}, {0.0, 1e6, 1e4}, {0.0, 1e6, 1e4}}, 1e6),
      1e-12);
  // A frame without an estimate yet plans nothing again.
  EXPECT_NEAR(0.0375, margin_after(warm_up, nan), 1e-12);
}

TEST(FrameController, FollowsABandwidthDropWithinAFewFrames) {
  const int drop = 6;
  const auto frames = run_stream(scene(), 14, [](int i) { return i < drop ? 64e6 : 2e6; });
  for (const auto &f : frames) expect_sane(f, "drop");
  int late_after_drop = 0;
  for (int i = drop; i < 14; ++i) {
    std::printf("frame %d: alpha %.3f latency %.1f ms\n", i, frames[i].alpha, frames[i].latency_s * 1e3);
    if (frames[i].latency_s > kTarget) {
      EXPECT_EQ(i, drop) << "still late " << i - drop << " frames after the drop";
      ++late_after_drop;
    }
  }
  // Only the frame planned before any feedback showed the drop is late.
  EXPECT_LE(late_after_drop, 1);
  EXPECT_GT(frames.back().alpha, 10.0 * frames[drop - 1].alpha);
  // And back up.
  const auto up = run_stream(scene(), 12, [](int i) { return i < 6 ? 2e6 : 64e6; });
  for (int i = 9; i < 12; ++i) {
    EXPECT_LE(up[i].latency_s, kTarget);
    EXPECT_LT(up[i].alpha, 0.2 * up[5].alpha) << i;
  }
}

TEST(FrameController, DegenerateFramesFinishWithFiniteValues) {
  struct Case {
    const char *name;
    Scene scene;
  };
  Scene spike = flat_scene(kBlocks, 0.0, 0.0);
  spike.detail[kBlocks / 2] = 1e4;  // one block with a single bright voxel
  spike.dc[kBlocks / 2] = 255.0;
  const Case cases[] = {
      {"empty", flat_scene(kBlocks, 0.0, 0.0)},
      {"constant", flat_scene(kBlocks, 0.0, 40.0)},
      {"opaque", flat_scene(kBlocks, 20.0, 200.0)},
      {"single bright voxel", spike},
  };
  for (const Case &c : cases) {
    for (double bw : {2e6, 64e6}) {
      const auto frames = run_stream(c.scene, 3, [bw](int) { return bw; });
      for (const auto &f : frames) {
        expect_sane(f, c.name);
        EXPECT_LE(f.latency_s, kTarget) << c.name;
      }
    }
  }
  // The empty frame is done at once, at the best quality (its size does
  // not depend on alpha).
  const auto empty = run_stream(cases[0].scene, 2, [](int) { return 16e6; });
  EXPECT_EQ(empty.back().decisions.size(), 1u);
  EXPECT_EQ(empty.back().alpha, kAlphaMin);

  // A frame without blocks.
  FrameController ctl(model(), config());
  ctl.begin_frame(0.0);
  IterationInput in;
  in.now_s = 0.001;
  const Decision d = ctl.iterate(in, [](double) { return 10.0; });
  EXPECT_TRUE(d.done);
  EXPECT_EQ(d.reason, StopReason::AllMaxLevel);
  EXPECT_TRUE(std::isfinite(d.alpha));
}

TEST(FrameController, ExtremeBandwidthsDoNotStall) {
  const double inf = std::numeric_limits<double>::infinity();
  for (double bw : {1e3, 1e12}) {
    for (double start : {0.0, 2e6, inf}) {
      const auto frames = run_stream(
          scene(), 3, [bw](int) { return bw; }, config(), start);
      for (const auto &f : frames) expect_sane(f, "extreme");
      const FrameResult &f = frames.back();
      if (bw < 1e6) {  // braces: EXPECT_* are if/else macros
        EXPECT_EQ(f.alpha, kAlphaMax);
        EXPECT_EQ(f.decisions.back().reason, StopReason::TimeUp);
        EXPECT_LE(f.decisions.size(), 3u);
      } else {
        // An unlimited link shows only lower bounds (a burst arrives within
        // the clock resolution), so from a start value of 0 the estimate
        // climbs with the frames' sizes: near, not yet at, the best quality.
        EXPECT_LE(f.alpha, start > 0.0 ? kAlphaMin : 0.05) << start;
        EXPECT_LE(f.latency_s, kTarget);
      }
    }
  }
  // Unusable link estimates passed directly.
  for (double bw : {0.0, -5.0, std::nan(""), inf}) {
    FrameController ctl(model(), config());
    Frame fr(scene());
    ctl.begin_frame(0.0);
    IterationInput in;
    in.now_s = 0.001;
    in.blocks = fr.view();
    in.rays = kBlocks;
    in.render_s = 0.0005;
    in.link = {bw, std::nan("")};
    const Decision d = ctl.iterate(in, [&](double a) { return fr.bytes(a); });
    EXPECT_TRUE(std::isfinite(d.alpha) && std::isfinite(d.budget_now)) << bw;
  }
}

TEST(FrameController, FrozenClockAndBrokenMeasurementsStillTerminate) {
  ControllerConfig cfg = config();
  cfg.max_iterations = 50;
  FrameController ctl(model(), cfg);
  Frame f(scene());
  ctl.begin_frame(0.0);
  const float nan = std::nanf("");
  int iterations = 0;
  for (;; ++iterations) {
    ASSERT_LT(iterations, 60);
    IterationInput in;
    in.now_s = 0.0;  // the clock never moves
    in.blocks = f.view();
    in.rays = 0;
    in.render_s = std::nan("");
    in.link = {std::numeric_limits<double>::infinity(), 0.0};
    f.sl[0] = nan;  // a broken measurement
    const Decision d = ctl.iterate(in, [](double) { return std::nan(""); });
    EXPECT_TRUE(std::isfinite(d.error_now) && std::isfinite(d.alpha));
    if (d.done) break;
    f.advance(d.blocks);
  }
  EXPECT_LE(iterations, 50);
  // A block count change within a frame is an error, not a crash.
  ctl.begin_frame(1.0);
  Frame g(scene());
  IterationInput in;
  in.now_s = 1.001;
  in.blocks = g.view();
  in.rays = kBlocks;
  in.render_s = 0.001;
  const Decision d = ctl.iterate(in, [&](double a) { return g.bytes(a); });
  ASSERT_FALSE(d.done);
  in.blocks.count = 10;
  EXPECT_THROW(ctl.iterate(in, nullptr), std::invalid_argument);
  in.blocks = BlockView{5, nullptr, nullptr, nullptr};
  EXPECT_THROW(ctl.iterate(in, nullptr), std::invalid_argument);
}

TEST(FrameController, ProbesEveryThirdIterationAndChecksTheFinalSize) {
  const auto frames = constant(16e6, 3);
  const FrameResult &f = frames.back();
  for (const Decision &d : f.decisions) {
    if (!d.done) {
      EXPECT_EQ(d.probed, d.iteration % 3 == 0) << d.iteration;
    }
  }
  // The final size is measured, not extrapolated, and fits the budget.
  const Decision &last = f.decisions.back();
  EXPECT_TRUE(last.probed);
  EXPECT_DOUBLE_EQ(last.measured_bytes, f.bytes);
  EXPECT_LE(last.measured_bytes, last.budget_now);
}

TEST(FrameController, InterruptVariantsOrderRenderTime) {
  auto render = [](InterruptRule r) { return constant(16e6, 4, config(r)).back().render_s; };
  const double standard = render(InterruptRule::Standard);
  const double bias05 = render(InterruptRule::Bias05);
  const double bias2 = render(InterruptRule::Bias2);
  const auto half = constant(16e6, 4, config(InterruptRule::HalfTime)).back();
  std::printf("render ms: standard %.1f, bias 0.5 %.1f, bias 2 %.1f, half time %.1f\n", standard * 1e3, bias05 * 1e3,
              bias2 * 1e3, half.render_s * 1e3);
  EXPECT_GT(bias05, standard);
  EXPECT_LT(bias2, standard);
  EXPECT_EQ(half.decisions.back().reason, StopReason::HalfTime);
  EXPECT_GE(half.decisions.back().error_now, 0.0);
}

TEST(FrameController, FixedQualityBaselineKeepsItsAlpha) {
  ControllerConfig cfg = config();
  const double q90 = alpha_from_quality(90);  // the codec's float32 0.2
  cfg.fixed_alpha = q90;
  const auto frames = constant(64e6, 3, cfg);
  for (const auto &f : frames) {
    EXPECT_EQ(f.alpha, q90);
    for (const Decision &d : f.decisions) EXPECT_EQ(d.alpha_next, q90);
    EXPECT_LE(f.latency_s, kTarget);
  }
  // Too slow a link for quality 90: the frame stops refining as soon as the
  // next iteration could not be sent in time, and ends up coarser than the
  // adaptive controller's frame.
  const auto slow = constant(2e6, 3, cfg);
  EXPECT_EQ(slow.back().alpha, q90);
  EXPECT_EQ(slow.back().decisions.back().reason, StopReason::TimeUp);
  EXPECT_LE(slow.back().decisions.size(), 4u);
  EXPECT_LE(slow.back().latency_s, kTarget);
  const auto adaptive = constant(2e6, 3);
  std::printf("2 MB/s true error: quality 90 fixed %.3f, adaptive %.3f\n", slow.back().true_error,
              adaptive.back().true_error);
  EXPECT_LT(adaptive.back().true_error, slow.back().true_error);
}

TEST(FrameController, PredictedErrorRankingBeatsLevelOnly) {
  ControllerConfig a = config(), b = config();
  a.sampling = SamplingCriterion::PredictedError;
  b.sampling = SamplingCriterion::LevelOnly;
  // A scene with very uneven detail, where placing rays matters.
  Scene s = random_scene(kBlocks, 9, 0.0, 2.0);
  for (size_t i = 0; i < kBlocks; i += 7) s.detail[i] = 80.0;
  const double ea = run_stream(
                        s, 3, [](int) { return 16e6; }, a)
                        .back()
                        .true_error;
  const double eb = run_stream(
                        s, 3, [](int) { return 16e6; }, b)
                        .back()
                        .true_error;
  std::printf("true error: s(sigma_r) %.4f, s(l_max - l) %.4f\n", ea, eb);
  EXPECT_LT(ea, eb);
}

TEST(FrameController, UntrainedHeuristicModelStillMeetsTheLatency) {
  for (double bw : {2e6, 16e6, 64e6}) {
    FrameController ctl(ErrorModel::heuristic(), config());
    BandwidthEstimator est;
    Link link;
    link.bandwidth_Bps = bw;
    double t = 0.0;
    for (int i = 0; i < 4; ++i) {
      const FrameResult f = run_frame(ctl, est, scene(), t, link);
      t = f.end_s;
      expect_sane(f, "heuristic");
      EXPECT_LE(f.latency_s, kTarget) << bw << " frame " << i;
      if (i == 3) {
        std::printf("heuristic model, %.0f MB/s: alpha %.3f, error %.3f, %zu iterations, %s\n", bw / 1e6, f.alpha,
                    f.true_error, f.decisions.size(), stop_reason_name(f.decisions.back().reason));
      }
    }
  }
}
