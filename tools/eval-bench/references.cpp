// SPDX-License-Identifier: LGPL-2.1-or-later
// See references.h.
#include "tools/eval-bench/references.h"

#include <gst/app/gstappsink.h>
#include <gst/gst.h>

#include <algorithm>

#include "gst/gstvolraymeta.h"
#include "tools/eval-bench/frame_capture.h"
#include "tools/eval-bench/pipelines.h"

namespace balance::eval {

bool render_references(Dataset &ds, const Scale &sc, std::string &err) {
  GError *e = nullptr;
  GstElement *pipe = gst_parse_launch(reference_pipeline(ds, sc).c_str(), &e);
  if (!pipe) {
    err = e ? e->message : "parse error";
    if (e) g_error_free(e);
    return false;
  }
  GstElement *src = gst_bin_get_by_name(GST_BIN(pipe), "src");
  GstAppSink *sink = GST_APP_SINK(gst_bin_get_by_name(GST_BIN(pipe), "sink"));
  gst_element_set_state(pipe, GST_STATE_PLAYING);
  ds.refs.assign(sc.poses, Image{});
  std::vector<double> times;
  guint64 last = G_MAXUINT64;
  bool ok = true;
  for (int k = 0; k < sc.poses && ok; ++k) {
    if (k > 0) g_object_set(src, "azimuth", pose_azimuth(k), nullptr);
    for (;;) {
      GstSample *s = gst_app_sink_try_pull_sample(sink, 60 * GST_SECOND);
      if (!s) {
        err = "no reference frame: " + bus_error(pipe);
        ok = false;
        break;
      }
      GstVolrayMeta *m = gst_buffer_get_volray_meta(gst_sample_get_buffer(s));
      if (m && m->request_id != last && m->final) {
        last = m->request_id;
        sample_to_image(s, ds.refs[k], nullptr);
        times.push_back(m->total_render_time / 1e9);
        gst_sample_unref(s);
        break;
      }
      gst_sample_unref(s);
    }
  }
  gst_element_set_state(pipe, GST_STATE_NULL);
  gst_object_unref(sink);
  gst_object_unref(src);
  gst_object_unref(pipe);
  if (!ok) return false;
  std::sort(times.begin(), times.end());
  ds.measured_full_s = times[times.size() / 2];
  return true;
}

}  // namespace balance::eval
