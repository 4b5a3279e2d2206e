// SPDX-License-Identifier: LGPL-2.1-or-later
// What the runs observe in a pipeline: pad probes that note when a frame left
// volraysrc (its request and render time) and when it entered and left the link,
// balanceenc's per-frame message, and the client's appsink frames as images.
#pragma once

#include <gst/app/gstappsink.h>
#include <gst/gst.h>

#include <map>
#include <mutex>
#include <string>
#include <utility>

#include "tools/eval-bench/bench_types.h"

namespace balance::eval {

// Which request a shown frame answers, as volraynav tells it: its
// "volraynav-latency" message for the first frame that carries a request's
// echo (control/request_latency.h), by the frame's buffer time.  A frame
// without one is no answer (a repeat, a refinement of a still view, the
// source's own first frame, a late frame of an older request), however new
// its frame number or request id.  Only balancedec's frames carry the echo
// in their bitstream; the baselines' frames carry none across the kernel link
// (in one process GstVolrayMeta may pass through the encoder and decoder, not
// relied on), so the clients take a baseline's frame by a request id newer
// than the last shown (netns_roles.h).
struct Answers {
  std::mutex lock;
  std::map<GstClockTime, double> azimuth;  // buffer PTS at volraynav -> the answered request's azimuth
};

struct Probes {
  std::mutex lock;
  std::map<GstClockTime, std::pair<guint64, double>> src;  // running time -> request, render s
  std::map<GstClockTime, double> link_in, link_out;
  std::map<GstClockTime, size_t> link_bytes;
  std::map<guint64, EncInfo> quality;  // request -> balanceenc's message
  Answers answers;                     // volraynav's, in the one-process run
  guint64 last_request = G_MAXUINT64;  // of the last buffer let through
  guint last_iteration = 0;
};

// Records a volraynav-latency message in `a`; false for any other message.
bool record_answer(GstMessage *msg, Answers &a);
// Whether the frame of buffer time `pts` is volraynav's answer to the request
// for `azimuth` (degrees, compared modulo 360).
bool answers_request(Answers &a, GstClockTime pts, double azimuth);

// Encoders may round timestamps to their own time base (x264: 1 / frame rate), so
// frames are matched to the nearest recorded timestamp within a tolerance.
template <class Map>
typename Map::iterator nearest(Map &m, GstClockTime pts, GstClockTime tol) {
  auto hi = m.lower_bound(pts > tol ? pts - tol : 0);
  auto best = m.end();
  const auto dist = [pts](GstClockTime t) { return t > pts ? t - pts : pts - t; };
  for (; hi != m.end() && hi->first <= pts + tol; ++hi)
    if (best == m.end() || dist(hi->first) < dist(best->first)) best = hi;
  return best;
}

// Buffer time as running time (x264enc shifts timestamps by 1000 h and its
// segment with them), so that frames match across encoders.
GstClockTime running_time(GstPad *pad, GstClockTime pts);

// On volraysrc's src pad (data: Probes): records each new frame's request and
// render time, and drops the repeats of a finished frame, refined or not
// (every method sends one frame per request).
GstPadProbeReturn src_probe(GstPad *pad, GstPadProbeInfo *info, gpointer data);
// On the link's sink and src pad (data: Probes): when a frame entered / left it.
GstPadProbeReturn link_probe(GstPad *pad, GstPadProbeInfo *info, gpointer data);

// A balanceenc-frame message of a new (not repeated) frame: its request and what
// the encoder decided.  False for anything else.
bool parse_enc_message(GstMessage *msg, guint64 &req, EncInfo &info);
// Bus sync handler (data: Probes) that keeps balanceenc's messages by request
// and volraynav's answers.
GstBusSyncReply bus_sync(GstBus *bus, GstMessage *msg, gpointer data);

// The error messages on the pipeline's bus, joined ("" if none).
std::string bus_error(GstElement *pipe);

// The sample's frame as a packed RGBA image, and its running time if `pts`
// (its buffer time if `buffer_pts`).
bool sample_to_image(GstSample *s, Image &img, GstClockTime *pts, GstClockTime *buffer_pts = nullptr);
// The next frame from the client's appsink as an image, with its running time,
// its buffer time and when it was pulled; false once `deadline` (now_s) has passed.
bool pull_image(GstAppSink *app, double deadline, Image &img, GstClockTime &pts, GstClockTime &buffer_pts,
                double &pulled_at);

}  // namespace balance::eval
