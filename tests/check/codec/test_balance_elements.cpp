// SPDX-License-Identifier: LGPL-2.1-or-later
// balanceenc / balancedec with GstHarness: caps, key frames (interval, force-key-
// unit), the volray meta, latency, round trips, and the decoder's error policy
// (no key frame first, lost reference, corrupt data and max-errors, a corrupt
// lossless residual, wrong version, caps changes mid-stream), and the decoder's
// output pool warmed after the first frame.
#include <gst/check/gstcheck.h>
#include <gst/check/gstharness.h>
#include <gst/video/video.h>
#include <malloc.h>
#include <sys/mman.h>
#include <unistd.h>

#include "codec/decoder.h"
#include "codec/encoder.h"
#include "codec/frame_header.h"
#include "gst/gstvolraymeta.h"
#include "tests/check/codec/check_util.h"

using namespace balance::test;

static const int W = 64, H = 48;
static const GstClockTime DUR = GST_SECOND / 30;
#define RAW_CAPS "video/x-raw,format=RGBA,width=64,height=48,framerate=30/1"

static GstHarness *new_encoder(const char *props = "") {
  gchar *desc = g_strdup_printf("balanceenc %s", props);
  GstHarness *h = gst_harness_new_parse(desc);
  g_free(desc);
  gst_harness_set_src_caps_str(h, RAW_CAPS);
  return h;
}

static GstBuffer *frame(int i) { return rgba_buffer(smooth_frame(W, H, i), i * DUR, DUR); }

// Encodes n moving frames with an encoder harness; returns the buffers.
static std::vector<GstBuffer *> encode_frames(int n, const char *props = "") {
  GstHarness *h = new_encoder(props);
  std::vector<GstBuffer *> out;
  for (int i = 0; i < n; ++i) {
    fail_unless_equals_int(gst_harness_push(h, frame(i)), GST_FLOW_OK);
    out.push_back(gst_harness_pull(h));
  }
  gst_harness_teardown(h);
  return out;
}

static bool is_key(GstBuffer *b) { return !GST_BUFFER_FLAG_IS_SET(b, GST_BUFFER_FLAG_DELTA_UNIT); }

GST_START_TEST(test_enc_caps_and_latency) {
  GstHarness *h = new_encoder();
  fail_unless_equals_int(gst_harness_push(h, frame(0)), GST_FLOW_OK);
  GstBuffer *b = gst_harness_pull(h);
  GstCaps *caps = gst_pad_get_current_caps(h->sinkpad);
  GstStructure *s = gst_caps_get_structure(caps, 0);
  fail_unless(gst_structure_has_name(s, "video/x-balance"));
  gint v = 0, fn = 0, fd = 0;
  fail_unless(gst_structure_get_int(s, "width", &v) && v == W);
  fail_unless(gst_structure_get_int(s, "height", &v) && v == H);
  fail_unless(gst_structure_get_int(s, "stream-version", &v) && v == balance::kStreamVersion);
  fail_unless(gst_structure_get_fraction(s, "framerate", &fn, &fd) && fn == 30 && fd == 1);
  gst_caps_unref(caps);
  // The frame is a valid bitstream frame of that size.
  const auto bytes = buffer_bytes(b);
  const balance::FrameHeader hdr = balance::parse_header(bytes.data(), bytes.size());
  fail_unless_equals_int(hdr.width, W);
  fail_unless(hdr.key);
  fail_unless(is_key(b));
  gst_buffer_unref(b);
  // One frame interval of latency.
  GstQuery *q = gst_query_new_latency();
  fail_unless(gst_pad_peer_query(h->sinkpad, q));
  GstClockTime min = 0, max = 0;
  gboolean live;
  gst_query_parse_latency(q, &live, &min, &max);
  fail_unless_equals_uint64(min, DUR);
  gst_query_unref(q);
  gst_harness_teardown(h);
}
GST_END_TEST;

