// SPDX-License-Identifier: LGPL-2.1-or-later
// Retransmission end to end over RTP/UDP on loopback, receiver built by
// tools/rtp-client's ReceiverPipeline (rtprtxreceive as rtpbin's aux receiver):
//
//   balanceenc ! rtpgstpay ! rtprtxsend ! rtpbin (AVPF)  -> udp ->
//   [loss probe] rtpbin + rtprtxreceive -> rtpgstdepay ! balancedec
//
// The loss is deterministic: every kDropEvery-th original packet (payload type
// 96) is dropped in front of the receiving rtpbin, retransmissions (97) never.
// The same run is made with retransmission off and on.  Asserted: with it on,
// rtprtxreceive saw requests, received retransmissions and restored them to
// the original stream, more frames were shown and fewer key frames requested
// than with it off.  Counts, not times; the jitterbuffer latency (250 ms) is
// far above the loopback round trip so a loaded machine does not turn repairs
// into losses.
#include <gst/check/gstcheck.h>
#include <gst/rtp/rtp.h>
#include <gst/video/video.h>

#include <atomic>
#include <cstdio>

#include "tests/check/codec/check_util.h"
#include "tools/rtp-client/receiver_pipeline.h"

using balance::test::bound_port;
using balance::test::probe;

static const int kFrames = 150, kFps = 50;
static const guint kLatencyMs = 250;
static const int kDropEvery = 15, kFirstDrop = 20;  // original packets
static const char *kRtpCaps =
    "application/x-rtp,media=(string)application,clock-rate=(int)90000,encoding-name=(string)X-GST,"
    "payload=(int)96,rtcp-fb-nack=(boolean)true,rtcp-fb-nack-pli=(boolean)true";

struct Run {
  std::atomic<int> frames_sent{0}, key_requests{0}, originals{0}, dropped{0}, rtx_seen{0};
  std::atomic<bool> sender_done{false};
  guint shown = 0;
  balance::RtxStats rtx;
};

static GstPadProbeReturn on_encoded(GstPad *, GstPadProbeInfo *, gpointer data) {
  ++static_cast<Run *>(data)->frames_sent;
  return GST_PAD_PROBE_OK;
}

static GstPadProbeReturn on_encoder_event(GstPad *, GstPadProbeInfo *info, gpointer data) {
  auto *run = static_cast<Run *>(data);
  GstEvent *e = GST_PAD_PROBE_INFO_EVENT(info);
  if (GST_EVENT_TYPE(e) == GST_EVENT_EOS) run->sender_done = true;
  if (gst_video_event_is_force_key_unit(e)) ++run->key_requests;
  return GST_PAD_PROBE_OK;
}

// The lossy link: drops original packets kFirstDrop, kFirstDrop + kDropEvery, ...
static GstPadProbeReturn lossy_link(GstPad *, GstPadProbeInfo *info, gpointer data) {
  auto *run = static_cast<Run *>(data);
  GstRTPBuffer rtp = GST_RTP_BUFFER_INIT;
  if (!gst_rtp_buffer_map(GST_PAD_PROBE_INFO_BUFFER(info), GST_MAP_READ, &rtp)) return GST_PAD_PROBE_OK;
  const guint8 pt = gst_rtp_buffer_get_payload_type(&rtp);
  gst_rtp_buffer_unmap(&rtp);
  if (pt == 97) {
    ++run->rtx_seen;
    return GST_PAD_PROBE_OK;
  }
  const int n = run->originals++;
  if (n >= kFirstDrop && (n - kFirstDrop) % kDropEvery == 0) {
    ++run->dropped;
    return GST_PAD_PROBE_DROP;
  }
  return GST_PAD_PROBE_OK;
}

static void fail_on_error(GstElement *pipeline, GstClockTime wait) {
  GstBus *bus = gst_element_get_bus(pipeline);
  GstMessage *msg = gst_bus_timed_pop_filtered(bus, wait, GST_MESSAGE_ERROR);
  gst_object_unref(bus);
  if (msg) {
    GError *e = nullptr;
    gst_message_parse_error(msg, &e, nullptr);
    fail("pipeline error from %s: %s", GST_OBJECT_NAME(GST_MESSAGE_SRC(msg)), e->message);
  }
}

