// SPDX-License-Identifier: LGPL-2.1-or-later
// See run.h.  The one preamble of every run; the links are in run_inprocess.cpp
// and run_netns.cpp.
#include "tools/eval-bench/run.h"

#include <gst/gst.h>

#include "tools/eval-bench/run_links.h"

namespace balance::eval {

bool has_controller() {
  GstElementFactory *f = gst_element_factory_find("balanceenc");
  if (!f) return false;
  GstElement *e = gst_element_factory_create(f, nullptr);
  gst_object_unref(f);
  if (!e) return false;
  bool ok = true;
  for (const char *p : {"latency", "iteration-time", "bandwidth", "sampling", "interrupt", "quality"})
    ok = ok && g_object_class_find_property(G_OBJECT_GET_CLASS(e), p) != nullptr;
  gst_object_unref(e);
  return ok;
}

RunResult run_config(const Config &cfg, const Dataset &ds, const RunContext &ctx) {
  RunResult res;
  res.config = cfg.name, res.dataset = ds.name, res.bandwidth = ds.bandwidths.at(cfg.bw);
  res.method = cfg.method, res.start_factor = cfg.start_factor;
  res.latency_target = ds.latency_s * cfg.latency_factor;
  if (cfg.needs_controller && !ctx.controller) {
    res.available = false;
    res.reason = "balanceenc has no controller properties (latency, iteration-time, bandwidth, sampling, interrupt)";
    return res;
  }
  if (ctx.netns)
    run_netns(cfg, ds, ctx, res);
  else if (!cfg.steps.empty() || ctx.feedback)
    res.available = false, res.reason = "feedback and steps need the netns link";
  else
    run_inprocess(cfg, ds, ctx, res);
  return res;
}

}  // namespace balance::eval
