// SPDX-License-Identifier: LGPL-2.1-or-later
// The element messages balanceenc posts (fields in docs/design/balanceenc.md):
//   "balanceenc-frame"      one per sent frame, after it was pushed;
//   "balanceenc-iteration"  one per controller decision (`post-iterations`).
// Built here from values the controller glue collected; nothing is decided here.
#pragma once

#include <gst/gst.h>

#include <cstddef>
#include <cstdint>

#include "control/frame_controller.h"
#include "gst/balance_link_feedback.h"
#include "gst/gstvolraymeta.h"

namespace balance {

// What a sent frame reports.
struct SentFrameReport {
  const Decision *decision = nullptr;  // the final one: it plans no blocks
  bool steered = false;                // a meta frame of a source we steer
  bool repeat = false;                 // volraysrc repeating a finished frame
  bool key = false;
  uint64_t request_id = 0, total_rays = 0;
  GstClockTime total_render_time = 0;
  size_t bytes = 0;
  LinkReport link;                  // as of the decision
  double quantization_error = 0.0;  // control/quantization_error.h
  double target_latency_s = 0.0, request_time_s = 0.0;
  double delivery_margin_s = 0.0, delivery_miss_s = 0.0;
  double encode_time_s = 0.0;  // emit start to the end of the push
  double elapsed_s = 0.0;      // request to the end of the push
  LinkReport counters;         // as of the push (the frame's own feedback comes later)
};

// Where an iteration's time went on this side (seconds).
struct IterationCost {
  double handoff = 0, sigma = 0, probe = 0, decide = 0, plan = 0;
};

// "balanceenc-frame": the frame's decision, its link estimate and its times;
// frame-latency is elapsed + the frame's transfer time at that estimate.
GstMessage *frame_message(GstElement *owner, const SentFrameReport &r);

// "balanceenc-iteration": what Fig. 1 of the paper plots, and the iteration's
// cost by part (docs/results/iteration-cost.md).
GstMessage *iteration_message(GstElement *owner, const GstVolrayMeta &meta, const Decision &d, const IterationCost &c);

}  // namespace balance