GST_START_TEST(test_enc_key_int_max) {
  auto bufs = encode_frames(7, "key-int-max=3");
  const bool expected[] = {true, false, false, true, false, false, true};
  for (int i = 0; i < 7; ++i) {
    fail_unless_equals_int(is_key(bufs[i]), expected[i]);
    gst_buffer_unref(bufs[i]);
  }
  // Default: only the first frame is key.
  bufs = encode_frames(5);
  for (int i = 0; i < 5; ++i) {
    fail_unless_equals_int(is_key(bufs[i]), i == 0);
    gst_buffer_unref(bufs[i]);
  }
}
GST_END_TEST;

// slice-size: 0 gives one slice per frame; a small target cuts the 6 block rows
// of a 64x48 frame into several, and the stream decodes the same either way.
static size_t slice_count(GstBuffer *b) {
  GstMapInfo m;
  fail_unless(gst_buffer_map(b, &m, GST_MAP_READ));
  const size_t n = balance::parse_header(m.data, m.size).slices.size();
  gst_buffer_unmap(b, &m);
  return n;
}

GST_START_TEST(test_enc_slice_size) {
  auto whole = encode_frames(3, "quality=90 slice-size=0");
  auto cut = encode_frames(3, "quality=90 key-int-max=1 slice-size=60");  // intra: ~1 kB a frame
  for (int i = 0; i < 3; ++i) {
    fail_unless_equals_int(slice_count(whole[i]), 1);
    if (i > 0) fail_unless(slice_count(cut[i]) > 1, "slice-size=60 gave %zu slices", slice_count(cut[i]));
    gst_buffer_unref(whole[i]);
    gst_buffer_unref(cut[i]);
  }
}
GST_END_TEST;

GST_START_TEST(test_enc_force_key_unit) {
  GstHarness *h = new_encoder();
  for (int i = 0; i < 3; ++i) {
    gst_harness_push(h, frame(i));
    gst_buffer_unref(gst_harness_pull(h));
  }
  // What rtpbin sends upstream on RTCP PLI.
  fail_unless(
      gst_harness_push_upstream_event(h, gst_video_event_new_upstream_force_key_unit(GST_CLOCK_TIME_NONE, TRUE, 1)));
  gst_harness_push(h, frame(3));
  GstBuffer *b = gst_harness_pull(h);
  fail_unless(is_key(b));
  gst_buffer_unref(b);
  gst_harness_push(h, frame(4));
  b = gst_harness_pull(h);
  fail_if(is_key(b));
  gst_buffer_unref(b);
  gst_harness_teardown(h);
}
GST_END_TEST;

GST_START_TEST(test_enc_uses_volray_meta) {
  GstHarness *h = new_encoder();
  GstBuffer *in = frame(0);
  GstVolrayMeta *meta = gst_buffer_add_volray_meta(in, (W + 7) / 8, (H + 7) / 8);
  for (guint i = 0; i < meta->blocks_x * meta->blocks_y; ++i) meta->levels[i] = static_cast<guint8>(i % 5);
  gst_harness_push(h, in);
  GstBuffer *coarse = gst_harness_pull(h);
  gst_harness_push(h, frame(0));
  GstBuffer *full = gst_harness_pull(h);  // no meta: all blocks at level 7 (all intra)
  const auto cb = buffer_bytes(coarse), fb = buffer_bytes(full);
  fail_unless(cb.size() < fb.size());
  balance::Decoder dec;
  std::vector<uint8_t> out(W * H * 4);
  dec.decode(cb.data(), cb.size(), out.data(), W * 4);
  for (size_t i = 0; i < dec.levels().size(); ++i) fail_unless_equals_int(dec.levels()[i], i % 5);
  dec.decode(fb.data(), fb.size(), out.data(), W * 4);
  for (uint8_t l : dec.levels()) fail_unless_equals_int(l, 7);
  gst_buffer_unref(coarse);
  gst_buffer_unref(full);
  gst_harness_teardown(h);
}
GST_END_TEST;

