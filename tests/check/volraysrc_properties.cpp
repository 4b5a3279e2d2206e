// SPDX-License-Identifier: LGPL-2.1-or-later
// volraysrc's typed properties: the closed sets as enums (dataset, raw-type)
// and the vectors as GstVolrayVector (clip-box, raw-spacing), set from
// gst-launch spellings and read back as set; the camera properties shared
// with volraynav.
#include <gst/check/gstcheck.h>
#include <gst/check/gstharness.h>

#include <string>
#include <vector>

static GstElement *make(const char *factory) {
  GstElement *e = gst_element_factory_make(factory, nullptr);
  fail_unless(e != nullptr, "no %s", factory);
  return e;
}

// A property as gst-launch would write it back.
static std::string serialized(GstElement *e, const char *name) {
  GValue v = G_VALUE_INIT;
  GParamSpec *pspec = g_object_class_find_property(G_OBJECT_GET_CLASS(e), name);
  fail_unless(pspec != nullptr);
  g_value_init(&v, pspec->value_type);
  g_object_get_property(G_OBJECT(e), name, &v);
  gchar *s = gst_value_serialize(&v);
  std::string out = s ? s : "";
  g_free(s);
  g_value_unset(&v);
  return out;
}

// A vector property's components, read through its text form ("<a, b, c>").
static std::vector<double> doubles(GstElement *e, const char *name) {
  std::string s = serialized(e, name);
  fail_unless(s.size() >= 2 && s.front() == '<' && s.back() == '>', "%s serialized as \"%s\"", name, s.c_str());
  s = s.substr(1, s.size() - 2);
  std::vector<double> out;
  gchar **parts = g_strsplit(s.c_str(), ",", -1);
  for (gchar **p = parts; *p; ++p)
    if (g_strstrip(*p)[0] != '\0') out.push_back(g_ascii_strtod(*p, nullptr));
  g_strfreev(parts);
  return out;
}

static std::string enum_nick(GstElement *e, const char *name) {
  gint value = 0;
  g_object_get(e, name, &value, nullptr);
  GParamSpec *pspec = g_object_class_find_property(G_OBJECT_GET_CLASS(e), name);
  GEnumClass *klass = G_ENUM_CLASS(g_type_class_ref(pspec->value_type));
  GEnumValue *ev = g_enum_get_value(klass, value);
  std::string nick = ev ? ev->value_nick : "";
  g_type_class_unref(klass);
  return nick;
}

GST_START_TEST(test_enums_take_the_old_names) {
  GstElement *src = make("volraysrc");
  fail_unless_equals_string(enum_nick(src, "dataset").c_str(), "marschner-lobb");
  fail_unless_equals_string(enum_nick(src, "raw-type").c_str(), "u8");
  for (const char *name : {"supernova", "rayleigh-taylor", "sphere", "marschner-lobb"}) {
    gst_util_set_object_arg(G_OBJECT(src), "dataset", name);
    fail_unless_equals_string(enum_nick(src, "dataset").c_str(), name);
  }
  for (const char *name : {"u16", "i16", "f32", "u8"}) {
    gst_util_set_object_arg(G_OBJECT(src), "raw-type", name);
    fail_unless_equals_string(enum_nick(src, "raw-type").c_str(), name);
  }
  // The readers' other spellings are nicks too, and read back as the short name.
  const struct {
    const char *spelt, *reads;
  } aliases[] = {{"uint8", "u8"},  {"uchar", "u8"},   {"short", "i16"}, {"ushort", "u16"},
                 {"float", "f32"}, {"double", "f64"}, {"int32", "i32"}, {"uint32", "u32"}};
  for (const auto &a : aliases) {
    gst_util_set_object_arg(G_OBJECT(src), "raw-type", "u8");
    gst_util_set_object_arg(G_OBJECT(src), "raw-type", a.spelt);
    fail_unless_equals_string(enum_nick(src, "raw-type").c_str(), a.reads);
  }
  gst_object_unref(src);
}
GST_END_TEST;

