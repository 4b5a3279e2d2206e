// SPDX-License-Identifier: LGPL-2.1-or-later
// rtpbalancepay / rtpbalancedepay: packets fit the MTU and rebuild the frame
// byte for byte; a dropped packet (a whole slice, a fragment, the marker packet)
// costs only its slice, and balancedec shows the frame with the old pixels
// there, flags it corrupted and requests a key unit; malformed packets are
// dropped.  End to end in one process with a seeded 2 % packet loss: frames
// shown with rtpbalancepay against rtpgstpay, and the bytes each adds per frame;
// and over rtpbin on loopback, where balancedec's key-unit requests travel as
// RTCP PLI.
#include <gst/check/gstcheck.h>
#include <gst/check/gstharness.h>
#include <gst/rtp/gstrtpbuffer.h>
#include <gst/video/video.h>

#include <cstdio>
#include <algorithm>
#include <cstring>
#include <mutex>
#include <random>
#include <vector>

#include "codec/decoder.h"
#include "codec/encoder.h"
#include "codec/frame_header.h"
#include "codec/rtp_format.h"
#include "tests/check/codec/check_util.h"

using namespace balance::test;

static const int W = 160, H = 120;  // 20 x 15 blocks
static const GstClockTime DUR = GST_SECOND / 30;
#define BALANCE_CAPS "video/x-balance,width=160,height=120,framerate=30/1,stream-version=4"
#define RTP_CAPS "application/x-rtp,media=video,clock-rate=90000,encoding-name=X-BALANCE,payload=96"

// Frames from the codec library: a key frame, then moving deltas, `rows` block
// rows per slice.
static std::vector<std::vector<uint8_t>> encode(int n, int rows) {
  balance::Encoder enc(W, H);
  enc.set_slice_rows(rows);
  std::vector<std::vector<uint8_t>> out;
  for (int i = 0; i < n; ++i) {
    const auto img = smooth_frame(W, H, 3 * i);
    out.emplace_back();
    enc.encode(img.data(), W * 4, nullptr, 0.2f, i == 0, out.back());
  }
  return out;
}

static GstBuffer *frame_buffer(const std::vector<uint8_t> &bytes, int i) {
  GstBuffer *b = gst_buffer_new_memdup(bytes.data(), bytes.size());
  GST_BUFFER_PTS(b) = i * DUR;
  GST_BUFFER_DURATION(b) = DUR;
  if (i > 0) GST_BUFFER_FLAG_SET(b, GST_BUFFER_FLAG_DELTA_UNIT);
  return b;
}

// Pays one frame; returns its packets.
static std::vector<GstBuffer *> pay(GstHarness *p, const std::vector<uint8_t> &bytes, int i) {
  fail_unless_equals_int(gst_harness_push(p, frame_buffer(bytes, i)), GST_FLOW_OK);
  std::vector<GstBuffer *> packets;
  while (GstBuffer *b = gst_harness_try_pull(p)) packets.push_back(b);
  fail_unless(!packets.empty());
  return packets;
}

static GstHarness *new_pay(guint mtu) {
  GstHarness *p = gst_harness_new("rtpbalancepay");
  g_object_set(p->element, "mtu", mtu, nullptr);
  gst_harness_set_src_caps_str(p, BALANCE_CAPS);
  return p;
}

static GstHarness *new_depay() {
  GstHarness *d = gst_harness_new("rtpbalancedepay");
  gst_harness_set_src_caps_str(d, RTP_CAPS);
  return d;
}

// Chunks (first row, whole slice?) of a packet (codec/rtp_format.h).
static std::vector<std::pair<int, bool>> chunks(GstBuffer *packet) {
  GstRTPBuffer rtp = GST_RTP_BUFFER_INIT;
  fail_unless(gst_rtp_buffer_map(packet, GST_MAP_READ, &rtp));
  const guint8 *p = static_cast<const guint8 *>(gst_rtp_buffer_get_payload(&rtp));
  const guint len = gst_rtp_buffer_get_payload_len(&rtp);
  std::vector<std::pair<int, bool>> out;
  guint at = balance::kPacketHeaderSize;
  while (at < len) {
    const int first = GST_READ_UINT16_BE(p + at);
    const guint32 packed = GST_READ_UINT32_BE(p + at + 8), offset = GST_READ_UINT32_BE(p + at + 12);
    const guint n = std::min<guint>(packed - offset, len - at - balance::kChunkHeaderSize);
    out.emplace_back(first, offset == 0 && n == packed);
    at += balance::kChunkHeaderSize + n;
  }
  gst_rtp_buffer_unmap(&rtp);
  return out;
}

