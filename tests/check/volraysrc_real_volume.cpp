// SPDX-License-Identifier: LGPL-2.1-or-later
// volraysrc on a real volume: the MRI head of libvolpack1-dev (brainsmall.den,
// fetched by tests/data/fetch.sh into BALANCE_TEST_CACHE) through the committed
// detached NRRD header.  Without the data the program exits 77, which meson
// reports as SKIP (not as a pass).
#include <gst/check/gstcheck.h>
#include <gst/check/gstharness.h>

#include <cstdio>
#include <string>
#include <vector>

static std::string cache_path(const char *name) {
  const gchar *cache = g_getenv("BALANCE_TEST_CACHE");
  return std::string(cache ? cache : "") + "/" + name;
}

GST_START_TEST(test_real_volume) {
  GstElement *src = gst_element_factory_make("volraysrc", nullptr);
  fail_unless(src != nullptr);
  g_object_set(src, "location", cache_path("brainsmall.nhdr").c_str(), "frame-time", 0, nullptr);
  GstHarness *h = gst_harness_new_with_element(src, nullptr, "src");
  gst_object_unref(src);
  gst_harness_set_sink_caps_str(h, "video/x-raw,format=RGBA,width=32,height=24,framerate=10/1");
  gst_harness_play(h);
  GstBuffer *a = gst_harness_pull(h);
  fail_unless(a != nullptr);
  GstMapInfo m;
  fail_unless(gst_buffer_map(a, &m, GST_MAP_READ));
  int lit = 0;
  for (gsize i = 0; i < m.size; i += 4) lit += m.data[i] > 30;
  gst_buffer_unmap(a, &m);
  // Measured (llvmpipe): 104 of the 768 pixels brighter than 30 (the head in
  // the middle of the frame, deterministic); bound 94 (10 % fewer), and not
  // the whole frame either.
  std::printf("brainsmall: %d of %d pixels lit\n", lit, 32 * 24);
  fail_unless(lit >= 94, "MRI head rendered nearly empty (%d lit)", lit);
  fail_unless(lit < 32 * 24 * 95 / 100, "MRI head fills the frame (%d lit)", lit);
  gst_buffer_unref(a);
  gst_harness_teardown(h);
}
GST_END_TEST;

static Suite *volraysrc_real_volume_suite(void) {
  Suite *s = suite_create("volraysrc_real_volume");
  TCase *tc = tcase_create("general");
  tcase_set_timeout(tc, 120);
  suite_add_tcase(s, tc);
  tcase_add_test(tc, test_real_volume);
  return s;
}

int main(int argc, char **argv) {
  for (const char *name : {"brainsmall.nhdr", "brainsmall.den"}) {
    if (!g_getenv("BALANCE_TEST_CACHE") || !g_file_test(cache_path(name).c_str(), G_FILE_TEST_EXISTS)) {
      std::printf("SKIP: %s not in BALANCE_TEST_CACHE (run tests/data/fetch.sh)\n", name);
      return 77;
    }
  }
  gst_check_init(&argc, &argv);
  return gst_check_run_suite(volraysrc_real_volume_suite(), "volraysrc_real_volume", __FILE__);
}
