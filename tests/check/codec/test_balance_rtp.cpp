// SPDX-License-Identifier: LGPL-2.1-or-later
// End to end over RTP/UDP on loopback: balanceenc ! rtpgstpay ! rtpbin (AVPF) ->
// udp -> netsim (2 % random loss, plus two forced losses so the path is always
// exercised) -> rtpbin -> rtpgstdepay ! balancedec.  The encoder makes key frames
// only on request (key-int-max=0), so every key frame after the first is the
// decoder's key-unit request travelling back as RTCP PLI.  Asserted: key frames
// were requested and sent, the client shows a frame within a few frames of
// every loss, and it still shows frames at the end (no stall).  Frame counts,
// not wall-clock speed, are checked; the live source only paces the run (3 s).
#include <gst/check/gstcheck.h>
#include <gst/video/video.h>

#include <algorithm>
#include <cstdio>
#include <map>
#include <mutex>
#include <vector>

#include "codec/frame_header.h"
#include "tests/check/codec/check_util.h"

using balance::test::bound_port;
using balance::test::by_name;
using balance::test::probe;
using balance::test::run_sender_and_receiver;

static const int kFrames = 150, kFps = 50;
#ifndef RTCP_MIN_INTERVAL
#define RTCP_MIN_INTERVAL (50 * GST_MSECOND)
#endif
// frames: 1.2 s at 50 fps.  Unloaded, a recovery takes 5-6 frames (loss -> PLI ->
// key frame; docs/design/codec.md).  Measured on the 2-core machine at load average
// 10-12 (ten runs, docs/dev/testing.md): largest gaps 19, 20, 31, 23, 25, 34,
// 31, 42, 35 and 22 frames, shown 82-119 of 150: the RTCP slots and the 40 ms
// jitterbuffer are wall-clock, so a loaded machine stretches every recovery.
// The earlier bound of 30 failed 4 of those 10 runs; 60 is the measured worst
// plus 40 %, and says "never stalls".  What does not depend on the clock is
// asserted exactly instead: every gap ends in a key frame (the recovery is the
// requested key frame, not luck), and no key frame after the first is sent
// unasked.
static const int kMaxGap = 60;

static const char *kRtpCaps =
    "application/x-rtp,media=(string)application,clock-rate=(int)90000,encoding-name=(string)X-GST,"
    "payload=(int)96,rtcp-fb-nack-pli=(boolean)true";

struct Stats {
  std::mutex lock;
  int keys_sent = 0, frames_sent = 0, key_requests_seen = 0;
  bool sender_done = false;                       // EOS left the encoder
  std::map<GstClockTime, guint32> number_of_pts;  // decoder input: pts -> frame number
  std::map<guint32, bool> key_of_number;          // decoder input: frame number -> key frame
  std::vector<guint32> shown;                     // frame numbers the decoder output
};

static GstPadProbeReturn on_encoded(GstPad *, GstPadProbeInfo *info, gpointer data) {
  auto *s = static_cast<Stats *>(data);
  GstBuffer *b = GST_PAD_PROBE_INFO_BUFFER(info);
  std::lock_guard<std::mutex> g(s->lock);
  ++s->frames_sent;
  if (!GST_BUFFER_FLAG_IS_SET(b, GST_BUFFER_FLAG_DELTA_UNIT)) ++s->keys_sent;
  return GST_PAD_PROBE_OK;
}

static GstPadProbeReturn on_encoder_eos(GstPad *, GstPadProbeInfo *info, gpointer data) {
  auto *s = static_cast<Stats *>(data);
  if (GST_EVENT_TYPE(GST_PAD_PROBE_INFO_EVENT(info)) == GST_EVENT_EOS) {
    std::lock_guard<std::mutex> g(s->lock);
    s->sender_done = true;
  }
  return GST_PAD_PROBE_OK;
}

static GstPadProbeReturn on_key_request(GstPad *, GstPadProbeInfo *info, gpointer data) {
  auto *s = static_cast<Stats *>(data);
  if (gst_video_event_is_force_key_unit(GST_PAD_PROBE_INFO_EVENT(info))) {
    std::lock_guard<std::mutex> g(s->lock);
    ++s->key_requests_seen;
  }
  return GST_PAD_PROBE_OK;
}

