// SPDX-License-Identifier: LGPL-2.1-or-later
// See report_json.h.
#include "tools/eval-bench/report_json.h"

#include <sys/utsname.h>

#include <fstream>
#include <thread>

#include "tools/eval-bench/baseline_sweep.h"
#include "tools/common/json_writer.h"
#include "tools/eval-bench/estimation.h"
#include "tools/eval-bench/scales.h"
#include "tools/eval-bench/steps.h"

namespace balance::eval {
namespace {

void write_summary(JsonWriter &w, const Summary &s) {
  w.field("ms_ssim", s.msssim, 4).field("psnr", s.psnr, 4).field("sigma_r", s.sigma, 4);
  w.field("render_s", s.render, 4).field("transfer_s", s.transfer, 4).field("within_target", s.within, 4);
  w.field("latency_s", s.latency, 4).field("quality", s.quality, 1).field("bytes", s.bytes, 0);
  w.field("shown", s.shown).field("requested", s.requested).field("packets_lost", s.lost);
}

void write_frames(JsonWriter &w, const Row &r) {
  w.key("frames").begin_array();
  for (const RunResult *run : r.runs) {
    const double t0 = run_start(*run);
    for (const FrameRecord &f : run->frames) {
      w.begin_object().field("dataset", run->dataset).field("repetition", run->repetition).field("pose", f.pose);
      w.field("time_s", f.requested_at - t0, 4);
      w.field("latency_s", f.latency, 4).field("render_s", f.render, 4).field("transfer_s", f.transfer, 4);
      w.field("bytes", f.bytes).field("ms_ssim", f.msssim, 4).field("psnr", f.psnr, 4).field("sigma_r", f.sigma, 4);
      w.field("alpha", f.enc.alpha, 4).field("budget_bytes", f.enc.budget, 0).field("iterations", f.enc.iterations);
      w.field("stop_reason", f.enc.reason).field("estimate_bps", f.enc.bandwidth, 0);
      w.field("estimate_source", f.enc.source).field("delivery_margin_s", f.enc.delivery_margin, 5);
      w.field("released_margin_s", f.enc.released_margin, 5).field("delivery_miss_s", f.enc.delivery_miss, 5);
      w.field("encoder_elapsed_s", f.enc.elapsed, 5).field("planned_latency_s", f.enc.planned_latency, 5);
      w.field("latency_estimate_s", f.enc.latency_estimate, 5);
      w.field("error_predicted", f.enc.error_predicted, 6).field("error_quantization", f.enc.error_quantization, 6);
      w.field("sigma_r_luma", f.sigma_luma, 6);
      w.field("rays", f.enc.rays, 0);
      w.end_object();
    }
  }
  w.end_array();
}

void write_estimate(JsonWriter &w, const Row &r) {
  const EstimateStats e = estimate_stats(r);
  w.key("estimate").begin_object(true).field("warmup_requests", kEstimateWarmup).field("frames", e.frames);
  w.field("payload_share", e.payload_share, 4);
  w.field("median_ratio", e.median_ratio, 4).field("p10_ratio", e.p10, 4).field("p90_ratio", e.p90, 4);
  w.field("within_15_percent", e.within15, 4).field("twcc_share", e.twcc_share, 4);
  w.field("first_request_within_15_percent", e.first_within15, 1);
  w.field("twcc_reports_per_frame", e.reports_per_frame, 3).end_object();
}

// One configuration (or one split of a sweep) as an object.
void write_row(JsonWriter &w, const Row &r, bool feedback) {
  const Config &c = *r.config;
  w.begin_object().field("name", r.name).field("group", c.group).field("method", c.method);
  w.field("bandwidth_index", c.bw).field("quality_setting", c.quality).field("latency_factor", c.latency_factor, 2);
  if (c.method != "balance") w.field("frame_time_fraction", c.frame_time_fraction, 2);
  if (c.method == "balance") w.field("start_factor", c.start_factor, 4);
  if (c.method == "balance" && feedback) write_estimate(w, r);
  w.field("available", r.available);
  if (!r.available) w.field("reason", r.reason);
  write_summary(w, r.summary);
  w.key("repetitions").begin_array();
  for (const Summary &s : r.per_rep)
    w.begin_object()
        .field("ms_ssim", s.msssim, 4)
        .field("psnr", s.psnr, 4)
        .field("within_target", s.within, 4)
        .field("latency_s", s.latency, 4)
        .field("bytes", s.bytes, 0)
        .end_object();
  w.end_array();
  if (r.is_sweep()) {
    w.field("best_split", r.best).field("target_share_met", r.target_met);
    w.key("sweep").begin_array();
    for (const Row &s : r.sweep) write_row(w, s, feedback);
    w.end_array();
  } else {
    write_frames(w, r);
  }
  w.end_object();
}

void write_fig1(JsonWriter &w, const Fig1Info &f) {
  w.key("fig1").begin_object();
  w.field("dataset", f.dataset).field("configuration", "b:adaptive@mid").field("pose", f.pose);
  w.field("recorded", f.recorded).field("request", f.result.request);
  w.field("sent_iteration", f.result.sent_iteration).field("stop_reason", f.result.stop_reason);
  w.field("error", f.result.error);
  w.key("iterations").begin_array();
  for (const Fig1Iteration &it : f.result.iterations)
    w.begin_object()
        .field("iteration", it.iteration)
        .field("decision", it.decision)
        .field("predicted_now", it.predicted_now, 4)
        .field("predicted_next", it.predicted_next, 4)
        .field("alpha", it.alpha, 4)
        .field("alpha_next", it.alpha_next, 4)
        .field("measured_now", it.measured_now, 4)
        .field("measured_next", it.measured_next, 4)
        .field("unquantized", it.unquantized, 4)
        .end_object();
  w.end_array().end_object();
}

}  // namespace

void write_results_json(std::ostream &out, const BenchInfo &info, const std::vector<Dataset> &datasets,
                        const std::vector<Row> &rows, const Fig1Info &fig1) {
  JsonWriter w(out, 2);
  const Scale &sc = *info.scale;
  w.begin_object().field("scale", sc.name).field("width", sc.width).field("height", sc.height);
  w.field("link", info.link).field("controller", info.controller).field("machine", machine_description());
  w.field("seconds", info.seconds, 1).field("repetitions", info.repeats).field("poses", sc.poses);
  w.field("feedback", info.feedback).field("client_load", info.client_load).key("start_guesses").begin_array(true);
  for (double f : info.start_guesses) w.value(f, 4);
  w.end_array();
  w.key("paper_bandwidths_mb_s").begin_array(true);
  for (double b : paper_bandwidths()) w.value(b / 1e6, 0);
  w.end_array().key("bytes_per_pixel_per_frame").begin_array(true);
  for (double b : bytes_per_pixel_per_frame()) w.value(b, 4);
  w.end_array().key("frame_time_fractions").begin_array(true);
  for (double f : info.frame_time_fractions) w.value(f, 2);
  w.end_array().field("target_share", kTargetShare, 2);
  w.key("datasets").begin_array();
  for (const Dataset &ds : datasets) {
    w.begin_object().field("name", ds.name).field("full_render_s", ds.full_render_s, 4);
    w.field("measured_full_render_s", ds.measured_full_s, 4).field("calibration", ds.from_file ? "file" : "measured");
    w.field("latency_target_s", ds.latency_s, 4).key("bandwidths").begin_array();
    for (double b : ds.bandwidths) w.value(b, 0);
    w.end_array().end_object();
  }
  w.end_array();
  w.key("configurations").begin_array();
  for (const Row &r : rows) write_row(w, r, info.feedback);
  w.end_array();
  write_fig1(w, fig1);
  w.end_object();
}

std::string machine_description() {
  struct utsname u;
  uname(&u);
  std::string cpu = "unknown CPU";
  std::ifstream f("/proc/cpuinfo");
  for (std::string line; std::getline(f, line);)
    if (line.rfind("model name", 0) == 0) {
      cpu = line.substr(line.find(':') + 2);
      break;
    }
  return cpu + ", " + std::to_string(std::thread::hardware_concurrency()) + " threads, " + u.sysname + " " + u.release;
}

}  // namespace balance::eval
