// SPDX-License-Identifier: LGPL-2.1-or-later
// Camera key-frame paths: interpolation properties and file errors.
#include <cmath>

#include "io_test_util.h"
#include "render/io/camera_path.h"

using balance::CameraKey;
using balance::CameraPath;
using balance::CameraPathError;
using balance::CameraPose;

namespace {

// Signed smallest angle from a to b, degrees.
double angle_diff(double a, double b) {
  double d = std::fmod(b - a, 360.0);
  if (d > 180) d -= 360;
  if (d < -180) d += 360;
  return d;
}

}  // namespace

TEST(CameraPath, PassesThroughKeysAndClampsEnds) {
  const CameraPath p = CameraPath::parse(
      "# t az el dist fov\n"
      "1   10  20  2.0  40\n"
      "3   80 -10  1.5\n"  // fov omitted: keeps 40
      "4  100   5  3.0  25\n",
      "p");
  EXPECT_DOUBLE_EQ(p.duration(), 4.0);
  ASSERT_EQ(p.keys().size(), 3u);
  const CameraPose a = p.at(1), b = p.at(3), c = p.at(4);
  EXPECT_DOUBLE_EQ(a.azimuth, 10);
  EXPECT_DOUBLE_EQ(a.elevation, 20);
  EXPECT_DOUBLE_EQ(b.azimuth, 80);
  EXPECT_DOUBLE_EQ(b.distance, 1.5);
  EXPECT_DOUBLE_EQ(b.fov, 40);
  EXPECT_DOUBLE_EQ(c.fov, 25);
  const CameraPose before = p.at(-5), after = p.at(100);
  EXPECT_DOUBLE_EQ(before.azimuth, 10);
  EXPECT_DOUBLE_EQ(before.distance, 2.0);
  EXPECT_DOUBLE_EQ(after.azimuth, 100);
  EXPECT_DOUBLE_EQ(after.distance, 3.0);
  EXPECT_DOUBLE_EQ(p.at(std::nan("")).azimuth, 10);
}

// The focal point: interpolated like the other components, kept by a line
// without it, the box centre when no line names it.
TEST(CameraPath, FocalPointInterpolatedAndKept) {
  const CameraPath p = CameraPath::parse(
      "0  0  20  2.0  30  0    0  0\n"
      "2  10 20  2.0  30  0.2 -0.1 0\n"
      "4  20 20  2.0\n",  // keeps fov 30 and the focal point (0.2, -0.1, 0)
      "p");
  EXPECT_DOUBLE_EQ(p.at(2).focal[0], 0.2);
  EXPECT_DOUBLE_EQ(p.at(4).focal[1], -0.1);
  const CameraPose mid = p.at(1);
  EXPECT_GT(mid.focal[0], 0.0);
  EXPECT_LT(mid.focal[0], 0.2);
  EXPECT_DOUBLE_EQ(mid.focal[2], 0.0);
  const CameraPath none = CameraPath::parse("0 0 20 2\n1 90 20 2\n", "q");
  for (double c : none.at(0.5).focal) EXPECT_DOUBLE_EQ(c, 0.0);
}

TEST(CameraPath, DefaultFovAndSingleKey) {
  const CameraPath p = CameraPath::parse("0 45 10 2\n", "one");
  EXPECT_DOUBLE_EQ(p.at(0).fov, balance::kDefaultFov);
  EXPECT_DOUBLE_EQ(p.at(7).azimuth, 45);
  EXPECT_DOUBLE_EQ(p.duration(), 0.0);
}

TEST(CameraPath, SteadyOrbitStaysSteadyAndWraps) {
  const CameraPath p = CameraPath::parse("0 0 0 2\n1 90 0 2\n2 180 0 2\n3 270 0 2\n4 360 0 2\n5 450 0 2\n", "orbit");
  for (double t = 0; t <= 5.0; t += 0.125) {
    const double expect = std::fmod(90.0 * t, 360.0);
    EXPECT_NEAR(angle_diff(p.at(t).azimuth, expect), 0.0, 1e-9) << t;
    EXPECT_GE(p.at(t).azimuth, 0.0);
    EXPECT_LT(p.at(t).azimuth, 360.0);
  }
}

TEST(CameraPath, AzimuthAsWrittenCrossesZeroContinuously) {
  const CameraPath p = CameraPath::parse("0 350 0 2\n2 370 0 2\n", "wrap");
  EXPECT_NEAR(p.at(1).azimuth, 0.0, 1e-9);
  double prev = p.at(0).azimuth;
  for (int i = 1; i <= 200; ++i) {
    const double cur = p.at(i * 0.01).azimuth;
    EXPECT_LT(std::fabs(angle_diff(prev, cur)), 0.2) << "jump at t=" << i * 0.01;
    EXPECT_GT(angle_diff(prev, cur), 0.0) << "moves forward";
    prev = cur;
  }
}