static bool marker(GstBuffer *packet) {
  GstRTPBuffer rtp = GST_RTP_BUFFER_INIT;
  fail_unless(gst_rtp_buffer_map(packet, GST_MAP_READ, &rtp));
  const bool m = gst_rtp_buffer_get_marker(&rtp);
  gst_rtp_buffer_unmap(&rtp);
  return m;
}

// Pushes packets (all but index `skip`; -1: none skipped) into the depayloader.
static void push_packets(GstHarness *d, std::vector<GstBuffer *> &packets, int skip = -1) {
  for (size_t i = 0; i < packets.size(); ++i) {
    if (static_cast<int>(i) == skip)
      gst_buffer_unref(packets[i]);
    else
      fail_unless_equals_int(gst_harness_push(d, packets[i]), GST_FLOW_OK);
  }
  packets.clear();
}

GST_START_TEST(test_packets_fit_mtu_and_rebuild_the_frame) {
  const auto frames = encode(2, 1);  // 15 slices of one block row
  for (guint mtu : {1400u, 300u}) {  // whole slices several to a packet; fragments
    GstHarness *p = new_pay(mtu), *d = new_depay();
    for (int i = 0; i < 2; ++i) {
      auto packets = pay(p, frames[i], i);
      for (size_t k = 0; k < packets.size(); ++k) {
        fail_unless(gst_buffer_get_size(packets[k]) <= mtu, "packet of %zu bytes, mtu %u",
                    gst_buffer_get_size(packets[k]), mtu);
        fail_unless_equals_int(marker(packets[k]), k + 1 == packets.size());
        const auto c = chunks(packets[k]);
        for (const auto &chunk : c) fail_unless(chunk.second || c.size() == 1);  // fragments travel alone
      }
      if (mtu == 300u && i == 0) fail_unless(packets.size() > 15u);  // the key frame's slices were split
      push_packets(d, packets);
      GstBuffer *out = gst_harness_pull(d);
      fail_unless(buffer_bytes(out) == frames[i], "frame %d not rebuilt byte for byte (mtu %u)", i, mtu);
      fail_unless_equals_uint64(GST_BUFFER_PTS(out), i * DUR);
      fail_unless_equals_int(GST_BUFFER_FLAG_IS_SET(out, GST_BUFFER_FLAG_DELTA_UNIT), i > 0);
      gst_buffer_unref(out);
    }
    GstCaps *rtp_caps = gst_pad_get_current_caps(p->sinkpad);
    GstStructure *s = gst_caps_get_structure(rtp_caps, 0);
    fail_unless_equals_string(gst_structure_get_string(s, "encoding-name"), "X-BALANCE");
    fail_unless_equals_string(gst_structure_get_string(s, "media"), "video");
    gst_caps_unref(rtp_caps);
    GstCaps *caps = gst_pad_get_current_caps(d->sinkpad);
    s = gst_caps_get_structure(caps, 0);
    gint v = 0;
    fail_unless(gst_structure_get_int(s, "width", &v) && v == W);
    fail_unless(gst_structure_get_int(s, "stream-version", &v) && v == balance::kStreamVersion);
    gst_caps_unref(caps);
    gst_harness_teardown(p);
    gst_harness_teardown(d);
  }
}
GST_END_TEST;

// Decodes frames with the codec library (the reference pictures).
static std::vector<std::vector<uint8_t>> decode_all(const std::vector<std::vector<uint8_t>> &frames) {
  balance::Decoder dec;
  std::vector<std::vector<uint8_t>> out;
  for (const auto &f : frames) {
    out.emplace_back(static_cast<size_t>(W) * H * 4);
    dec.decode(f.data(), f.size(), out.back().data(), W * 4);
  }
  return out;
}

