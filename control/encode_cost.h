// SPDX-License-Identifier: LGPL-2.1-or-later
// The encode cost the controller plans each frame with
// (ControllerConfig::encode_time_s, frame_controller.h): what a sent frame
// costs after its final decision besides its transfer, as the median of the
// last kWindow sent frames.
//
// One frame's cost (seconds, all measured by the element):
//   cost = decision_tail + emit + max(0, push - bytes / B)
//   decision_tail  from the clock the final decision counted from to the
//                  start of the emit: the decision's own work (the outlook,
//                  shorter plans, the final size checks' encodes), time the
//                  plan did not see;
//   emit           the final Encoder::emit();
//   push           the hand-off downstream after the emit, less the frame's
//                  expected time on the link (B through usable_bandwidth(),
//                  control/rate_clamp.h): a sink that blocks while the link
//                  carries the frame (balanceshaper, a full socket buffer)
//                  would otherwise count the transfer twice, once in the byte
//                  budget and once here.
// Counted from the emit only, the 10 ms decision and 3.5 ms size check of a
// 1024x600 frame were in no plan.  Repeats of a finished frame, which no plan
// waits for, are not observed: a few hundred bytes in 0.6 ms, they outnumbered
// the real frames in the median (the 20 ms encode of a 250 kB frame planned as
// 0.6-5 ms, frames 8-27 ms late in eval-bench cpu1024 over netns).
//
// The estimate is the median of the window (the upper one of an even count),
// clamped to [kMin, max(kMin, 0.5 target latency)] so that a stalled sink
// cannot eat the whole latency budget; one stalled push does not shrink the
// next frames' byte budgets for long (a mean took a dozen frames to forget it).
// Before the first frame it is kInitial.  Non-finite costs are not observed.
#pragma once

#include <array>
#include <cstddef>

namespace balance {

class EncodeCostEstimate {
 public:
  static constexpr size_t kWindow = 5;
  static constexpr double kInitial = 0.005;  // s
  static constexpr double kMin = 0.0005;     // s

  // One frame's cost from its parts (the formula above); negative parts count as 0.
  static double frame_cost(double decision_tail_s, double emit_s, double push_s, double bytes, double bandwidth_Bps);

  // A sent frame cost `cost_s`; the stream's target latency bounds the estimate.
  void observe(double cost_s, double target_latency_s);

  // The planning value (seconds).
  double seconds() const { return estimate_; }

 private:
  std::array<double, kWindow> costs_{};
  size_t count_ = 0;
  double estimate_ = kInitial;
};

}  // namespace balance