static GstPadProbeReturn on_decoder_input(GstPad *, GstPadProbeInfo *info, gpointer data) {
  auto *s = static_cast<Stats *>(data);
  GstBuffer *b = GST_PAD_PROBE_INFO_BUFFER(info);
  GstMapInfo m;
  if (gst_buffer_map(b, &m, GST_MAP_READ)) {
    if (m.size >= balance::kHeaderSize) {
      const guint32 n = GST_READ_UINT32_LE(m.data + 12);  // frame number (frame_header.h)
      const bool key = (m.data[16] & 1) != 0;             // flags bit 0: key frame
      std::lock_guard<std::mutex> g(s->lock);
      s->number_of_pts[GST_BUFFER_PTS(b)] = n;
      s->key_of_number[n] = key;
    }
    gst_buffer_unmap(b, &m);
  }
  return GST_PAD_PROBE_OK;
}

static GstPadProbeReturn on_decoder_output(GstPad *, GstPadProbeInfo *info, gpointer data) {
  auto *s = static_cast<Stats *>(data);
  std::lock_guard<std::mutex> g(s->lock);
  auto it = s->number_of_pts.find(GST_BUFFER_PTS(GST_PAD_PROBE_INFO_BUFFER(info)));
  if (it != s->number_of_pts.end()) s->shown.push_back(it->second);
  return GST_PAD_PROBE_OK;
}

// Forces the loss of one packet when the sender reaches frames 40 and 100.
static GstPadProbeReturn force_losses(GstPad *, GstPadProbeInfo *, gpointer data) {
  auto *netsim = static_cast<GstElement *>(data);
  static int frame = 0;
  if (++frame == 40 || frame == 100) g_object_set(netsim, "drop-packets", 1u, nullptr);
  return GST_PAD_PROBE_OK;
}

