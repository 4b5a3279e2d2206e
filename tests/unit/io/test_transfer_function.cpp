// SPDX-License-Identifier: LGPL-2.1-or-later
// Transfer functions: tables from control points, presets, the file format.
#include "io_test_util.h"
#include "render/io/transfer_function.h"

using balance::tf_from_points;
using balance::tf_load;
using balance::tf_parse;
using balance::tf_preset;
using balance::TransferFunction;
using balance::TransferFunctionError;

namespace {

void expect_rgba(const glm::vec4 &got, const glm::vec4 &want, float tol = 1e-6f) {
  for (int c = 0; c < 4; ++c) EXPECT_NEAR(got[c], want[c], tol) << "component " << c;
}

}  // namespace

TEST(TransferFunction, PresetsExistAndAreValid) {
  const std::vector<std::string> names = balance::tf_preset_names();
  for (const char *want : {"grayscale", "bone", "fire", "cool-warm", "supernova", "ct-soft"})
    EXPECT_NE(std::find(names.begin(), names.end(), want), names.end()) << want;
  for (const std::string &name : names) {
    const TransferFunction tf = tf_preset(name);
    EXPECT_EQ(tf.name, name);
    float max_alpha = 0;
    for (const glm::vec4 &e : tf.table) {
      for (int c = 0; c < 4; ++c) {
        ASSERT_GE(e[c], 0.0f) << name;
        ASSERT_LE(e[c], 1.0f) << name;
      }
      max_alpha = std::max(max_alpha, e.a);
    }
    EXPECT_EQ(tf.table[0].a, 0.0f) << name << ": the lowest value is transparent";
    EXPECT_GT(max_alpha, 0.0f) << name;
  }
  iotest::expect_error<TransferFunctionError>([] { tf_preset("rainbow"); }, {"'rainbow'", "grayscale"});
}

TEST(TransferFunction, GrayscaleIsALinearRamp) {
  const TransferFunction tf = tf_preset("grayscale");
  for (int i = 0; i < 256; ++i) {
    const float x = float(i) / 255.0f;
    expect_rgba(tf.table[size_t(i)], {x, x, x, 0.2f * x}, 1e-5f);
  }
}

TEST(TransferFunction, PiecewiseLinearUnsortedWithConstantEnds) {
  // Points given out of order; nothing below 0.2 or above 0.6.
  const TransferFunction tf = tf_parse(
      "# test\n"
      "0.6 1 0 0 1   # red, opaque\n"
      "\n"
      "   0.2 0 0 1 0\n",
      "t.tf");
  expect_rgba(tf.table[0], {0, 0, 1, 0});
  expect_rgba(tf.table[51], {0, 0, 1, 0});                   // 0.2
  expect_rgba(tf.table[102], {0.5f, 0, 0.5f, 0.5f}, 1e-5f);  // 0.4
  expect_rgba(tf.table[153], {1, 0, 0, 1}, 1e-5f);           // 0.6
  expect_rgba(tf.table[255], {1, 0, 0, 1});
}

TEST(TransferFunction, TwoPointsAtOneValueMakeAStep) {
  const TransferFunction tf = tf_from_points(
      {{0.0f, {0, 0, 0, 0}}, {0.5f, {1, 0, 0, 0.1f}}, {0.5f, {0, 1, 0, 0.9f}}, {1.0f, {0, 1, 0, 0.9f}}}, "step");
  EXPECT_NEAR(tf.table[127].r, 127.0f / 255.0f / 0.5f, 1e-5f);  // still ramping to red
  expect_rgba(tf.table[128], {0, 1, 0, 0.9f});                  // after the step: green
}

TEST(TransferFunction, LoadsFromFile) {
  iotest::TempDir tmp;
  iotest::write_text(tmp.file("a.tf"), "0 0 0 0 0\r\n1 1 1 1 0.5\r\n");
  const TransferFunction tf = tf_load(tmp.file("a.tf"));
  EXPECT_EQ(tf.name, tmp.file("a.tf"));
  expect_rgba(tf.table[255], {1, 1, 1, 0.5f});
  iotest::expect_error<TransferFunctionError>([&] { tf_load(tmp.file("none.tf")); }, {"none.tf", "cannot open"});
  iotest::expect_error<TransferFunctionError>([&] { tf_load(tmp.path()); }, {"not a regular file"});
}

TEST(TransferFunction, ParseErrorsNameTheLine) {
  auto bad = [](const std::string &text, std::initializer_list<std::string> parts) {
    iotest::expect_error<TransferFunctionError>([&] { tf_parse(text, "f.tf"); }, parts);
  };
  bad("0 0 0 0 0\n# c\n0.5 nan 0 0 1\n", {"f.tf:3", "red", "not a finite number"});
  bad("0 0 0 0 0\n1.5 1 1 1 1\n", {"f.tf:2", "value 1.5", "outside [0, 1]", "value window"});
  bad("0 0 0 0 0\n1 255 0 0 1\n", {"f.tf:2", "red 255", "divide 0..255 colours by 255"});
  bad("0 0 0 0 -0.1\n1 1 1 1 1\n", {"f.tf:1", "alpha -0.1"});
  bad("0 0 0 0 0\n", {"f.tf", "at least 2 control points, found 1"});
  bad("# only comments\n\n", {"found 0"});
  bad("0 0 0 0\n", {"f.tf:1", "expected 5 numbers", "found 4"});
  bad("0 0 0 0 0 0\n", {"f.tf:1", "found 6"});
  bad("0 0 0 0 0\n1 1 1 one 1\n", {"f.tf:2", "'one' is not a number"});
  bad("0 0 0 0 0\n1 1 1 1 inf\n", {"f.tf:2", "alpha", "not a finite number"});
  // A NUL ends strtod, not the token (fuzzing found it in the camera paths,
  // which share the number parser): "1\0" "5" is no number.
  bad(std::string("0 0 0 0 0\n1 1 1 1 1\0"
                  "5\n",
                  22),
      {"f.tf:2", "'1?5' is not a number"});
  iotest::expect_error<TransferFunctionError>([] { tf_from_points({{0.0f, {0, 0, 0, 0}}}, "p"); }, {"at least 2"});
}

TEST(TransferFunction, CommittedExampleFileFromTheDocs) {
  const char *dir = std::getenv("BALANCE_TEST_DATA");
  if (!dir) GTEST_SKIP() << "BALANCE_TEST_DATA not set (run through meson test)";
  const TransferFunction tf = tf_load(std::string(dir) + "/example.tf");
  expect_rgba(tf.table[0], {0, 0, 0, 0});
  expect_rgba(tf.table[255], {1, 1, 1, 0.8f});
  // Entry 128 (value 0.502) lies between the 0.3 and 0.7 points.
  const float t = (128.0f / 255.0f - 0.3f) / 0.4f;
  expect_rgba(tf.table[128], glm::vec4(0.8f, 0.4f, 0.3f, 0.02f) * (1 - t) + glm::vec4(1, 0.95f, 0.9f, 0.4f) * t, 1e-5f);
}