GST_START_TEST(test_roundtrip_quality) {
  // Measured (smooth_frame 64x48, 4 moving frames, worst frame): quality 10
  // 26.00 dB, 50 30.43 dB, 90 36.88 dB; deterministic (the codec is float
  // but bit-exact across runs).  Bounds 0.5 dB under each.
  const struct {
    int quality;
    double min_psnr;
  } cases[] = {{10, 25.5}, {50, 29.9}, {90, 36.4}};
  double last = 0.0;
  for (const auto &c : cases) {
    const int q = c.quality;
    gchar *desc = g_strdup_printf("balanceenc quality=%d ! balancedec", q);
    GstHarness *h = gst_harness_new_parse(desc);
    g_free(desc);
    gst_harness_set_src_caps_str(h, RAW_CAPS);
    double worst = 99.0;
    for (int i = 0; i < 4; ++i) {
      const auto img = smooth_frame(W, H, i);
      gst_harness_push(h, rgba_buffer(img, i * DUR, DUR));
      GstBuffer *b = gst_harness_pull(h);
      worst = std::min(worst, psnr_rgb(img, rgba_pixels(b, W, H)));
      fail_unless_equals_uint64(GST_BUFFER_PTS(b), i * DUR);
      gst_buffer_unref(b);
    }
    std::printf("quality %d: worst of 4 frames %.2f dB\n", q, worst);
    fail_unless(worst > last, "quality %d: %.2f dB not above %.2f", q, worst, last);
    fail_unless(worst >= c.min_psnr, "quality %d: %.2f dB, bound %.1f", q, worst, c.min_psnr);
    last = worst;
    gst_harness_teardown(h);
  }
}
GST_END_TEST;

static GstHarness *new_decoder(
    const char *caps = "video/x-balance,width=64,height=48,framerate=30/1,stream-version=4") {
  GstHarness *h = gst_harness_new("balancedec");
  gst_harness_set_src_caps_str(h, caps);
  return h;
}

static GstBuffer *copy_with_pts(GstBuffer *b, int i) {
  GstBuffer *c = gst_buffer_copy(b);
  GST_BUFFER_PTS(c) = i * DUR;
  GST_BUFFER_DURATION(c) = DUR;
  return c;
}

// Counts force-key-unit events that reached the decoder's upstream side.
static int key_unit_requests(GstHarness *h) {
  int n = 0;
  GstEvent *e;
  while ((e = gst_harness_try_pull_upstream_event(h))) {
    if (gst_video_event_is_force_key_unit(e)) ++n;
    gst_event_unref(e);
  }
  return n;
}

GST_START_TEST(test_dec_starts_without_key_frame) {
  auto bufs = encode_frames(5);
  GstHarness *h = new_decoder();
  // Join mid-stream: frames 2, 3 are deltas without reference.
  fail_unless_equals_int(gst_harness_push(h, copy_with_pts(bufs[2], 2)), GST_FLOW_OK);
  fail_unless_equals_int(gst_harness_push(h, copy_with_pts(bufs[3], 3)), GST_FLOW_OK);
  fail_unless_equals_int(gst_harness_buffers_received(h), 0);
  fail_unless(key_unit_requests(h) >= 1);
  // The key frame (re-sent as the encoder would after the request) decodes.
  fail_unless_equals_int(gst_harness_push(h, copy_with_pts(bufs[0], 4)), GST_FLOW_OK);
  fail_unless_equals_int(gst_harness_buffers_received(h), 1);
  for (auto *b : bufs) gst_buffer_unref(b);
  gst_harness_teardown(h);
}
GST_END_TEST;

GST_START_TEST(test_dec_lost_frame_requests_key) {
  auto bufs = encode_frames(5);
  GstHarness *h = new_decoder();
  gst_harness_push(h, copy_with_pts(bufs[0], 0));
  gst_harness_push(h, copy_with_pts(bufs[1], 1));
  key_unit_requests(h);
  // Frame 2 lost.
  gst_harness_push(h, copy_with_pts(bufs[3], 3));
  gst_harness_push(h, copy_with_pts(bufs[4], 4));
  fail_unless_equals_int(gst_harness_buffers_received(h), 2);
  fail_unless(key_unit_requests(h) >= 1);
  for (auto *b : bufs) gst_buffer_unref(b);
  gst_harness_teardown(h);
}
GST_END_TEST;