static void run_once(bool rtx, Run *run) {
  balance::ReceiverConfig config;
  config.rtp_port = 0;
  config.rtcp_port = 0;
  config.feedback_port = 9;  // set below, once the sender's port is bound
  config.rtp_caps = kRtpCaps;
  config.rtx = rtx;
  config.latency_ms = kLatencyMs;
  config.sink = "fakesink sync=false";
  balance::ReceiverPipeline receiver(config);
  GstElement *rpipe = receiver.pipeline();
  fail_unless(gst_element_set_state(rpipe, GST_STATE_PAUSED) != GST_STATE_CHANGE_FAILURE);
  probe(rpipe, "rtp_src", "src", GST_PAD_PROBE_TYPE_BUFFER, lossy_link, run);

  // A small, finite server with retransmission, rtprtxsend in front of rtpbin
  // (pipelines/server-udp.sh has it as rtpbin's aux sender, tools/rtp-server).
  gchar *sdesc = g_strdup_printf(
      "rtpbin name=rb rtp-profile=avpf "
      "videotestsrc is-live=true pattern=ball num-buffers=%d "
      "! video/x-raw,format=RGBA,width=64,height=48,framerate=%d/1 "
      "! balanceenc name=enc quality=60 key-int-max=0 ! rtpgstpay pt=96 config-interval=1 mtu=400 "
      "! rtprtxsend payload-type-map=\"application/x-rtp-pt-map,96=(uint)97\" max-size-time=1000 "
      "! rb.send_rtp_sink_0 "
      "rb.send_rtp_src_0 ! udpsink host=127.0.0.1 port=%d "
      "rb.send_rtcp_src_0 ! udpsink host=127.0.0.1 port=%d sync=false async=false "
      "udpsrc name=fb_src port=0 ! rb.recv_rtcp_sink_0",
      kFrames, kFps, receiver.bound_port("rtp_src"), receiver.bound_port("rtcp_src"));
  GError *err = nullptr;
  GstElement *sender = gst_parse_launch(sdesc, &err);
  g_free(sdesc);
  fail_unless(sender != nullptr, "%s", err ? err->message : "?");
  fail_unless(gst_element_set_state(sender, GST_STATE_PAUSED) != GST_STATE_CHANGE_FAILURE);
  receiver.set_feedback_port(bound_port(sender, "fb_src"));
  probe(sender, "enc", "src", GST_PAD_PROBE_TYPE_BUFFER, on_encoded, run);
  probe(sender, "enc", "src", GST_PAD_PROBE_TYPE_EVENT_BOTH, on_encoder_event, run);

  fail_unless(gst_element_set_state(rpipe, GST_STATE_PLAYING) != GST_STATE_CHANGE_FAILURE);
  fail_unless(gst_element_set_state(sender, GST_STATE_PLAYING) != GST_STATE_CHANGE_FAILURE);
  // The sender ends by itself (num-buffers, 3 s); the bound only guards a hang.
  for (int i = 0; i < 300 && !run->sender_done; ++i) {
    fail_on_error(sender, 25 * GST_MSECOND);
    fail_on_error(rpipe, 25 * GST_MSECOND);
  }
  fail_unless(run->sender_done, "sender did not finish");
  // The jitterbuffer still holds the last kLatencyMs of the stream.
  fail_on_error(rpipe, (kLatencyMs + 500) * GST_MSECOND);
  receiver.stop();
  gst_element_set_state(sender, GST_STATE_NULL);
  gst_object_unref(sender);
  run->shown = receiver.frames_decoded();
  run->rtx = receiver.rtx_stats();
  std::printf(
      "rtx %-3s: sent %d frames, %d original packets, %d dropped, %d retransmissions arrived; "
      "rtprtxreceive: %u requests, %u packets, %u associated; %d key requests; shown %u\n",
      rtx ? "on" : "off", run->frames_sent.load(), run->originals.load(), run->dropped.load(), run->rtx_seen.load(),
      run->rtx.requests, run->rtx.packets, run->rtx.associated, run->key_requests.load(), run->shown);
  std::fflush(stdout);
  fail_unless_equals_int(run->frames_sent.load(), kFrames);
  fail_unless(run->dropped.load() >= 5, "the lossy link dropped only %d packets", run->dropped.load());
}

GST_START_TEST(test_rtx_repairs_loss) {
  Run off, on;
  run_once(false, &off);
  run_once(true, &on);

  fail_unless_equals_int(off.rtx_seen.load(), 0);  // no NACK went out
  fail_unless(on.rtx.requests > 0, "rtprtxreceive saw no retransmission request");
  fail_unless(on.rtx.packets > 0, "no retransmission reached rtprtxreceive");
  fail_unless(on.rtx.associated > 0, "rtprtxreceive associated no retransmission");
  // Drops repaired: each is requested and answered (a request is repeated
  // when its answer is slow).  Measured at load average 10-11 (six runs): 9 to
  // 45 retransmissions associated for 10 drops each (a request the
  // jitterbuffer gives up on before it leaves is not sent).  Bound 70 % of the
  // drops (was half).
  fail_unless(static_cast<int>(on.rtx.associated) * 10 >= on.dropped.load() * 7, "only %u retransmissions for %d drops",
              on.rtx.associated, on.dropped.load());
  // docs/design/codec.md: unloaded, retransmission shows 150 of 150 frames without a
  // key request, against 69-81 without it.  At load average 10-11 (five runs)
  // it showed 130, 90, 84, 112, 119 (without: 50, 46, 67, 77, 72): a repair after the
  // 250 ms jitterbuffer wait is a loss again.  Asserted: more frames than
  // without in every run, and at least half of them (measured worst 84).
  fail_unless(on.shown > off.shown, "retransmission showed %u frames, without %u", on.shown, off.shown);
  fail_unless(on.shown >= static_cast<guint>(kFrames) / 2, "retransmission showed only %u of %d frames", on.shown,
              kFrames);
  fail_unless(on.key_requests.load() < off.key_requests.load(), "key requests with retransmission %d, without %d",
              on.key_requests.load(), off.key_requests.load());
}
GST_END_TEST;

static Suite *balance_rtx_suite(void) {
  Suite *s = suite_create("balance_rtx");
  TCase *tc = tcase_create("general");
  tcase_set_timeout(tc, 60);
  suite_add_tcase(s, tc);
  tcase_add_test(tc, test_rtx_repairs_loss);
  return s;
}

GST_CHECK_MAIN(balance_rtx);
