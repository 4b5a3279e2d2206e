// SPDX-License-Identifier: LGPL-2.1-or-later
// eval-bench: the paper's Table 5 (Frey, Sadlo, Ertl) on a shaped link, against
// volraysrc + x264enc and volraysrc + jpegenc.  docs/results/evaluation.md shows its output.
//
// Per dataset and configuration one live pipeline runs (run.h), in this process
// over balanceshaper or split in two over the kernel link (netns_link.h), and the
// program plays the user (play_user.h).  This file: the options, the scale and
// its calibration, the loop over repetitions, datasets and configurations, then
// the report (summary.h, report_table.h, report_json.h) and the plots
// (plot_script.h).  The command line: options.h.
#include <gst/gst.h>
#include <glib/gstdio.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "tools/common/plugin_find.h"
#include "tools/eval-bench/calibration.h"
#include "tools/eval-bench/configurations.h"
#include "tools/eval-bench/cpu_hogs.h"
#include "tools/eval-bench/estimation.h"
#include "tools/eval-bench/fig1.h"
#include "tools/eval-bench/netns_link.h"
#include "tools/eval-bench/netns_roles.h"
#include "tools/eval-bench/options.h"
#include "tools/eval-bench/pipelines.h"
#include "tools/eval-bench/plot_script.h"
#include "tools/eval-bench/references.h"
#include "tools/eval-bench/report_json.h"
#include "tools/eval-bench/report_table.h"
#include "tools/eval-bench/run.h"
#include "tools/eval-bench/scales.h"
#include "tools/eval-bench/steps.h"
#include "tools/eval-bench/steps_report.h"
#include "tools/eval-bench/summary.h"