// gst-launch spellings: the old strings parse; an unknown name is refused
// while parsing, naming the value.
GST_START_TEST(test_parse_launch_spellings) {
  GError *err = nullptr;
  GstElement *src = gst_parse_launch(
      "volraysrc dataset=supernova raw-type=f32 clip-box=\"<0, 0.25, 0, 1, 1, 0.5>\" raw-spacing=<1,2,3.5>", &err);
  fail_unless(src != nullptr && err == nullptr, "%s", err ? err->message : "");
  fail_unless_equals_string(enum_nick(src, "dataset").c_str(), "supernova");
  fail_unless_equals_string(enum_nick(src, "raw-type").c_str(), "f32");
  fail_unless(doubles(src, "clip-box") == std::vector<double>({0, 0.25, 0, 1, 1, 0.5}));
  fail_unless(doubles(src, "raw-spacing") == std::vector<double>({1, 2, 3.5}));
  gst_object_unref(src);

  // The comma strings of the string properties these were parse too.
  src = gst_parse_launch("volraysrc clip-box=0,0,0,1,1,0.5 raw-spacing=\"0.5, 0.5, 2\"", &err);
  fail_unless(src != nullptr && err == nullptr, "%s", err ? err->message : "");
  fail_unless(doubles(src, "clip-box") == std::vector<double>({0, 0, 0, 1, 1, 0.5}));
  fail_unless(doubles(src, "raw-spacing") == std::vector<double>({0.5, 0.5, 2}));
  gst_object_unref(src);
  // Neither spelling takes what is not a list of numbers.
  for (const char *junk : {"volraysrc clip-box=0,0,x,1,1,1", "volraysrc clip-box=\"<0, 0, 0, 1, 1\"",
                           "volraysrc raw-spacing=1,,2", "volraysrc raw-spacing=1,2,nan"}) {
    GstElement *b = gst_parse_launch(junk, &err);
    fail_unless(err != nullptr, "%s parsed", junk);
    g_clear_error(&err);
    if (b) gst_object_unref(b);
  }

  GstElement *bad = gst_parse_launch("volraysrc dataset=teapot", &err);
  fail_unless(err != nullptr);
  fail_unless(strstr(err->message, "teapot") != nullptr, "%s", err->message);
  g_clear_error(&err);
  if (bad) gst_object_unref(bad);
}
GST_END_TEST;

// What get returns is what set gave, in the spelling gst-launch reads back.
GST_START_TEST(test_vectors_round_trip) {
  GstElement *src = make("volraysrc");
  fail_unless(doubles(src, "clip-box").empty());
  fail_unless(doubles(src, "raw-spacing") == std::vector<double>({1, 1, 1}));
  gst_util_set_object_arg(G_OBJECT(src), "clip-box", "<0.1, 0.2, 0.3, 0.9, 0.8, 0.75>");
  const std::vector<double> box = doubles(src, "clip-box");
  fail_unless_equals_int(box.size(), 6);
  const double want[] = {0.1, 0.2, 0.3, 0.9, 0.8, 0.75};
  for (int i = 0; i < 6; ++i) fail_unless(std::abs(box[i] - want[i]) < 1e-6);  // kept as floats
  // The serialized form parses back to the same box.
  const std::string text = serialized(src, "clip-box");
  GstElement *again = make("volraysrc");
  gst_util_set_object_arg(G_OBJECT(again), "clip-box", text.c_str());
  fail_unless(doubles(again, "clip-box") == box);
  gst_object_unref(again);
  // A box that is empty along an axis keeps the previous one; <> clips nothing.
  gst_util_set_object_arg(G_OBJECT(src), "clip-box", "<0.5, 0, 0, 0.5, 1, 1>");
  fail_unless(doubles(src, "clip-box") == box);
  gst_util_set_object_arg(G_OBJECT(src), "clip-box", "<>");
  fail_unless(doubles(src, "clip-box").empty());
  // raw-spacing: three positive numbers, else the previous spacing stays.
  gst_util_set_object_arg(G_OBJECT(src), "raw-spacing", "<0.5, 0.5, 2>");
  fail_unless(doubles(src, "raw-spacing") == std::vector<double>({0.5, 0.5, 2}));
  gst_util_set_object_arg(G_OBJECT(src), "raw-spacing", "<1, 0, 1>");
  gst_util_set_object_arg(G_OBJECT(src), "raw-spacing", "<1, 1>");
  fail_unless(doubles(src, "raw-spacing") == std::vector<double>({0.5, 0.5, 2}));
  gst_object_unref(src);
}
GST_END_TEST;