// The independent reference: each frame's content encoded on its own as a key
// frame (a fresh encoder and decoder each), as encode() would have it.
static std::vector<std::vector<uint8_t>> key_only_pictures(int n, int rows) {
  std::vector<std::vector<uint8_t>> out;
  for (int i = 0; i < n; ++i) {
    balance::Encoder enc(W, H);
    enc.set_slice_rows(rows);
    balance::Decoder dec;
    const auto img = smooth_frame(W, H, 3 * i);
    std::vector<uint8_t> bits;
    enc.encode(img.data(), W * 4, nullptr, 0.2f, true, bits);
    out.emplace_back(static_cast<size_t>(W) * H * 4);
    dec.decode(bits.data(), bits.size(), out.back().data(), W * 4);
  }
  return out;
}

static bool rows_equal(const std::vector<uint8_t> &a, const std::vector<uint8_t> &b, int y0, int y1) {
  const size_t row = static_cast<size_t>(W) * 4;
  return memcmp(a.data() + y0 * row, b.data() + y0 * row, (y1 - y0) * row) == 0;
}

static int key_requests(GstHarness *h) {
  int n = 0;
  while (GstEvent *e = gst_harness_try_pull_upstream_event(h)) {
    if (gst_video_event_is_force_key_unit(e)) ++n;
    gst_event_unref(e);
  }
  return n;
}

// Frame 1 (a delta) loses the packet in the middle of its packets: the slices
// it carried are missing in the depayloader's frame and only there does
// balancedec show frame 0's pixels, in frame 1 and (residuals on lost blocks)
// in frame 2.
// With the TWCC header extension negotiated downstream (extmap-1, as
// balanceenc's bandwidth estimate needs it), every packet carries the
// transport-wide sequence number and still fits the MTU: the extension's
// 8 bytes are left free by the payloader, which GstRTPBasePayload fills after it.
GST_START_TEST(test_twcc_extension_fits_the_mtu) {
  const auto frames = encode(2, 1);
  for (guint mtu : {548u, 300u}) {
    // Downstream's caps first: the payloader negotiates with the first frame's caps.
    GstHarness *p = gst_harness_new("rtpbalancepay"), *d = new_depay();
    g_object_set(p->element, "mtu", mtu, nullptr);
    gst_harness_set_sink_caps_str(p,
                                  "application/x-rtp, extmap-1=(string)"
                                  "\"http://www.ietf.org/id/draft-holmer-rmcat-transport-wide-cc-extensions-01\"");
    gst_harness_set_src_caps_str(p, BALANCE_CAPS);
    for (int i = 0; i < 2; ++i) {
      auto packets = pay(p, frames[i], i);
      for (GstBuffer *b : packets) {
        fail_unless(gst_buffer_get_size(b) <= mtu, "packet of %zu bytes, mtu %u", gst_buffer_get_size(b), mtu);
        GstRTPBuffer rtp = GST_RTP_BUFFER_INIT;
        fail_unless(gst_rtp_buffer_map(b, GST_MAP_READ, &rtp));
        gpointer data = nullptr;
        guint size = 0;
        fail_unless(gst_rtp_buffer_get_extension_onebyte_header(&rtp, 1, 0, &data, &size),
                    "a packet without the TWCC extension (mtu %u)", mtu);
        fail_unless_equals_int(size, 2);
        gst_rtp_buffer_unmap(&rtp);
      }
      push_packets(d, packets);
      GstBuffer *out = gst_harness_pull(d);
      fail_unless(buffer_bytes(out) == frames[i], "frame %d not rebuilt byte for byte (mtu %u)", i, mtu);
      gst_buffer_unref(out);
    }
    gst_harness_teardown(p);
    gst_harness_teardown(d);
  }
}
GST_END_TEST;