namespace {

using namespace balance::eval;

// --out: made if it is not there; false with a message if it cannot be, or
// cannot be written to.
bool prepare_out_dir(const std::string &dir) {
  if (g_mkdir_with_parents(dir.c_str(), 0755) != 0) {
    std::fprintf(stderr, "eval-bench: cannot create the output directory %s: %s\n", dir.c_str(), std::strerror(errno));
    return false;
  }
  if (g_access(dir.c_str(), W_OK) != 0) {
    std::fprintf(stderr, "eval-bench: cannot write to the output directory %s: %s\n", dir.c_str(),
                 std::strerror(errno));
    return false;
  }
  return true;
}

// The link the runs use: netns where asked for (or auto) and possible.
// Returns false (exit 77) if --link netns cannot be had.
bool open_link(const Options &o, const Scale &sc, std::unique_ptr<NetnsLink> &netns, std::string &desc) {
  const std::string mode = o.feedback || o.steps ? "netns" : !o.link.empty() ? o.link : sc.default_link;
  desc = "balanceshaper (in-process)";
  if (mode == "shaper") return true;
  std::string why;
  netns = NetnsLink::create(why);
  if (!netns && mode == "netns") {
    std::fprintf(stderr, "eval-bench: --link netns unavailable: %s\n", why.c_str());
    return false;
  }
  if (netns)
    desc = std::string("netns (veth ") + NetnsLink::kServerAddress + " -> " + NetnsLink::kClientAddress +
           ", RTP/UDP, tc tbf at each bandwidth)";
  else
    desc = "balanceshaper (in-process; kernel shaping unavailable: " + why + ")";
  return true;
}

// References, the calibration in use, T and the bandwidths of every dataset;
// entries the calibration file lacks are added to it.  False on failure.
bool calibrate(const Options &o, const Scale &sc, std::vector<Dataset> &datasets) {
  Calibration calib;
  if (!o.calibration.empty()) {
    try {
      calib = read_calibration(o.calibration);
    } catch (const std::exception &e) {
      std::fprintf(stderr, "eval-bench: %s\n", e.what());
      return false;
    }
  }
  bool added = false;
  for (Dataset &ds : datasets) {
    std::string err;
    if (!render_references(ds, sc, err)) {
      std::fprintf(stderr, "eval-bench: references for %s failed: %s\n", ds.name.c_str(), err.c_str());
      return false;
    }
    const std::string key = calibration_key(ds.name, sc.width, sc.height);
    ds.from_file = calib.count(key) > 0;
    ds.full_render_s = ds.from_file ? calib[key] : ds.measured_full_s;
    if (!o.calibration.empty() && !ds.from_file) calib[key] = ds.measured_full_s, added = true;
    derive_targets(ds, sc);
    if (!o.bandwidths.empty()) ds.bandwidths = o.bandwidths;
    char how[256];
    if (ds.from_file)
      std::snprintf(how, sizeof how, "from %s; measured now %.1f ms", o.calibration.c_str(), ds.measured_full_s * 1000);
    else
      std::snprintf(how, sizeof how, "measured");
    std::printf("dataset %s: full render %.1f ms (%s), latency target %.1f ms, bandwidths %.0f / %.0f / %.0f B/s\n",
                ds.name.c_str(), ds.full_render_s * 1000, how, ds.latency_s * 1000, ds.bandwidths[0], ds.bandwidths[1],
                ds.bandwidths[2]);
    std::fflush(stdout);
  }
  if (added) {
    if (!write_calibration(o.calibration, calib)) {
      std::fprintf(stderr, "eval-bench: cannot write the calibration file %s\n", o.calibration.c_str());
      return false;
    }
    std::printf("calibration written to %s\n", o.calibration.c_str());
  }
  return true;
}

// Fig. 1: one frame of b:adaptive@mid (first dataset, pose 1), in this process
// without a link (the controller gets no feedback from either link).
Fig1Info record_fig1_frame(const Dataset &ds, const Scale &sc) {
  Fig1Info f;
  f.recorded = true, f.dataset = ds.name;
  f.pose = sc.poses > 1 ? 1 : 0;
  Config c;
  c.method = "balance", c.bw = 1;
  const PipelineParts pp = pipeline_parts(c, ds, sc, ds.latency_s, ds.bandwidths[1]);
  f.result = record_fig1(fig1_pipeline(pp), ds.latency_s, pose_azimuth(f.pose), ds.refs[f.pose].rgba.data(), sc.width,
                         sc.height);
  return f;
}

// How run_configurations reports each run: the table's runs in-process or over
// netns (lost packets and the qdisc), the steps' runs (lost packets).
enum class RunLines { kInProcess, kNetns, kSteps };

// Every selected configuration on every dataset; repetitions run the whole set
// again, so that every configuration sees the machine's load of its repetition
// (interleaved, not one configuration N times).  One progress line per run.
std::vector<RunResult> run_configurations(const std::vector<Config> &configs, const std::vector<Dataset> &datasets,
                                          const Options &o, const RunContext &ctx, RunLines lines) {
  std::vector<RunResult> results;
  for (int rep = 0; rep < o.repeats; ++rep) {
    if (o.repeats > 1 && lines != RunLines::kSteps) std::printf("repetition %d of %d\n", rep + 1, o.repeats);
    for (const Dataset &ds : datasets)
      for (const Config &c : configs) {
        if (!selected(c.name, o.only)) continue;
        const double t0 = now_s();
        results.push_back(run_config(c, ds, ctx));
        RunResult &r = results.back();
        r.repetition = rep;
        const double took = now_s() - t0;
        const std::string runs = std::to_string(r.frames.size()) + "/" + std::to_string(r.requested) + " shown";
        if (lines == RunLines::kSteps) {
          const std::string shown = r.available ? runs : "unavailable: " + r.reason;
          std::printf("  %-14s %-16s %s (%.1f s), %llu RTP packets lost\n", ds.name.c_str(), c.name.c_str(),
                      shown.c_str(), took, r.lost_packets);
        } else {
          char t[32];
          std::snprintf(t, sizeof t, " (%.1f s)", took);
          const std::string shown = r.available ? runs + t : "unavailable: " + r.reason;
          const std::string link_note = lines == RunLines::kNetns ? ", " + std::to_string(r.lost_packets) +
                                                                        " RTP packets lost; tc " + ctx.netns->qdisc()
                                                                  : "";
          std::printf("  %-14s %-22s %s%s\n", ds.name.c_str(), c.name.c_str(), shown.c_str(), link_note.c_str());
        }
        std::fflush(stdout);
      }
  }
  return results;
}

// The steps scenario (steps.h): its runs, the table, DIR/steps.json and the plot.
int run_steps(const Options &o, const Scale &sc, const std::vector<Dataset> &datasets, const RunContext &ctx,
              double t_start) {
  const std::vector<Config> configs = steps_configurations(o.step_requests);
  const std::vector<RunResult> results = run_configurations(configs, datasets, o, ctx, RunLines::kSteps);
  print_steps(stdout, results, o.step_requests);
  BenchInfo info;
  info.scale = &sc, info.link = "netns", info.controller = ctx.controller, info.seconds = now_s() - t_start;
  info.repeats = o.repeats, info.feedback = true;
  const std::string json_path = o.out + "/steps.json";
  {
    std::ofstream f(json_path);
    write_steps_json(f, info, results, o.step_requests);
    if (!f) {
      std::fprintf(stderr, "eval-bench: cannot write %s\n", json_path.c_str());
      return 1;
    }
  }
  std::printf("\ntotal %.1f s; JSON in %s\n", info.seconds, json_path.c_str());
  std::fflush(stdout);
  return draw_result_plots(json_path, o.out + "/steps.png", "steps") == PlotOutcome::failed ? 1 : 0;
}

}  // namespace

