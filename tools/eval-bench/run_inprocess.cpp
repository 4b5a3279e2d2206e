// SPDX-License-Identifier: LGPL-2.1-or-later
// A configuration in this process: server ! balanceshaper ! client, one
// pipeline; pad probes give each shown frame's request, render time, and time
// on the link (see run_links.h).  The user asks through volraynav over
// loopback (pipelines.h), as the netns client does.
#include <gst/app/gstappsink.h>
#include <gst/gst.h>

#include <cmath>

#include "tools/eval-bench/frame_capture.h"
#include "tools/eval-bench/pipelines.h"
#include "tools/eval-bench/play_user.h"
#include "tools/eval-bench/run_links.h"
#include "tools/eval-bench/scoring.h"

namespace balance::eval {

void run_inprocess(const Config &cfg, const Dataset &ds, const RunContext &ctx, RunResult &res) {
  const double T = res.latency_target;
  res.rates.push_back({now_s(), res.bandwidth, 0});
  const int port = free_loopback_port();
  if (port == 0) {
    res.available = false, res.reason = "no free loopback UDP port";
    return;
  }
  const PipelineParts pp = pipeline_parts(cfg, ds, *ctx.scale, T, res.bandwidth, loopback_request_properties(port));
  GError *e = nullptr;
  GstElement *pipe = gst_parse_launch(inprocess_pipeline(pp, res.bandwidth, port).c_str(), &e);
  if (!pipe) {
    res.available = false;
    res.reason = std::string("pipeline: ") + (e ? e->message : "parse error");
    if (e) g_error_free(e);
    return;
  }
  Probes probes;
  GstElement *src = gst_bin_get_by_name(GST_BIN(pipe), "src");
  GstElement *lnk = gst_bin_get_by_name(GST_BIN(pipe), "link");
  GstElement *nav = gst_bin_get_by_name(GST_BIN(pipe), "nav");
  GstAppSink *app = GST_APP_SINK(gst_bin_get_by_name(GST_BIN(pipe), "sink"));
  GstPad *sp = gst_element_get_static_pad(src, "src");
  gst_pad_add_probe(sp, GST_PAD_PROBE_TYPE_BUFFER, src_probe, &probes, nullptr);
  gst_object_unref(sp);
  for (const char *pn : {"sink", "src"}) {
    GstPad *p = gst_element_get_static_pad(lnk, pn);
    gst_pad_add_probe(p, GST_PAD_PROBE_TYPE_BUFFER, link_probe, &probes, nullptr);
    gst_object_unref(p);
  }
  GstBus *bus = gst_element_get_bus(pipe);
  gst_bus_set_sync_handler(bus, bus_sync, &probes, nullptr);
  gst_element_set_state(pipe, GST_STATE_PLAYING);

  guint64 last_shown = G_MAXUINT64;
  // The azimuth of the request awaited (NaN: the source's first frame, which
  // answers none).  balancedec's frames are its answer only when volraynav
  // says so by their echo (frame_capture.h, Answers); the baselines' by a
  // request id newer than the last shown.
  double wanted = NAN;
  auto await_frame = [&](double deadline, Image &img, FrameRecord &rec, double &shown_at) -> bool {
    GstClockTime pts, buffer_pts;
    for (double t; pull_image(app, deadline, img, pts, buffer_pts, t);) {
      if (pp.balance && !std::isnan(wanted) && !answers_request(probes.answers, buffer_pts, wanted)) continue;
      std::lock_guard<std::mutex> g(probes.lock);
      const GstClockTime tol = static_cast<GstClockTime>(T * GST_SECOND / 8);
      auto it = nearest(probes.src, pts, tol);
      if (it == probes.src.end() || (last_shown != G_MAXUINT64 && it->second.first <= last_shown)) continue;
      last_shown = it->second.first;
      rec.render = it->second.second;
      auto li = nearest(probes.link_in, pts, tol);
      auto lo = nearest(probes.link_out, pts, tol);
      auto lb = nearest(probes.link_bytes, pts, tol);
      if (li != probes.link_in.end() && lo != probes.link_out.end()) rec.transfer = lo->second - li->second;
      rec.bytes = lb != probes.link_bytes.end() ? lb->second : 0;
      rec.request = last_shown;  // its encoder message is matched after the run
      shown_at = t;
      return true;
    }
    return false;
  };
  const bool warm = play_user(
      ctx.scale->poses, ctx.scale->warm_up_requests, T, res, await_frame,
      [&](int k) {
        wanted = pose_azimuth(k);
        g_object_set(nav, "azimuth", wanted, nullptr);
      },
      [&](int k, const Image &img, FrameRecord &rec) {
        score(rec, img, ds.refs[k]);
        rec.pose = k;
        res.frames.push_back(rec);
      });
  if (!warm) {
    res.available = false;
    res.reason = "no frame shown: " + bus_error(pipe);
  } else if (res.frames.empty()) {
    res.available = false;
    res.reason = "no frame shown after the warm-up: " + bus_error(pipe);
  }
  gst_element_set_state(pipe, GST_STATE_NULL);
  {
    // balanceenc posts its message after pushing the frame, so it may come after
    // the frame was shown: matched by request now that the pipeline stopped.
    std::lock_guard<std::mutex> g(probes.lock);
    for (FrameRecord &rec : res.frames) {
      auto q = probes.quality.find(rec.request);
      if (q != probes.quality.end()) rec.enc = q->second, rec.quality = q->second.quality;
    }
  }
  gst_bus_set_sync_handler(bus, nullptr, nullptr, nullptr);
  gst_object_unref(bus);
  gst_object_unref(app);
  gst_object_unref(lnk);
  gst_object_unref(nav);
  gst_object_unref(src);
  gst_object_unref(pipe);
}

}  // namespace balance::eval
