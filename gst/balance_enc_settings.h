// SPDX-License-Identifier: LGPL-2.1-or-later
// balanceenc's properties: their specs (names, units, ranges, defaults) and
// the values the element keeps for them.
//
// Two groups.  The stream's settings are the user's: `quality`, `latency`,
// `bandwidth`, `key-int-max`, `slice-size`, `model` and the transport links
// (`rtpbin`, `rtp-session`, `tcp-sink`).  The tuning switches are the
// research knobs the evaluation compares (the paper's delta-t, sampling
// criteria and interrupt rules, and the refinements measured against the
// paper's algorithm, docs/results/evaluation.md): their defaults are the measured
// choice, their blurbs begin with "Tuning:", and docs/user/elements.md lists them in a
// table of their own.  Units are in the blurbs, as GStreamer's elements state
// them ("in milliseconds", "in bytes per second").
//
// The values are read and written under the element's object lock; the
// transport links are not kept here (balanceenc hands them to its
// LinkFeedback).
#pragma once

#include <gst/gst.h>

#include <optional>
#include <string>

#include "gst/balance_controller_glue.h"

namespace balance {

// jpegenc-style property ids and defaults.
enum {
  PROP_0,
  PROP_QUALITY,
  PROP_KEY_INT_MAX,
  PROP_LATENCY,
  PROP_BANDWIDTH,
  PROP_SLICE_SIZE,
  PROP_MODEL,
  PROP_RTPBIN,
  PROP_RTP_SESSION,
  PROP_TCP_SINK,
  // Tuning.
  PROP_ITERATION_TIME,
  PROP_SAMPLING,
  PROP_INTERRUPT,
  PROP_POST_ITERATIONS,
  PROP_SHORTER_ITERATIONS,
  PROP_LATENCY_FEEDBACK,
  PROP_MEASURED_FLOOR,
};

#define DEFAULT_QUALITY 0       // the adaptive alpha of the controller; 1..100 the fixed baselines
#define DEFAULT_KEY_INT_MAX 0   // only the first and on request
#define DEFAULT_LATENCY 150     // ms, target frame latency
#define DEFAULT_BANDWIDTH 2e6   // bytes/s, start value and fallback
#define DEFAULT_SLICE_SIZE 600  // bytes
#define DEFAULT_RTP_SESSION 0
#define DEFAULT_ITERATION_TIME 10.0  // ms, delta-t
#define DEFAULT_SAMPLING balance::kSamplingPredicted
#define DEFAULT_INTERRUPT balance::kInterruptStandard
#define DEFAULT_POST_ITERATIONS false
#define DEFAULT_SHORTER_ITERATIONS true
#define DEFAULT_LATENCY_FEEDBACK true
#define DEFAULT_MEASURED_FLOOR true

// The research switches (ControlSettings' fields of the same names).
struct EncTuning {
  double iteration_time_ms = DEFAULT_ITERATION_TIME;
  int sampling = DEFAULT_SAMPLING;
  int interrupt = DEFAULT_INTERRUPT;
  bool post_iterations = DEFAULT_POST_ITERATIONS;
  bool shorter_iterations = DEFAULT_SHORTER_ITERATIONS;
  bool latency_feedback = DEFAULT_LATENCY_FEEDBACK;
  bool measured_floor = DEFAULT_MEASURED_FLOOR;
};

struct EncSettings {
  int quality = DEFAULT_QUALITY;
  guint key_int_max = DEFAULT_KEY_INT_MAX;
  guint latency_ms = DEFAULT_LATENCY;
  double bandwidth_Bps = DEFAULT_BANDWIDTH;
  guint slice_size = DEFAULT_SLICE_SIZE;
  guint rtp_session = DEFAULT_RTP_SESSION;
  std::optional<std::string> model;  // unset: the shipped model
  EncTuning tuning;

  // The property's value from / into `value`; false for an id not kept here
  // (the transport elements) or unknown.
  bool set(guint prop_id, const GValue *value);
  bool get(guint prop_id, GValue *value) const;

  // What the controller glue plans the frame with.
  ControlSettings control() const;
};

// Installs every property of balanceenc on its class.
void install_enc_properties(GObjectClass *klass);

}  // namespace balance