int main(int argc, char **argv) {
  // The netns link's children: an internal command line (netns_roles.h).
  if (argc > 1 && std::strcmp(argv[1], kNetnsRoleOption) == 0) return netns_role_main(argc, argv);
  Options o;
  if (const int rc = parse_options(argc, argv, o)) return rc;
  if (!balance::find_project_plugin("eval-bench")) return 1;
  Scale sc;
  if (!scale_named(o.scale, sc)) {
    std::fprintf(stderr, "eval-bench: no scale %s (%s)\n", o.scale.c_str(), scale_names().c_str());
    return 2;
  }
  if (!o.datasets.empty()) sc.datasets = o.datasets;
  // The steps scenario: one dataset unless others are asked for, and a reference
  // for every request of the five steps.
  if (o.steps) {
    if (o.datasets.empty()) sc.datasets.resize(1);
    sc.poses = 5 * o.step_requests;
  }
  if (!o.fractions.empty()) sc.frame_time_fractions = o.fractions;
  if (o.warm_up >= 0) sc.warm_up_requests = o.warm_up;
  if (!o.link.empty() && o.link != "shaper" && o.link != "netns" && o.link != "auto") {
    std::fprintf(stderr, "eval-bench: --link wants shaper, netns or auto\n");
    return 2;
  }
  std::vector<Dataset> datasets;
  for (const std::string &name : sc.datasets) {
    Dataset ds;
    std::string err;
    if (!resolve_dataset(name, sc, ds, err)) {
      std::fprintf(stderr, "eval-bench: %s\n", err.c_str());
      return 1;
    }
    datasets.push_back(std::move(ds));
  }
  // Before the runs, so that a long table does not end on an unwritable directory.
  if (!prepare_out_dir(o.out)) return 1;

  std::unique_ptr<NetnsLink> netns;
  std::string link_desc;
  if (!open_link(o, sc, netns, link_desc)) return 77;  // meson's "skipped"
  RunContext ctx;
  ctx.scale = &sc, ctx.netns = netns.get(), ctx.controller = has_controller();
  ctx.feedback = o.feedback || o.steps;
  ctx.client_load = o.client_load;
  if (o.client_load > 0 && !netns) {
    std::fprintf(stderr, "eval-bench: --client-load needs --link netns (the client is a process of its own there)\n");
    return 2;
  }
  if (o.client_load > 0 && client_load_cpu() < 0) {
    std::fprintf(stderr, "eval-bench: --client-load needs two CPUs or more\n");
    return 2;
  }
  if (netns) {
    char self[4096];
    const ssize_t n = readlink("/proc/self/exe", self, sizeof self - 1);
    if (n <= 0) {
      std::fprintf(stderr, "eval-bench: cannot find its own executable for the netns children\n");
      return 1;
    }
    ctx.self.assign(self, static_cast<size_t>(n));
  }

  const double t_start = now_s();
  const std::string load = o.client_load > 0 ? ", the client on CPU " + std::to_string(client_load_cpu()) + " beside " +
                                                   std::to_string(o.client_load) + " spinning processes"
                                             : "";
  std::printf("eval-bench: scale %s, %dx%d, link %s%s%s, controller %s, %d repetition%s\n", sc.name.c_str(), sc.width,
              sc.height, link_desc.c_str(), ctx.feedback ? " with RTCP / TWCC feedback" : "", load.c_str(),
              ctx.controller ? "available" : "NOT available", o.repeats,
              o.repeats == 1 ? "" : "s (medians of the per-repetition means)");
  if (!calibrate(o, sc, datasets)) return 1;
  if (o.steps) return run_steps(o, sc, datasets, ctx, t_start);

  std::vector<Config> configs = configurations(sc.frame_time_fractions, sc.ablations);
  if (o.feedback) configs = with_start_guesses(configs, o.start_guesses);
  const std::vector<RunResult> results =
      run_configurations(configs, datasets, o, ctx, netns ? RunLines::kNetns : RunLines::kInProcess);
  Fig1Info fig1;
  fig1.dataset = datasets.front().name;
  if ((o.only.empty() || selected("fig1", o.only)) && ctx.controller) fig1 = record_fig1_frame(datasets.front(), sc);
  const double elapsed = now_s() - t_start;

  const std::vector<Row> rows = build_rows(configs, results, o.repeats);
  print_table(stdout, rows, o.repeats);
  print_sweeps(stdout, rows);
  if (fig1.recorded) print_fig1(stdout, fig1.result, fig1.dataset);
  if (o.feedback) print_estimates(stdout, rows);

  BenchInfo info;
  info.scale = &sc, info.link = netns ? "netns" : "balanceshaper", info.controller = ctx.controller;
  info.seconds = elapsed, info.repeats = o.repeats, info.frame_time_fractions = sc.frame_time_fractions;
  info.feedback = o.feedback;
  info.client_load = o.client_load;
  if (o.feedback) info.start_guesses = o.start_guesses;
  const std::string json_path = o.out + "/results.json";
  {
    std::ofstream f(json_path);
    write_results_json(f, info, datasets, rows, fig1);
    if (!f) {
      std::fprintf(stderr, "eval-bench: cannot write %s\n", json_path.c_str());
      return 1;
    }
  }
  std::printf("\ntotal %.1f s; JSON in %s\n", elapsed, json_path.c_str());
  std::fflush(stdout);
  return draw_result_plots(json_path, o.out) == PlotOutcome::failed ? 1 : 0;
}