GST_START_TEST(test_rtp_loss_recovery) {
  Stats stats;
  gchar *rdesc = g_strdup_printf(
      "rtpbin name=rb rtp-profile=avpf latency=40 "
      "udpsrc name=rtp_src port=0 caps=\"%s\" ! netsim name=net drop-probability=0.02 ! rb.recv_rtp_sink_0 "
      "rb. ! rtpgstdepay ! balancedec name=dec ! fakesink sync=false "
      "udpsrc name=rtcp_src port=0 ! rb.recv_rtcp_sink_0 "
      "rb.send_rtcp_src_0 ! udpsink name=fb_sink host=127.0.0.1 port=9 sync=false async=false",
      kRtpCaps);
  GError *err = nullptr;
  GstElement *receiver = gst_parse_launch(rdesc, &err);
  fail_unless(receiver != nullptr, "%s", err ? err->message : "?");
  g_free(rdesc);
  fail_unless(gst_element_set_state(receiver, GST_STATE_PAUSED) != GST_STATE_CHANGE_FAILURE);
  // AVPF allows one early RTCP packet per regular interval; a second loss soon
  // after the first waits for the next regular report.  That interval follows
  // from the RTCP bandwidth (5 % of the session bandwidth, which rtpsession
  // takes as 64 kbit/s when nobody says: ~250 ms) and the minimum interval.
  // Stating the real session bandwidth and a short minimum keeps it short.
  GstElement *rb = by_name(receiver, "rb");
  GObject *session = nullptr;
  g_signal_emit_by_name(rb, "get-internal-session", 0u, &session);
  fail_unless(session != nullptr);
  g_object_set(session, "bandwidth", 5e6, "rtcp-min-interval", static_cast<guint64>(RTCP_MIN_INTERVAL), nullptr);
  g_object_unref(session);
  gst_object_unref(rb);
  const int rtp_port = bound_port(receiver, "rtp_src"), rtcp_port = bound_port(receiver, "rtcp_src");

  gchar *sdesc = g_strdup_printf(
      "rtpbin name=rb rtp-profile=avpf "
      "videotestsrc is-live=true pattern=ball num-buffers=%d "
      "! video/x-raw,format=RGBA,width=64,height=48,framerate=%d/1 "
      "! balanceenc name=enc quality=60 key-int-max=0 ! rtpgstpay name=pay pt=96 config-interval=1 mtu=400 "
      "! rb.send_rtp_sink_0 "
      "rb.send_rtp_src_0 ! udpsink host=127.0.0.1 port=%d "
      "rb.send_rtcp_src_0 ! udpsink host=127.0.0.1 port=%d sync=false async=false "
      "udpsrc name=fb_src port=0 ! rb.recv_rtcp_sink_0",
      kFrames, kFps, rtp_port, rtcp_port);
  GstElement *sender = gst_parse_launch(sdesc, &err);
  fail_unless(sender != nullptr, "%s", err ? err->message : "?");
  g_free(sdesc);
  fail_unless(gst_element_set_state(sender, GST_STATE_PAUSED) != GST_STATE_CHANGE_FAILURE);
  GstElement *fb_sink = by_name(receiver, "fb_sink");
  g_object_set(fb_sink, "port", bound_port(sender, "fb_src"), nullptr);
  gst_object_unref(fb_sink);

  probe(sender, "enc", "src", GST_PAD_PROBE_TYPE_BUFFER, on_encoded, &stats);
  probe(sender, "enc", "src", GST_PAD_PROBE_TYPE_EVENT_UPSTREAM, on_key_request, &stats);
  probe(sender, "enc", "src", GST_PAD_PROBE_TYPE_EVENT_DOWNSTREAM, on_encoder_eos, &stats);
  probe(receiver, "dec", "sink", GST_PAD_PROBE_TYPE_BUFFER, on_decoder_input, &stats);
  probe(receiver, "dec", "src", GST_PAD_PROBE_TYPE_BUFFER, on_decoder_output, &stats);
  GstElement *net = by_name(receiver, "net");
  probe(sender, "pay", "sink", GST_PAD_PROBE_TYPE_BUFFER, force_losses, net);

  fail_unless(gst_element_set_state(receiver, GST_STATE_PLAYING) != GST_STATE_CHANGE_FAILURE);
  fail_unless(gst_element_set_state(sender, GST_STATE_PLAYING) != GST_STATE_CHANGE_FAILURE);

  // The sender ends by itself (num-buffers); the bound only guards a hang.  Its
  // pipeline never posts EOS (the RTCP udpsrc is live), so the encoder's EOS
  // event marks the end; errors on either bus fail the test.
  run_sender_and_receiver(sender, receiver, [&] {
    std::lock_guard<std::mutex> g(stats.lock);
    return stats.sender_done;
  });

  gst_element_set_state(sender, GST_STATE_NULL);
  gst_element_set_state(receiver, GST_STATE_NULL);

  std::lock_guard<std::mutex> g(stats.lock);
  std::vector<guint32> shown = stats.shown;
  std::sort(shown.begin(), shown.end());
  int max_gap = 0;
  for (size_t i = 1; i < shown.size(); ++i) max_gap = std::max(max_gap, static_cast<int>(shown[i] - shown[i - 1]));
  std::printf(
      "sent %d frames (%d key), %d key requests reached the encoder; shown %zu, "
      "largest gap %d frames, last shown %u\n",
      stats.frames_sent, stats.keys_sent, stats.key_requests_seen, shown.size(), max_gap,
      shown.empty() ? 0u : shown.back());
  for (size_t i = 1; i < shown.size(); ++i)
    if (shown[i] - shown[i - 1] > 1) std::printf("  gap %u -> %u\n", shown[i - 1], shown[i]);
  std::fflush(stdout);
  fail_unless_equals_int(stats.frames_sent, kFrames);
  fail_unless(stats.key_requests_seen >= 1, "no key unit request reached the encoder");
  fail_unless(stats.keys_sent >= 2, "no key frame after the first");
  fail_unless(shown.size() >= static_cast<size_t>(kFrames) / 2, "only %zu frames shown", shown.size());
  fail_unless(max_gap <= kMaxGap, "the client went %d frames without a picture", max_gap);
  // A frame after a gap can only be decoded as a key frame (rtpgstpay loses
  // whole frames; a delta needs the frame before it).
  for (size_t i = 1; i < shown.size(); ++i)
    if (shown[i] - shown[i - 1] > 1)
      fail_unless(stats.key_of_number[shown[i]], "frame %u after the gap from %u is not a key frame", shown[i],
                  shown[i - 1]);
  // Key frames only on request (key-int-max=0): the first, plus at most one per request.
  fail_unless(stats.keys_sent <= stats.key_requests_seen + 1, "%d key frames for %d requests", stats.keys_sent,
              stats.key_requests_seen);
  fail_unless(!shown.empty() && static_cast<int>(shown.back()) >= kFrames - 1 - kMaxGap, "stalled at the end");
  gst_object_unref(net);
  gst_object_unref(sender);
  gst_object_unref(receiver);
}
GST_END_TEST;

static Suite *balance_rtp_suite(void) {
  Suite *s = suite_create("balance_rtp");
  TCase *tc = tcase_create("general");
  tcase_set_timeout(tc, 60);
  suite_add_tcase(s, tc);
  tcase_add_test(tc, test_rtp_loss_recovery);
  return s;
}

GST_CHECK_MAIN(balance_rtp);