static std::vector<guint8> first_frame(const char *clip) {
  GstElement *src = make("volraysrc");
  gst_util_set_object_arg(G_OBJECT(src), "dataset-size", "16");
  gst_util_set_object_arg(G_OBJECT(src), "frame-time", "0");
  if (clip) gst_util_set_object_arg(G_OBJECT(src), "clip-box", clip);
  GstHarness *h = gst_harness_new_with_element(src, nullptr, "src");
  gst_object_unref(src);
  gst_harness_set_sink_caps_str(h, "video/x-raw,format=RGBA,width=32,height=24,framerate=10/1");
  gst_harness_play(h);
  GstBuffer *buf = gst_harness_pull(h);
  fail_unless(buf != nullptr);
  GstMapInfo map;
  fail_unless(gst_buffer_map(buf, &map, GST_MAP_READ));
  std::vector<guint8> px(map.data, map.data + map.size);
  gst_buffer_unmap(buf, &map);
  gst_buffer_unref(buf);
  gst_harness_teardown(h);
  return px;
}

// The array reaches the renderer: half the box clipped away changes the image.
GST_START_TEST(test_clip_box_renders) {
  const std::vector<guint8> full = first_frame(nullptr);
  fail_unless(first_frame("<0, 0, 0, 0.5, 1, 1>") != full);
}
GST_END_TEST;

// One set of camera properties for volraysrc and volraynav.
GST_START_TEST(test_camera_properties_shared) {
  GstElement *src = make("volraysrc"), *nav = make("volraynav");
  for (const char *name : {"azimuth", "elevation", "distance", "fov"}) {
    auto *a = G_PARAM_SPEC_DOUBLE(g_object_class_find_property(G_OBJECT_GET_CLASS(src), name));
    auto *b = G_PARAM_SPEC_DOUBLE(g_object_class_find_property(G_OBJECT_GET_CLASS(nav), name));
    fail_unless(a && b, "%s", name);
    fail_unless(a->minimum == b->minimum && a->maximum == b->maximum && a->default_value == b->default_value, "%s",
                name);
    fail_unless((a->parent_instance.flags & GST_PARAM_MUTABLE_PLAYING) &&
                    (b->parent_instance.flags & GST_PARAM_MUTABLE_PLAYING),
                "%s", name);
  }
  g_object_set(src, "azimuth", 120.0, nullptr);
  g_object_set(nav, "azimuth", 120.0, nullptr);
  gdouble a = 0, b = 0;
  g_object_get(src, "azimuth", &a, nullptr);
  g_object_get(nav, "azimuth", &b, nullptr);
  fail_unless(a == 120.0 && b == 120.0);
  gst_object_unref(src);
  gst_object_unref(nav);
}
GST_END_TEST;

static Suite *volraysrc_properties_suite() {
  Suite *s = suite_create("volraysrc_properties");
  TCase *tc = tcase_create("general");
  tcase_set_timeout(tc, 60);
  suite_add_tcase(s, tc);
  tcase_add_test(tc, test_enums_take_the_old_names);
  tcase_add_test(tc, test_parse_launch_spellings);
  tcase_add_test(tc, test_vectors_round_trip);
  tcase_add_test(tc, test_clip_box_renders);
  tcase_add_test(tc, test_camera_properties_shared);
  return s;
}

GST_CHECK_MAIN(volraysrc_properties);