GST_START_TEST(test_dec_corrupt_and_max_errors) {
  auto bufs = encode_frames(1);
  GstHarness *h = new_decoder();
  g_object_set(h->element, "max-errors", 2, nullptr);
  auto bytes = buffer_bytes(bufs[0]);
  // Corrupt payload bytes but keep the header valid.
  std::vector<uint8_t> bad = bytes;
  for (size_t i = balance::kHeaderSize; i < bad.size(); i += 3) bad[i] ^= 0x5A;
  GstBuffer *good = copy_with_pts(bufs[0], 0);
  fail_unless_equals_int(gst_harness_push(h, good), GST_FLOW_OK);
  for (int i = 1; i <= 2; ++i) {
    GstBuffer *c = gst_buffer_new_memdup(bad.data(), bad.size());
    GST_BUFFER_PTS(c) = i * DUR;
    fail_unless_equals_int(gst_harness_push(h, c), GST_FLOW_OK);  // dropped, counted
  }
  // Garbage that is not even a header: the third error in a row exceeds max-errors.
  GstBuffer *junk = gst_buffer_new_memdup("garbage", 7);
  GST_BUFFER_PTS(junk) = 3 * DUR;
  fail_unless_equals_int(gst_harness_push(h, junk), GST_FLOW_ERROR);
  fail_unless_equals_int(gst_harness_buffers_received(h), 1);
  gst_buffer_unref(bufs[0]);
  gst_harness_teardown(h);
}
GST_END_TEST;

GST_START_TEST(test_dec_truncated_frames_dropped) {
  auto bufs = encode_frames(1);
  GstHarness *h = new_decoder();
  g_object_set(h->element, "max-errors", -1, nullptr);  // never fail: count only
  const auto bytes = buffer_bytes(bufs[0]);
  for (size_t len = 0; len < bytes.size(); len += 7) {
    GstBuffer *c = gst_buffer_new_memdup(bytes.data(), len ? len : 1);
    GST_BUFFER_PTS(c) = len * DUR;
    fail_unless_equals_int(gst_harness_push(h, c), GST_FLOW_OK);
  }
  fail_unless_equals_int(gst_harness_buffers_received(h), 0);
  gst_harness_push(h, copy_with_pts(bufs[0], 1000));
  fail_unless_equals_int(gst_harness_buffers_received(h), 1);
  gst_buffer_unref(bufs[0]);
  gst_harness_teardown(h);
}
GST_END_TEST;

GST_START_TEST(test_dec_wrong_version_caps) {
  GstHarness *h = gst_harness_new("balancedec");
  // Version 1 streams (no request echo) are refused: caps say which version.
  gst_harness_set_src_caps_str(h, "video/x-balance,width=64,height=48,framerate=30/1,stream-version=1");
  auto bufs = encode_frames(1);
  fail_if(gst_harness_push(h, copy_with_pts(bufs[0], 0)) == GST_FLOW_OK);
  fail_unless_equals_int(gst_harness_buffers_received(h), 0);
  gst_buffer_unref(bufs[0]);
  gst_harness_teardown(h);
}
GST_END_TEST;

GST_START_TEST(test_caps_change_mid_stream) {
  GstHarness *h = gst_harness_new_parse("balanceenc ! balancedec");
  gst_harness_set_src_caps_str(h, RAW_CAPS);
  for (int i = 0; i < 2; ++i) {
    gst_harness_push(h, frame(i));
    gst_buffer_unref(gst_harness_pull(h));
  }
  gst_harness_set_src_caps_str(h, "video/x-raw,format=RGBA,width=40,height=24,framerate=30/1");
  for (int i = 2; i < 5; ++i) {
    const auto img = smooth_frame(40, 24, i);
    fail_unless_equals_int(gst_harness_push(h, rgba_buffer(img, i * DUR, DUR)), GST_FLOW_OK);
    GstBuffer *b = gst_harness_pull(h);
    fail_unless_equals_uint64(gst_buffer_get_size(b), 40u * 24 * 4);
    fail_unless(psnr_rgb(img, rgba_pixels(b, 40, 24)) > 28.0);
    gst_buffer_unref(b);
  }
  GstCaps *caps = gst_pad_get_current_caps(h->sinkpad);
  gint w = 0;
  gst_structure_get_int(gst_caps_get_structure(caps, 0), "width", &w);
  fail_unless_equals_int(w, 40);
  gst_caps_unref(caps);
  gst_harness_teardown(h);
}
GST_END_TEST;