TEST(CameraPath, NoOvershootAndMonotoneBetweenKeys) {
  // A zoom in and out, unevenly spaced keys.
  const CameraPath p = CameraPath::parse("0 0 0 4\n0.5 0 80 0.6\n3 0 -90 5\n3.2 0 -90 1\n", "zoom");
  double prev_el = 0;
  for (int i = 0; i <= 320; ++i) {
    const double t = i * 0.01;
    const CameraPose c = p.at(t);
    EXPECT_GE(c.distance, 0.6 - 1e-12) << t;
    EXPECT_LE(c.distance, 5.0 + 1e-12) << t;
    EXPECT_GE(c.elevation, -90.0) << t;
    EXPECT_LE(c.elevation, 80.0 + 1e-12) << t;
    if (t > 0.5 && t <= 3.0) {
      EXPECT_LE(c.elevation, prev_el + 1e-12) << "elevation falls monotonically on [0.5, 3] at " << t;
    }
    prev_el = c.elevation;
  }
}

TEST(CameraPath, SmoothThroughInteriorKeys) {
  // Keys where a plain linear interpolation would have a kink at t = 1 and 2.
  const CameraPath p = CameraPath::parse("0 0 0 2\n1 30 10 2.5\n2 100 15 3\n4 120 40 3.5\n", "smooth");
  for (double tk : {1.0, 2.0}) {
    const double h = 1e-5;
    const double left = (p.at(tk).elevation - p.at(tk - h).elevation) / h;
    const double right = (p.at(tk + h).elevation - p.at(tk).elevation) / h;
    EXPECT_NEAR(left, right, 1e-2 * std::max(1.0, std::fabs(left))) << "C1 at t=" << tk;
    const double aleft = angle_diff(p.at(tk - h).azimuth, p.at(tk).azimuth) / h;
    const double aright = angle_diff(p.at(tk).azimuth, p.at(tk + h).azimuth) / h;
    EXPECT_NEAR(aleft, aright, 1e-2 * std::max(1.0, std::fabs(aleft))) << "azimuth C1 at t=" << tk;
  }
  // Two keys: a straight line.
  const CameraPath q = CameraPath::parse("0 0 0 1\n2 20 10 3\n", "line");
  EXPECT_NEAR(q.at(0.5).azimuth, 5.0, 1e-12);
  EXPECT_NEAR(q.at(1.5).distance, 2.5, 1e-12);
}

// Regression (fuzz_camera_path): the Hermite basis cancels near a key, and
// around a key with a tiny value and a zero tangent rounding left the range
// of the two keys: a field of view of -6.7e-15 at t = 1 - 1e-9 between keys
// of 30 and 4.9e-324.  Every component stays within its segment's two keys.
TEST(CameraPath, RoundingStaysWithinTheKeys) {
  const CameraPath p = CameraPath::parse("0 0 -90 1 30\n1 0 -90 4.9e-324 4.9e-324\n2 0 -89 1 30\n", "tiny");
  for (int e = 1; e <= 16; ++e)
    for (int k = 1; k < 10; ++k)
      for (double t : {1 - k * std::pow(10.0, -e), 1 + k * std::pow(10.0, -e)}) {
        const CameraPose c = p.at(t);
        EXPECT_GT(c.fov, 0.0) << t;
        EXPECT_LE(c.fov, 30.0) << t;
        EXPECT_GT(c.distance, 0.0) << t;
        EXPECT_LE(c.distance, 1.0) << t;
        EXPECT_GE(c.elevation, -90.0) << t;
        EXPECT_LE(c.elevation, -89.0) << t;
      }
  EXPECT_GT(p.at(1 - 1e-9).fov, 0.0);
  // The input fuzz_camera_path reported (fuzz/corpus/camera_path/
  // regress-rounding-fov.cam): a field of view of 0 within its first segment.
  const CameraPath q = CameraPath::parse("00 350 -90  1\n1 1 85 90 0x1p-1074\n1e3 -720 0 1e1\n", "fuzz");
  for (size_t k = 0; k + 1 < q.keys().size(); ++k)
    for (double s : {0.25, 0.5, 0.999}) {
      const double t = q.keys()[k].t + s * (q.keys()[k + 1].t - q.keys()[k].t);
      EXPECT_GT(q.at(t).fov, 0.0) << t;
      EXPECT_GT(q.at(t).distance, 0.0) << t;
    }
}

