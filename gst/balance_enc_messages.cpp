// SPDX-License-Identifier: LGPL-2.1-or-later
// balanceenc's element messages (see the header).
#include "gst/balance_enc_messages.h"

#include "codec/quant_tables.h"
#include "control/interrupt_control.h"
#include "control/rate_clamp.h"
#include "gst/balance_clock.h"

namespace balance {
GstMessage *frame_message(GstElement *owner, const SentFrameReport &r) {
  const Decision &d = *r.decision;
  const LinkReport &l = r.link;
  const bool repeat = r.repeat;
  const double transfer = transfer_time_s(static_cast<double>(r.bytes), l.bandwidth_Bps) + l.latency_s;
  GstStructure *s = gst_structure_new(
      "balanceenc-frame", "request-id", G_TYPE_UINT64, static_cast<guint64>(r.request_id), "steered", G_TYPE_BOOLEAN,
      r.steered, "repeat", G_TYPE_BOOLEAN, repeat, "key", G_TYPE_BOOLEAN, r.key, "iterations", G_TYPE_UINT,
      repeat ? 0u : static_cast<guint>(d.iteration + 1), "stop-reason", G_TYPE_STRING,
      repeat ? "repeat" : stop_reason_name(d.reason), "alpha", G_TYPE_DOUBLE, d.alpha, "quality", G_TYPE_DOUBLE,
      static_cast<double>(quality_from_alpha(static_cast<float>(d.alpha))), "alpha-next", G_TYPE_DOUBLE, d.alpha_next,
      "error-predicted", G_TYPE_DOUBLE, d.error_now, "error-next", G_TYPE_DOUBLE, d.error_next, "error-quantization",
      G_TYPE_DOUBLE, r.quantization_error, "bytes", G_TYPE_UINT64, static_cast<guint64>(r.bytes), "budget-bytes",
      G_TYPE_DOUBLE, d.budget_now, "predicted-bytes", G_TYPE_DOUBLE, d.predicted_bytes, "render-time", G_TYPE_DOUBLE,
      ns_to_s(r.total_render_time), "rays", G_TYPE_UINT64, static_cast<guint64>(r.total_rays), "bandwidth",
      G_TYPE_DOUBLE, l.bandwidth_Bps, "bandwidth-source", G_TYPE_STRING, l.source, "bandwidth-confidence",
      G_TYPE_DOUBLE, l.confidence, "latency-estimate", G_TYPE_DOUBLE, l.latency_s, "target-latency", G_TYPE_DOUBLE,
      r.target_latency_s, "transfer-time", G_TYPE_DOUBLE, transfer, "request-time", G_TYPE_DOUBLE, r.request_time_s,
      "delivery-margin", G_TYPE_DOUBLE, r.delivery_margin_s, "delivery-miss", G_TYPE_DOUBLE, r.delivery_miss_s,
      "released-margin", G_TYPE_DOUBLE, repeat ? 0.0 : d.released_margin, "late-grace", G_TYPE_DOUBLE,
      repeat ? 0.0 : d.late_grace, nullptr);
  const LinkReport &c = r.counters;
  gst_structure_set(
      s, "encode-time", G_TYPE_DOUBLE, r.encode_time_s, "elapsed", G_TYPE_DOUBLE, r.elapsed_s, "frame-latency",
      G_TYPE_DOUBLE, r.elapsed_s + transfer, "twcc-reports", G_TYPE_UINT64, static_cast<guint64>(c.twcc_reports),
      "qos-events", G_TYPE_UINT64, static_cast<guint64>(c.qos_events), "rtcp-reports", G_TYPE_UINT64,
      static_cast<guint64>(c.rtcp_reports), "tcp-reports", G_TYPE_UINT64, static_cast<guint64>(c.tcp_reports), nullptr);
  return gst_message_new_element(GST_OBJECT(owner), s);
}

GstMessage *iteration_message(GstElement *owner, const GstVolrayMeta &meta, const Decision &d, const IterationCost &c) {
  GstStructure *s = gst_structure_new(
      "balanceenc-iteration", "request-id", G_TYPE_UINT64, meta.request_id, "iteration", G_TYPE_UINT, meta.iteration,
      "decision", G_TYPE_STRING, stop_reason_name(d.reason), "done", G_TYPE_BOOLEAN, d.done, "error-predicted",
      G_TYPE_DOUBLE, d.error_now, "error-next", G_TYPE_DOUBLE, d.error_next, "alpha", G_TYPE_DOUBLE, d.alpha,
      "alpha-next", G_TYPE_DOUBLE, d.alpha_next, "budget-bytes", G_TYPE_DOUBLE, d.budget_now, "budget-next",
      G_TYPE_DOUBLE, d.budget_next, "predicted-bytes", G_TYPE_DOUBLE, d.predicted_bytes, "planned-blocks", G_TYPE_UINT,
      static_cast<guint>(d.blocks.size()), "ray-budget", G_TYPE_UINT64, static_cast<guint64>(d.ray_budget),
      "next-iteration-time", G_TYPE_DOUBLE, d.next_iteration_s, "timing-margin", G_TYPE_DOUBLE, d.timing_margin,
      "render-time", G_TYPE_DOUBLE, ns_to_s(meta.render_time), "rays", G_TYPE_UINT64, meta.rays, "samples",
      G_TYPE_UINT64, meta.samples, "error-far", G_TYPE_DOUBLE, d.error_far, "far-time", G_TYPE_DOUBLE, d.far_s,
      nullptr);
  gst_structure_set(s, "time-resolve", G_TYPE_DOUBLE, ns_to_s(meta.resolve_time), "time-output", G_TYPE_DOUBLE,
                    ns_to_s(meta.output_time), "time-plan-wait", G_TYPE_DOUBLE, ns_to_s(meta.plan_wait_time),
                    "time-handoff", G_TYPE_DOUBLE, c.handoff, "time-sigma", G_TYPE_DOUBLE, c.sigma, "time-probe",
                    G_TYPE_DOUBLE, c.probe, "time-decide", G_TYPE_DOUBLE, c.decide, "time-plan", G_TYPE_DOUBLE, c.plan,
                    nullptr);
  return gst_message_new_element(GST_OBJECT(owner), s);
}

}  // namespace balance