static void dropped_packet_case(guint mtu, int rows, bool fragment) {
  const auto frames = encode(3, rows);
  // The pictures to expect come from key-only encodes of the same content, not
  // from decoding the same stream: the decoder's residual path is under test.
  const auto ref = key_only_pictures(3, rows);
  const auto chain = decode_all(frames);
  for (int i = 0; i < 3; ++i) fail_unless(chain[i] == ref[i], "frame %d: the delta chain differs from key-only", i);
  GstHarness *p = new_pay(mtu), *d = new_depay(), *dec = gst_harness_new("balancedec");
  gst_harness_set_src_caps_str(dec, BALANCE_CAPS);
  std::vector<std::vector<uint8_t>> shown;
  std::vector<int> lost_rows;
  balance::FrameHeader lossy;
  for (int i = 0; i < 3; ++i) {
    auto packets = pay(p, frames[i], i);
    int skip = -1;
    if (i == 1) {
      skip = static_cast<int>(packets.size() / 2);
      for (const auto &c : chunks(packets[skip])) lost_rows.push_back(c.first);
      if (fragment) {  // a fragment: a neighbour carries the same slice
        const auto n = chunks(packets[skip + 1]), m = chunks(packets[skip - 1]);
        fail_unless(!chunks(packets[skip])[0].second);
        fail_unless(n[0].first == lost_rows[0] || m.back().first == lost_rows[0]);
      }
    }
    push_packets(d, packets, skip);
    GstBuffer *f = gst_harness_pull(d);
    const auto bytes = buffer_bytes(f);
    const balance::FrameHeader h = balance::parse_header(bytes.data(), bytes.size());
    fail_unless_equals_int(h.frame_number, i);
    fail_unless_equals_int(h.missing_slices(), i == 1 ? lost_rows.size() : 0);
    if (i == 1) {
      lossy = h;
      for (const auto &s : h.slices)
        fail_unless_equals_int(s.missing(),
                               std::find(lost_rows.begin(), lost_rows.end(), s.first_row) != lost_rows.end());
    }
    fail_unless_equals_int(gst_harness_push(dec, f), GST_FLOW_OK);
    GstBuffer *out = gst_harness_pull(dec);
    fail_unless(out != nullptr, "balancedec did not output frame %d", i);
    fail_unless_equals_int(GST_BUFFER_FLAG_IS_SET(out, GST_BUFFER_FLAG_CORRUPTED), i >= 1);
    shown.push_back(rgba_pixels(out, W, H));
    gst_buffer_unref(out);
    // A key unit is requested at the first frame with lost blocks; frame 2,
    // still invalid 33 ms later, is inside the rate limit.
    fail_unless_equals_int(key_requests(dec), i == 1 ? 1 : 0);
  }
  fail_unless(shown[0] == ref[0]);
  for (int i = 1; i < 3; ++i)
    for (const auto &s : lossy.slices) {
      const int y0 = s.first_row * 8, y1 = std::min(H, (s.first_row + s.rows) * 8);
      fail_unless(rows_equal(shown[i], s.missing() ? ref[0] : ref[i], y0, y1), "frame %d, slice at row %d (%s)", i,
                  s.first_row, s.missing() ? "lost" : "received");
    }
  gst_harness_teardown(p);
  gst_harness_teardown(d);
  gst_harness_teardown(dec);
}

GST_START_TEST(test_dropped_slice_packet) { dropped_packet_case(200, 1, false); }
GST_END_TEST;

GST_START_TEST(test_dropped_fragment) { dropped_packet_case(120, 3, true); }
GST_END_TEST;