TEST(CameraPath, LoadsFromFile) {
  iotest::TempDir tmp;
  iotest::write_text(tmp.file("p.cam"), "0 0 0 2 30\r\n10 180 0 2 30\r\n");
  const CameraPath p = CameraPath::load(tmp.file("p.cam"));
  EXPECT_NEAR(p.at(5).azimuth, 90.0, 1e-9);
  iotest::expect_error<CameraPathError>([&] { CameraPath::load(tmp.file("none.cam")); }, {"none.cam", "cannot open"});
  iotest::expect_error<CameraPathError>([&] { CameraPath::load(tmp.path()); }, {"not a regular file"});
}

TEST(CameraPath, ErrorsNameTheLine) {
  auto bad = [](const std::string &text, std::initializer_list<std::string> parts) {
    iotest::expect_error<CameraPathError>([&] { CameraPath::parse(text, "c.cam"); }, parts);
  };
  bad("0 0 0 2\n0 10 0 2\n", {"c.cam:2", "not after the previous", "times must increase"});
  bad("1 0 0 2\n0.5 10 0 2\n", {"c.cam:2", "not after"});
  bad("0 0 95 2\n", {"c.cam:1", "elevation", "[-90, 90]"});
  bad("0 0 0 0\n", {"c.cam:1", "distance", "must be > 0"});
  bad("0 0 0 -1\n", {"c.cam:1", "distance"});
  bad("0 0 0 2 180\n", {"c.cam:1", "field of view", "(0, 180)"});
  bad("0 0 0 2 0\n", {"c.cam:1", "field of view"});
  bad("0 0 0\n", {"c.cam:1", "expected 't azimuth elevation distance [fov [focal_x focal_y focal_z]]'", "found 3"});
  bad("0 0 0 2 30 1\n", {"c.cam:1", "found 6"});
  bad("0 0 0 2 30 1 2\n", {"c.cam:1", "found 7"});
  bad("0 0 0 2 30 0 11 0\n", {"c.cam:1", "focal point component 11", "[-10, 10]"});
  bad("0 0 0 2 30 0 0 inf\n", {"c.cam:1", "focal point component inf"});
  bad("0 left 0 2\n", {"c.cam:1", "'left' is not a number"});
  bad("0 nan 0 2\n", {"c.cam:1", "azimuth is not a finite number"});
  bad("-1 0 0 2\n", {"c.cam:1", "time"});
  bad("# nothing\n", {"c.cam", "no key frames"});
  // Bounds that keep the interpolation finite (fuzz_camera_path: -90 then 1e308
  // degrees, or keys 1e-320 s apart, gave a NaN pose).
  bad("0 -90 0 1\n1 1e308 0 1\n", {"c.cam:2", "azimuth 1e+308 is outside [-1e+06, 1e+06]"});
  bad("0 0 0 1e7\n", {"c.cam:1", "distance", "<= 1e+06"});
  bad("2e9 0 0 1\n", {"c.cam:1", "time must be", "[0, 1e+09]"});
  bad("0 0 0 1\n1e-320 1 0 1\n", {"c.cam:2", "less than 1e-06 s after the previous"});
  // A NUL inside a token ends strtod, not the token: "2\0" "5" is no number
  // (it was read as 2; fuzz_camera_path).  The message shows it as '?' (a NUL
  // would end what()).
  bad(std::string("0 0 0 2\0"
                  "5\n",
                  10),
      {"c.cam:1", "'2?5' is not a number"});
  bad(std::string("0\0 0 0 2\n", 9), {"c.cam:1", "'0?' is not a number"});
  iotest::expect_error<CameraPathError>([] { CameraPath::from_keys({}); }, {"no key frames"});
  iotest::expect_error<CameraPathError>(
      [] {
        CameraPath::from_keys({CameraKey{1, CameraPose{}}, CameraKey{1, CameraPose{}}});
      },
      {"key frame 2", "not after"});
}

TEST(CameraPath, CommittedExampleFileFromTheDocs) {
  const char *dir = std::getenv("BALANCE_TEST_DATA");
  if (!dir) GTEST_SKIP() << "BALANCE_TEST_DATA not set (run through meson test)";
  const CameraPath p = CameraPath::load(std::string(dir) + "/orbit.cam");
  EXPECT_DOUBLE_EQ(p.duration(), 8.0);
  EXPECT_NEAR(p.at(2).azimuth, 90.0, 1e-9);  // steady orbit: 45 degrees per second
  EXPECT_NEAR(p.at(6).azimuth, 270.0, 1e-9);
  EXPECT_DOUBLE_EQ(p.at(4).fov, 30.0);  // inherited
  EXPECT_DOUBLE_EQ(p.at(8).fov, 25.0);
  EXPECT_NEAR(p.at(8).azimuth, 0.0, 1e-9);  // 360 wraps
}
