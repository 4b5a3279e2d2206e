// SPDX-License-Identifier: LGPL-2.1-or-later
// The controller side of balanceenc: the paper's Alg. 1 (control/frame_controller.h)
// wired to GStreamer.  docs/design/balanceenc.md describes it in prose.
//
// Per input buffer (streaming thread):
//   * with a GstVolrayMeta that is not final (volraysrc steered by us): the
//     blocks that reached a new level get their luma sigmas (the first 64 of
//     codec block_weighted_frequencies(), exactly as tools/train-model), the
//     FrameController decides; "continue" sends a volray-plan event upstream
//     (blocks + ray budget) and the buffer is dropped; "done" sends a done
//     plan and the frame is coded at the chosen alpha;
//   * final meta of a new request: one last decision, coded and sent;
//   * final meta of a request already sent (volraysrc repeating a finished
//     frame): coded at the last alpha, sent, marked `repeat`;
//   * no meta (any other source): one decision per frame, only the alpha for
//     the byte budget (bandwidth and latency estimates).
// Size probes call the codec's Encoder::compressed_size() on the analysed
// frame; the final frame is Encoder::emit() at the decided alpha.
//
// The link estimate (bandwidth, latency, where it came from) is not made
// here: balanceenc's LinkFeedback (gst/balance_link_feedback.h) turns TWCC,
// QoS and RTCP into it, and the glue asks for it through a LinkSource.
//
// One element message "balanceenc-frame" per sent frame (fields in
// docs/design/balanceenc.md).  This header exposes no control/ or codec/
// types besides the Encoder forward declaration.
#pragma once

#include <gst/gst.h>

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "gst/balance_link_feedback.h"

namespace balance {

class Encoder;

// Values of balanceenc's `sampling` and `interrupt` enums, in the order of
// balance::SamplingCriterion and balance::InterruptRule.
enum GlueSampling { kSamplingPredicted = 0, kSamplingLevel, kSamplingGradient, kSamplingLevelOnly };
enum GlueInterrupt { kInterruptStandard = 0, kInterruptBias05, kInterruptBias2, kInterruptHalfTime };

struct ControlSettings {
  double latency_s = 0.150;         // target frame latency t-bar
  double iteration_time_s = 0.010;  // delta-t
  int sampling = kSamplingPredicted;
  int interrupt = kInterruptStandard;
  int quality = 0;                 // 0: adaptive alpha; 1..100: fixed baseline
  bool post_iterations = false;    // a balanceenc-iteration message per decision
  bool shorter_iterations = true;  // ControllerConfig::shorter_iterations
  bool latency_feedback = true;    // ControllerConfig::delivery_margin
  bool measured_floor = true;      // ControllerConfig::measured_floor
};

struct FrameInput {
  GstBuffer *buffer = nullptr;  // for the meta
  const uint8_t *rgba = nullptr;
  size_t stride = 0;
  int width = 0, height = 0;
  bool key = false;  // a key frame is due (forced or by interval)
};

struct FrameResult {
  bool send = false;  // false: an intermediate iteration, drop it
  bool key = false;   // the coded frame is a key frame
  size_t bytes = 0;   // coded size (in the encoder's output vector)
};

// The link estimate at a time (g_get_monotonic_time() in seconds); called on
// the streaming thread.
using LinkSource = std::function<LinkReport(double now_s)>;

class ControllerGlue {
 public:
  // Without a `link` the glue plans for 2 MB/s and 5 ms (balanceenc's defaults).
  ControllerGlue(GstElement *owner, LinkSource link);
  ~ControllerGlue();
  ControllerGlue(const ControllerGlue &) = delete;
  ControllerGlue &operator=(const ControllerGlue &) = delete;

  // The shipped model: the source tree's control/models when the plugin
  // runs from its build directory, the installed data directory otherwise.
  static std::string default_model_path();

  // Loads and validates a model file; throws std::runtime_error (the model
  // file error's reason, with the path) and keeps the previous model.
  void load_model(const std::string &path);
  bool has_model() const;

  // Copied once per frame by the element (under its object lock).
  void set_settings(const ControlSettings &settings);

  // Answers the volray-steering query (TRUE: we steer).  FALSE for other queries.
  bool answer_steering_query(GstQuery *query);

  // The frame decision; codes into `out` when it is sent.  Sends volray-plan
  // events upstream through `sinkpad`.  Throws what the codec throws.
  FrameResult process(const FrameInput &in, Encoder &encoder, std::vector<uint8_t> &out, GstPad *sinkpad);

  // After a sent frame was pushed: measures the hand-off time and posts the
  // element message.
  void frame_pushed();

  // Flush: forget the frame in progress.
  void reset();
  // Stop: also forget that we steer (the source asks again when it restarts).
  void stop();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace balance