// Without its marker packet, a frame goes out when the next frame's first
// packet arrives (or at EOS), its last slice missing.
// Without its marker packet, a frame goes out when the next frame's first
// packet arrives (or at EOS), its last slice missing.  The marker packet,
// arriving late after all, is dropped.
GST_START_TEST(test_lost_marker_packet) {
  const auto frames = encode(3, 1);
  GstHarness *p = new_pay(200), *d = new_depay();
  auto packets = pay(p, frames[0], 0);
  GstBuffer *late_marker = packets.back();
  packets.pop_back();
  push_packets(d, packets);
  fail_unless(gst_harness_try_pull(d) == nullptr);  // still waiting for the marker
  packets = pay(p, frames[1], 1);
  fail_unless_equals_int(gst_harness_push(d, packets[0]), GST_FLOW_OK);
  GstBuffer *f0 = gst_harness_pull(d);
  auto bytes = buffer_bytes(f0);
  balance::FrameHeader h = balance::parse_header(bytes.data(), bytes.size());
  fail_unless_equals_int(h.frame_number, 0);
  fail_unless_equals_int(h.missing_slices(), 1);
  fail_unless(h.slices.back().missing());
  gst_buffer_unref(f0);
  fail_unless_equals_int(gst_harness_push(d, late_marker), GST_FLOW_OK);
  fail_unless(gst_harness_try_pull(d) == nullptr);
  // The rest of frame 1 but its marker, then EOS.
  for (size_t i = 1; i + 1 < packets.size(); ++i) fail_unless_equals_int(gst_harness_push(d, packets[i]), GST_FLOW_OK);
  gst_buffer_unref(packets.back());
  fail_unless(gst_harness_push_event(d, gst_event_new_eos()));
  GstBuffer *f1 = gst_harness_pull(d);
  bytes = buffer_bytes(f1);
  h = balance::parse_header(bytes.data(), bytes.size());
  fail_unless_equals_int(h.frame_number, 1);
  fail_unless(h.slices.back().missing());
  gst_buffer_unref(f1);
  gst_harness_teardown(p);
  gst_harness_teardown(d);
}
GST_END_TEST;

GST_START_TEST(test_malformed_packets_dropped) {
  GstHarness *d = new_depay();
  std::mt19937 rng(3);
  const auto frames = encode(1, 1);
  GstHarness *p = new_pay(400);
  auto packets = pay(p, frames[0], 0);
  for (int trial = 0; trial < 300; ++trial) {
    // A real packet with random bytes flipped, or random bytes.
    auto bytes = buffer_bytes(packets[trial % packets.size()]);
    if (trial % 3 == 0) {
      for (size_t i = 12; i < bytes.size(); ++i) bytes[i] = static_cast<uint8_t>(rng());
    } else {
      for (int k = 0; k < 3; ++k) bytes[12 + rng() % (bytes.size() - 12)] ^= static_cast<uint8_t>(1u << (rng() % 8));
    }
    GstBuffer *b = gst_buffer_new_memdup(bytes.data(), bytes.size());
    GST_BUFFER_PTS(b) = trial * DUR;
    gst_harness_push(d, b);
    while (GstBuffer *out = gst_harness_try_pull(d)) {
      // Whatever comes out is a frame of the format (its slices may be corrupt:
      // that is balancedec's to find).
      const auto f = buffer_bytes(out);
      try {
        balance::parse_header(f.data(), f.size());
      } catch (const std::exception &e) {
        fail("depayloader pushed an unparsable frame: %s", e.what());
      }
      gst_buffer_unref(out);
    }
  }
  for (GstBuffer *b : packets) gst_buffer_unref(b);
  gst_harness_teardown(p);
  gst_harness_teardown(d);
}
GST_END_TEST;

// ---- end to end: balanceenc ! PAY ! (seeded 2 % loss) ! DEPAY ! balancedec ----

struct RunStats {
  std::mutex lock;
  std::mt19937 rng{2024};
  int packets = 0, dropped = 0, frames_sent = 0, keys_sent = 0, shown = 0, shown_intact = 0;
  guint64 rtp_bytes = 0, frame_bytes = 0;
};

static GstPadProbeReturn on_packet(GstPad *, GstPadProbeInfo *info, gpointer data) {
  auto *s = static_cast<RunStats *>(data);
  std::lock_guard<std::mutex> g(s->lock);
  ++s->packets;
  s->rtp_bytes += gst_buffer_get_size(GST_PAD_PROBE_INFO_BUFFER(info));
  if (s->rng() % 50 == 0) {  // 2 %
    ++s->dropped;
    return GST_PAD_PROBE_DROP;
  }
  return GST_PAD_PROBE_OK;
}

static GstPadProbeReturn on_frame(GstPad *, GstPadProbeInfo *info, gpointer data) {
  auto *s = static_cast<RunStats *>(data);
  GstBuffer *b = GST_PAD_PROBE_INFO_BUFFER(info);
  std::lock_guard<std::mutex> g(s->lock);
  ++s->frames_sent;
  s->frame_bytes += gst_buffer_get_size(b);
  if (!GST_BUFFER_FLAG_IS_SET(b, GST_BUFFER_FLAG_DELTA_UNIT)) ++s->keys_sent;
  return GST_PAD_PROBE_OK;
}

