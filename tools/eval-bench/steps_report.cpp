// SPDX-License-Identifier: LGPL-2.1-or-later
// See steps_report.h.
#include "tools/eval-bench/steps_report.h"

#include <cmath>

#include "tools/common/json_writer.h"
#include "tools/eval-bench/steps.h"

namespace balance::eval {

void print_steps(std::FILE *out, const std::vector<RunResult> &runs, int step_requests) {
  std::fprintf(out,
               "\nsteps: %d requests per step; recovered = the first of %d frames in a row within T; "
               "in T after %gs = the requests made %g s or later after the change, shown within T\n",
               step_requests, kRecoveryRun, kSettleS, kSettleS);
  for (const RunResult &r : runs) {
    if (!r.available) {
      std::fprintf(out, "%-16s %-14s unavailable: %s\n", r.config.c_str(), r.dataset.c_str(), r.reason.c_str());
      continue;
    }
    std::fprintf(out, "%s, %s, T %.1f ms, %llu RTP packets lost; rate: tc tbf's, payload %.3f of it\n",
                 r.config.c_str(), r.dataset.c_str(), r.latency_target * 1000, r.lost_packets, r.payload_share);
    std::fprintf(out, "  %4s %10s %8s %7s %7s %7s %9s %11s %10s %8s %9s %11s %8s\n", "step", "rate B/s", "at s",
                 "shown", ">T", ">2T", "to <=2T", "recovery s", "in T >1s", "MS-SSIM", "lat. med", "estimate",
                 "/payload");
    for (const StepStats &s : step_stats(r, step_requests)) {
      char rec[32], to2[16];
      if (std::isnan(s.recovery_s))
        std::snprintf(rec, sizeof rec, "never");
      else
        std::snprintf(rec, sizeof rec, "%.3f", s.recovery_s);
      if (s.frames_to_2T < 0)
        std::snprintf(to2, sizeof to2, "never");
      else
        std::snprintf(to2, sizeof to2, "%d", s.frames_to_2T);
      char settled[24] = "-";  // the step was shorter than kSettleS
      if (s.settled > 0) std::snprintf(settled, sizeof settled, "%d/%d", s.settled_in_T, s.settled);
      std::fprintf(out, "  %4d %10.0f %8.3f %3d/%-3d %7d %7d %9s %11s %10s %8.4f %9.4f %11.0f %8.3f\n", s.index, s.rate,
                   s.at_s, s.shown, s.requested, s.over_T, s.over_2T, to2, rec, settled, s.msssim, s.latency_median,
                   s.estimate, s.estimate_ratio);
    }
  }
}

void write_steps_json(std::ostream &out, const BenchInfo &info, const std::vector<RunResult> &runs, int step_requests) {
  JsonWriter w(out, 3);
  w.begin_object().field("scale", info.scale->name).field("width", info.scale->width);
  w.field("height", info.scale->height).field("link", info.link).field("machine", machine_description());
  w.field("seconds", info.seconds, 1).field("step_requests", step_requests).field("recovery_run", kRecoveryRun);
  w.field("settle_s", kSettleS, 2);
  w.key("runs").begin_array();
  for (const RunResult &r : runs) {
    w.begin_object().field("configuration", r.config).field("method", r.method).field("dataset", r.dataset);
    w.field("repetition", r.repetition).field("latency_target_s", r.latency_target, 4);
    w.field("available", r.available);
    if (!r.available) w.field("reason", r.reason);
    // What the encoder was told: the payload share of the first rate.
    w.field("payload_share", r.payload_share, 4);
    if (r.method == "x264") w.field("fixed_bitrate_bps", r.bandwidth * r.payload_share, 0);
    if (r.method == "balance") w.field("start_bandwidth_bps", r.bandwidth * r.payload_share * r.start_factor, 0);
    w.field("packets_lost", r.lost_packets);
    const double t0 = run_start(r);
    w.key("steps").begin_array();
    for (const StepStats &s : step_stats(r, step_requests))
      w.begin_object(true)
          .field("index", s.index)
          .field("rate_bps", s.rate, 0)
          .field("at_s", s.at_s, 4)
          .field("requested", s.requested)
          .field("shown", s.shown)
          .field("over_T", s.over_T)
          .field("over_2T", s.over_2T)
          .field("frames_to_2T", s.frames_to_2T)
          .field("recovery_s", s.recovery_s, 4)
          .field("settled_requests", s.settled)
          .field("settled_in_T", s.settled_in_T)
          .field("ms_ssim", s.msssim, 4)
          .field("latency_median_s", s.latency_median, 4)
          .field("estimate_bps", s.estimate, 0)
          .field("estimate_ratio", s.estimate_ratio, 4)
          .end_object();
    w.end_array().key("frames").begin_array();
    for (const FrameRecord &f : r.frames)
      w.begin_object(true)
          .field("pose", f.pose)
          .field("step", step_requests > 0 ? f.pose / step_requests : 0)
          .field("time_s", f.requested_at - t0, 4)
          .field("latency_s", f.latency, 4)
          .field("ms_ssim", f.msssim, 4)
          .field("psnr", f.psnr, 3)
          .field("sigma_r", f.sigma, 4)
          .field("bytes", f.bytes)
          .field("quality", f.quality, 1)
          .field("estimate_bps", f.enc.bandwidth, 0)
          .field("estimate_source", f.enc.source)
          .field("twcc_reports", f.enc.twcc_reports)
          .end_object();
    w.end_array().end_object();
  }
  w.end_array().end_object();
  out << "\n";
}

}  // namespace balance::eval