GST_START_TEST(test_dec_frame_size_disagrees_with_caps) {
  auto bufs = encode_frames(1);  // 64x48 frames
  GstHarness *h = new_decoder("video/x-balance,width=32,height=32,framerate=30/1,stream-version=4");
  g_object_set(h->element, "max-errors", -1, nullptr);
  fail_unless_equals_int(gst_harness_push(h, copy_with_pts(bufs[0], 0)), GST_FLOW_OK);
  fail_unless_equals_int(gst_harness_buffers_received(h), 0);
  gst_buffer_unref(bufs[0]);
  gst_harness_teardown(h);
}
GST_END_TEST;

static bool marked_exact(GstBuffer *b) { return gst_buffer_get_custom_meta(b, "GstBalanceExact") != nullptr; }

// A lossless frame whose residual is corrupt (one flipped byte at a time, at
// every 5th byte after the header): balancedec drops it or shows a frame it
// does not mark exact unless it is the target, never fails the stream, and
// asks for a key frame; the good residual after that key frame is exact.
GST_START_TEST(test_dec_corrupt_lossless_residual) {
  const std::vector<uint8_t> target = smooth_frame(W, H, 3);
  balance::Encoder enc(W, H);
  std::vector<uint8_t> key, lossless;
  enc.encode(target.data(), W * 4, nullptr, 2.0f, true, key);
  enc.emit_lossless(target.data(), W * 4, 1 << 20, lossless);
  const balance::FrameHeader hd = balance::parse_header(lossless.data(), lossless.size());
  fail_unless(hd.lossless && hd.exact);
  GstHarness *h = new_decoder();
  g_object_set(h->element, "max-errors", -1, nullptr);  // count, never fail
  int pts = 0, dropped = 0;
  auto push = [&](const std::vector<uint8_t> &bytes) {
    GstBuffer *b = gst_buffer_new_memdup(bytes.data(), bytes.size());
    GST_BUFFER_PTS(b) = pts++ * DUR;
    fail_unless_equals_int(gst_harness_push(h, b), GST_FLOW_OK);
    GstBuffer *out = gst_harness_try_pull(h);
    if (!out) return false;
    if (marked_exact(out)) fail_unless(rgba_pixels(out, W, H) == target, "a wrong frame marked exact");
    gst_buffer_unref(out);
    return true;
  };
  for (size_t at = hd.header_size(); at < lossless.size(); at += 5) {
    fail_unless(push(key));
    key_unit_requests(h);
    std::vector<uint8_t> bad = lossless;
    bad[at] ^= 0x5a;
    if (!push(bad)) {
      ++dropped;
      fail_unless(key_unit_requests(h) >= 1, "no key frame asked for after the corrupt residual at %zu", at);
    }
  }
  fail_unless(dropped > 0);
  fail_unless(push(key));
  GstBuffer *b = gst_buffer_new_memdup(lossless.data(), lossless.size());
  GST_BUFFER_PTS(b) = pts++ * DUR;
  fail_unless_equals_int(gst_harness_push(h, b), GST_FLOW_OK);
  GstBuffer *out = gst_harness_pull(h);
  fail_unless(marked_exact(out));
  fail_unless(rgba_pixels(out, W, H) == target);
  gst_buffer_unref(out);
  gst_harness_teardown(h);
}
GST_END_TEST;

// Whether every page of [p, p + n) is in memory (mincore).
static bool resident(const guint8 *p, size_t n) {
  const uintptr_t page = static_cast<uintptr_t>(sysconf(_SC_PAGESIZE));
  const uintptr_t a = reinterpret_cast<uintptr_t>(p) & ~(page - 1);
  const size_t len = reinterpret_cast<uintptr_t>(p) + n - a;
  std::vector<unsigned char> in((len + page - 1) / page);
  if (mincore(reinterpret_cast<void *>(a), len, in.data()) != 0) return false;
  for (unsigned char c : in)
    if (!(c & 1)) return false;
  return true;
}