static GstPadProbeReturn on_shown(GstPad *, GstPadProbeInfo *info, gpointer data) {
  auto *s = static_cast<RunStats *>(data);
  std::lock_guard<std::mutex> g(s->lock);
  ++s->shown;
  if (!GST_BUFFER_FLAG_IS_SET(GST_PAD_PROBE_INFO_BUFFER(info), GST_BUFFER_FLAG_CORRUPTED)) ++s->shown_intact;
  return GST_PAD_PROBE_OK;
}

static void add_probe(GstElement *pipe, const char *name, const char *pad, GstPadProbeCallback cb, RunStats *s) {
  GstElement *e = gst_bin_get_by_name(GST_BIN(pipe), name);
  fail_unless(e != nullptr);
  GstPad *p = gst_element_get_static_pad(e, pad);
  gst_pad_add_probe(p, GST_PAD_PROBE_TYPE_BUFFER, cb, s, nullptr);
  gst_object_unref(p);
  gst_object_unref(e);
}

static const int kFrames = 300;

// One run; the whole pipeline is one streaming thread, so the loss pattern,
// the key-unit requests (balancedec -> depayloader -> payloader -> balanceenc,
// answered by the next frame) and the counts are deterministic.
static void run_lossy(const char *pay, const char *depay, RunStats *s) {
  gchar *desc = g_strdup_printf(
      "videotestsrc pattern=smpte horizontal-speed=4 num-buffers=%d "
      "! video/x-raw,format=RGBA,width=320,height=240,framerate=30/1 "
      "! balanceenc name=enc quality=60 key-int-max=0 ! %s mtu=1400 ! identity name=net "
      "! %s ! balancedec name=dec ! fakesink sync=false",
      kFrames, pay, depay);
  GError *err = nullptr;
  GstElement *pipe = gst_parse_launch(desc, &err);
  fail_unless(pipe != nullptr, "%s", err ? err->message : "?");
  g_free(desc);
  add_probe(pipe, "net", "src", on_packet, s);
  add_probe(pipe, "enc", "src", on_frame, s);
  add_probe(pipe, "dec", "src", on_shown, s);
  fail_unless(gst_element_set_state(pipe, GST_STATE_PLAYING) != GST_STATE_CHANGE_FAILURE);
  GstBus *bus = gst_element_get_bus(pipe);
  GstMessage *msg = gst_bus_timed_pop_filtered(bus, 60 * GST_SECOND,
                                               static_cast<GstMessageType>(GST_MESSAGE_EOS | GST_MESSAGE_ERROR));
  fail_unless(msg != nullptr, "no EOS");
  if (GST_MESSAGE_TYPE(msg) == GST_MESSAGE_ERROR) {
    GError *e = nullptr;
    gst_message_parse_error(msg, &e, nullptr);
    fail("%s: %s", pay, e->message);
  }
  gst_message_unref(msg);
  gst_object_unref(bus);
  gst_element_set_state(pipe, GST_STATE_NULL);
  gst_object_unref(pipe);
}

GST_START_TEST(test_two_percent_loss_against_rtpgstpay) {
  RunStats ours, gst;
  run_lossy("rtpbalancepay", "rtpbalancedepay", &ours);
  run_lossy("rtpgstpay config-interval=1", "rtpgstdepay", &gst);
  for (auto [name, s] : {std::pair{"rtpbalancepay", &ours}, std::pair{"rtpgstpay", &gst}}) {
    std::printf(
        "%-14s %d frames sent (%d key), %d packets, %d dropped; shown %d (%d intact, %d with old blocks), "
        "not shown %d; %.0f B/frame coded, transport overhead %.1f B/frame (RTP headers included)\n",
        name, s->frames_sent, s->keys_sent, s->packets, s->dropped, s->shown, s->shown_intact,
        s->shown - s->shown_intact, s->frames_sent - s->shown, static_cast<double>(s->frame_bytes) / s->frames_sent,
        static_cast<double>(s->rtp_bytes - s->frame_bytes) / s->frames_sent);
  }
  std::fflush(stdout);
  fail_unless_equals_int(ours.frames_sent, kFrames);
  fail_unless_equals_int(gst.frames_sent, kFrames);
  fail_unless(ours.dropped > 0 && gst.dropped > 0);
  // Fewer whole-frame losses: every frame of ours spans several packets, so one
  // that arrives is enough to show it.
  fail_unless(ours.shown > gst.shown, "shown: ours %d, rtpgstpay %d", ours.shown, gst.shown);
  fail_unless(ours.shown >= kFrames - 3, "ours showed only %d of %d", ours.shown, kFrames);
  fail_unless(ours.shown_intact >= gst.shown - 5);
}
GST_END_TEST;

// ---- over rtpbin and UDP on loopback: the key-unit request becomes RTCP PLI ----

struct LoopStats {
  std::mutex lock;
  int frames_sent = 0, keys_sent = 0, key_requests = 0, shown = 0;
  bool sender_done = false;
};

static GstPadProbeReturn loop_encoded(GstPad *, GstPadProbeInfo *info, gpointer data) {
  auto *s = static_cast<LoopStats *>(data);
  std::lock_guard<std::mutex> g(s->lock);
  ++s->frames_sent;
  if (!GST_BUFFER_FLAG_IS_SET(GST_PAD_PROBE_INFO_BUFFER(info), GST_BUFFER_FLAG_DELTA_UNIT)) ++s->keys_sent;
  return GST_PAD_PROBE_OK;
}

static GstPadProbeReturn loop_event(GstPad *, GstPadProbeInfo *info, gpointer data) {
  auto *s = static_cast<LoopStats *>(data);
  GstEvent *e = GST_PAD_PROBE_INFO_EVENT(info);
  std::lock_guard<std::mutex> g(s->lock);
  if (gst_video_event_is_force_key_unit(e)) ++s->key_requests;
  if (GST_EVENT_TYPE(e) == GST_EVENT_EOS) s->sender_done = true;
  return GST_PAD_PROBE_OK;
}

static GstPadProbeReturn loop_shown(GstPad *, GstPadProbeInfo *, gpointer data) {
  auto *s = static_cast<LoopStats *>(data);
  std::lock_guard<std::mutex> g(s->lock);
  ++s->shown;
  return GST_PAD_PROBE_OK;
}