// While the first frame is held downstream (a sink's last sample), the buffer
// the next frame will be decoded into has its pages mapped already
// (gst/buffer_pool_warm.h): a 1024x600 frame decoded into a fresh buffer took
// 7.5 ms against 1.5 ms, on the viewer's first interaction.
GST_START_TEST(test_dec_warms_next_output_buffer) {
  const int w = 1024, h = 600;
  // meson test sets MALLOC_PERTURB_, which writes every allocation (and so
  // maps its pages): off, so that a fresh buffer is what it is for a user.
  mallopt(M_PERTURB, 0);
  GstHarness *e = gst_harness_new("balanceenc");
  gst_harness_set_src_caps_str(e, "video/x-raw,format=RGBA,width=1024,height=600,framerate=30/1");
  fail_unless_equals_int(gst_harness_push(e, rgba_buffer(smooth_frame(w, h, 0), 0, DUR)), GST_FLOW_OK);
  GstBuffer *encoded = gst_harness_pull(e);
  gst_harness_teardown(e);

  GstHarness *d = new_decoder("video/x-balance,width=1024,height=600,framerate=30/1,stream-version=4");
  fail_unless_equals_int(gst_harness_push(d, encoded), GST_FLOW_OK);
  GstBuffer *shown = gst_harness_pull(d);  // held, as a sink holds its last sample
  fail_unless(shown != nullptr);
  GstBufferPool *pool = gst_video_decoder_get_buffer_pool(GST_VIDEO_DECODER(d->element));
  fail_unless(pool != nullptr);
  GstBufferPoolAcquireParams params{};
  params.flags = GST_BUFFER_POOL_ACQUIRE_FLAG_DONTWAIT;
  GstBuffer *next = nullptr;
  fail_unless_equals_int(gst_buffer_pool_acquire_buffer(pool, &next, &params), GST_FLOW_OK);
  GstMapInfo a, b;
  fail_unless(gst_buffer_map(shown, &a, GST_MAP_READ) && gst_buffer_map(next, &b, GST_MAP_READ));
  fail_unless(a.data != b.data, "the pool gave out the buffer still held downstream");
  fail_unless(b.size >= static_cast<gsize>(w) * h * 4);
  fail_unless(resident(b.data, b.size), "the next output buffer's pages are not mapped yet");
  gst_buffer_unmap(next, &b);
  gst_buffer_unmap(shown, &a);
  gst_buffer_unref(next);
  gst_buffer_unref(shown);
  gst_object_unref(pool);
  gst_harness_teardown(d);
}
GST_END_TEST;

static Suite *balance_elements_suite(void) {
  Suite *s = suite_create("balance_elements");
  TCase *tc = tcase_create("general");
  suite_add_tcase(s, tc);
  tcase_add_test(tc, test_enc_caps_and_latency);
  tcase_add_test(tc, test_enc_key_int_max);
  tcase_add_test(tc, test_enc_slice_size);
  tcase_add_test(tc, test_enc_force_key_unit);
  tcase_add_test(tc, test_enc_uses_volray_meta);
  tcase_add_test(tc, test_roundtrip_quality);
  tcase_add_test(tc, test_dec_starts_without_key_frame);
  tcase_add_test(tc, test_dec_lost_frame_requests_key);
  tcase_add_test(tc, test_dec_corrupt_and_max_errors);
  tcase_add_test(tc, test_dec_truncated_frames_dropped);
  tcase_add_test(tc, test_dec_corrupt_lossless_residual);
  tcase_add_test(tc, test_dec_wrong_version_caps);
  tcase_add_test(tc, test_caps_change_mid_stream);
  tcase_add_test(tc, test_dec_frame_size_disagrees_with_caps);
  tcase_add_test(tc, test_dec_warms_next_output_buffer);
  return s;
}

GST_CHECK_MAIN(balance_elements);