// As test_balance_rtp.cpp, with rtpbalancepay/depay: 2 % random loss in netsim,
// key frames only on request.  Asserted: the requests reached the encoder (as
// RTCP PLI through both rtpbins), key frames were sent, nearly every frame was
// shown, and the stream did not stall.  Counts only, no timing.
GST_START_TEST(test_rtpbin_loopback_pli) {
  const int frames = 90;
  LoopStats stats;
  GError *err = nullptr;
  GstElement *receiver = gst_parse_launch(
      "rtpbin name=rb rtp-profile=avpf latency=40 "
      "udpsrc name=rtp_src port=0 caps=\"application/x-rtp,media=video,clock-rate=90000,encoding-name=X-BALANCE,"
      "payload=96,rtcp-fb-nack-pli=true\" ! netsim drop-probability=0.02 ! rb.recv_rtp_sink_0 "
      "rb. ! rtpbalancedepay ! balancedec name=dec ! fakesink sync=false "
      "udpsrc name=rtcp_src port=0 ! rb.recv_rtcp_sink_0 "
      "rb.send_rtcp_src_0 ! udpsink name=fb_sink host=127.0.0.1 port=9 sync=false async=false",
      &err);
  fail_unless(receiver != nullptr, "%s", err ? err->message : "?");
  fail_unless(gst_element_set_state(receiver, GST_STATE_PAUSED) != GST_STATE_CHANGE_FAILURE);
  GstElement *rb = by_name(receiver, "rb");
  GObject *session = nullptr;
  g_signal_emit_by_name(rb, "get-internal-session", 0u, &session);
  fail_unless(session != nullptr);
  // Short RTCP intervals, as in test_balance_rtp.cpp (the reason is there).
  g_object_set(session, "bandwidth", 5e6, "rtcp-min-interval", static_cast<guint64>(50 * GST_MSECOND), nullptr);
  g_object_unref(session);
  gst_object_unref(rb);
  gchar *sdesc = g_strdup_printf(
      "rtpbin name=rb rtp-profile=avpf "
      "videotestsrc is-live=true pattern=smpte horizontal-speed=4 num-buffers=%d "
      "! video/x-raw,format=RGBA,width=320,height=240,framerate=30/1 "
      "! balanceenc name=enc quality=60 key-int-max=0 ! rtpbalancepay pt=96 mtu=1400 ! rb.send_rtp_sink_0 "
      "rb.send_rtp_src_0 ! udpsink host=127.0.0.1 port=%d "
      "rb.send_rtcp_src_0 ! udpsink host=127.0.0.1 port=%d sync=false async=false "
      "udpsrc name=fb_src port=0 ! rb.recv_rtcp_sink_0",
      frames, bound_port(receiver, "rtp_src"), bound_port(receiver, "rtcp_src"));
  GstElement *sender = gst_parse_launch(sdesc, &err);
  fail_unless(sender != nullptr, "%s", err ? err->message : "?");
  g_free(sdesc);
  fail_unless(gst_element_set_state(sender, GST_STATE_PAUSED) != GST_STATE_CHANGE_FAILURE);
  GstElement *fb_sink = by_name(receiver, "fb_sink");
  g_object_set(fb_sink, "port", bound_port(sender, "fb_src"), nullptr);
  gst_object_unref(fb_sink);
  probe(sender, "enc", "src", GST_PAD_PROBE_TYPE_BUFFER, loop_encoded, &stats);
  probe(sender, "enc", "src",
        static_cast<GstPadProbeType>(GST_PAD_PROBE_TYPE_EVENT_UPSTREAM | GST_PAD_PROBE_TYPE_EVENT_DOWNSTREAM),
        loop_event, &stats);
  probe(receiver, "dec", "src", GST_PAD_PROBE_TYPE_BUFFER, loop_shown, &stats);
  fail_unless(gst_element_set_state(receiver, GST_STATE_PLAYING) != GST_STATE_CHANGE_FAILURE);
  fail_unless(gst_element_set_state(sender, GST_STATE_PLAYING) != GST_STATE_CHANGE_FAILURE);
  run_sender_and_receiver(sender, receiver, [&] {
    std::lock_guard<std::mutex> g(stats.lock);
    return stats.sender_done;
  });
  gst_element_set_state(sender, GST_STATE_NULL);
  gst_element_set_state(receiver, GST_STATE_NULL);
  std::lock_guard<std::mutex> g(stats.lock);
  std::printf("loopback: sent %d frames (%d key), %d key requests reached the encoder, shown %d\n", stats.frames_sent,
              stats.keys_sent, stats.key_requests, stats.shown);
  std::fflush(stdout);
  fail_unless_equals_int(stats.frames_sent, frames);
  fail_unless(stats.key_requests >= 1, "no key unit request reached the encoder");
  fail_unless(stats.keys_sent >= 2, "no key frame after the first");
  fail_unless(stats.shown >= frames - 10, "only %d of %d frames shown", stats.shown, frames);
  gst_object_unref(sender);
  gst_object_unref(receiver);
}
GST_END_TEST;

static Suite *balance_payloader_suite(void) {
  Suite *s = suite_create("balance_payloader");
  TCase *tc = tcase_create("general");
  tcase_set_timeout(tc, 90);
  suite_add_tcase(s, tc);
  tcase_add_test(tc, test_packets_fit_mtu_and_rebuild_the_frame);
  tcase_add_test(tc, test_twcc_extension_fits_the_mtu);
  tcase_add_test(tc, test_dropped_slice_packet);
  tcase_add_test(tc, test_dropped_fragment);
  tcase_add_test(tc, test_lost_marker_packet);
  tcase_add_test(tc, test_malformed_packets_dropped);
  tcase_add_test(tc, test_two_percent_loss_against_rtpgstpay);
  tcase_add_test(tc, test_rtpbin_loopback_pli);
  return s;
}

GST_CHECK_MAIN(balance_payloader);
