// SPDX-License-Identifier: LGPL-2.1-or-later
// The orbit camera's focal point and pan (render/scene.h,
// render/camera_navigation.h): the orbit's geometry about its focal point
// against known directions (not restated arithmetic), a pan moves the eye in the view plane and
// keeps the rotation, a pan drag makes the volume follow the pointer, and the
// GL renderer's panned image equals the CPU reference's and sits where the
// projection puts it (Mesa llvmpipe or any EGL device; tiny sizes).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <memory>

#include "reference_raycaster.h"
#include "render/camera_navigation.h"
#include "render/egl_context.h"
#include "render/io/transfer_function.h"
#include "render/io/volume.h"
#include "render/renderer.h"

using namespace balance;

namespace {

// A 16^3 blob at the centre of the box (largest side 1: the box half is 0.5).
Volume blob() {
  Volume v;
  v.nx = v.ny = v.nz = 16;
  v.data.resize(v.voxel_count());
  for (int z = 0; z < v.nz; ++z)
    for (int y = 0; y < v.ny; ++y)
      for (int x = 0; x < v.nx; ++x) {
        const double fx = (x + 0.5) / v.nx - 0.5, fy = (y + 0.5) / v.ny - 0.5, fz = (z + 0.5) / v.nz - 0.5;
        v.data[(static_cast<size_t>(z) * v.ny + y) * v.nx + x] =
            static_cast<float>(100.0 * std::exp(-(fx * fx + fy * fy + fz * fz) / 0.01));
      }
  finalize_volume(v);
  v.window_low = 0.0f;
  v.window_high = 100.0f;
  return v;
}

TransferFunction white() {
  return tf_from_points({{0.0f, {1.0f, 1.0f, 1.0f, 0.0f}}, {1.0f, {1.0f, 1.0f, 1.0f, 0.6f}}}, "white");
}

// Looking along -z at the blob from 2 box sides away.
Scene front_scene() {
  Scene s;
  s.camera.azimuth = 0.0;
  s.camera.elevation = 0.0;
  s.camera.distance = 2.0;
  s.features.shading = false;
  s.window_low = 0.0f;
  s.window_high = 100.0f;
  return s;
}

constexpr int kW = 64, kH = 48;

// The brightness-weighted centre of an RGBA8 image (black background), pixels.
glm::dvec2 centroid(const std::vector<uint8_t> &img) {
  glm::dvec2 sum(0.0);
  double weight = 0.0;
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) {
      const double v = img[(static_cast<size_t>(y) * kW + x) * 4];
      sum += v * glm::dvec2(x + 0.5, y + 0.5);
      weight += v;
    }
  return weight > 0 ? sum / weight : glm::dvec2(-1.0);
}

}  // namespace

// The orbit's geometry from its definition, not from scene.cpp's arithmetic:
// azimuth 0 looks along -z, azimuth 90 along -x, elevation 90 from above; the
// eye is `distance` from the focal point and looks at it; the frame is
// orthonormal and right-handed with right horizontal and up upwards; the
// half-angles are tan(fov / 2) scaled by the aspect.  Moving the focal point
// moves the eye by as much and keeps the rotation bit for bit.
TEST(OrbitCamera, OrbitGeometryAboutTheFocalPoint) {
  struct Known {
    double az, el;
    glm::dvec3 dir;  // unit vector from the focal point to the eye
  };
  const double c = std::cos(glm::radians(30.0)), s = std::sin(glm::radians(30.0));
  for (const Known &k :
       {Known{0, 0, {0, 0, 1}}, Known{90, 0, {1, 0, 0}}, Known{180, 0, {0, 0, -1}}, Known{-90, 0, {-1, 0, 0}},
        Known{450, 0, {1, 0, 0}}, Known{0, 30, {0, s, c}}, Known{90, -30, {c, -s, 0}}})
    for (double dist : {0.05, 2.2, 17.0}) {
      OrbitCamera cam;
      cam.azimuth = k.az;
      cam.elevation = k.el;
      cam.distance = dist;
      const CameraFrame f = camera_frame(cam, 640, 360);
      const glm::dvec3 eye(f.eye), right(f.rotation[0]), up(f.rotation[1]), back(f.rotation[2]);
      const std::string at = std::to_string(k.az) + " " + std::to_string(k.el) + " " + std::to_string(dist);
      EXPECT_NEAR(0.0, glm::length(eye - dist * k.dir), 1e-6 * dist) << at;
      EXPECT_NEAR(0.0, glm::length(back - k.dir), 1e-6) << at;  // looks at the focal point
      EXPECT_NEAR(1.0, glm::length(right), 1e-6) << at;
      EXPECT_NEAR(1.0, glm::length(up), 1e-6) << at;
      EXPECT_NEAR(0.0, glm::dot(right, up), 1e-6) << at;
      EXPECT_NEAR(0.0, glm::dot(right, back), 1e-6) << at;
      EXPECT_NEAR(0.0, glm::length(glm::cross(right, up) - back), 1e-6) << at;  // right-handed
      EXPECT_NEAR(0.0, right.y, 1e-6) << at;                                    // no roll
      EXPECT_GT(up.y, 0.0) << at;
      EXPECT_NEAR(std::tan(glm::radians(35.0) / 2) * 640 / 360, f.tan_half_fov.x, 1e-6) << at;
      EXPECT_NEAR(std::tan(glm::radians(35.0) / 2), f.tan_half_fov.y, 1e-6) << at;

      OrbitCamera moved = cam;
      moved.focal = glm::dvec3(0.25, -0.5, 0.125);
      const CameraFrame g = camera_frame(moved, 640, 360);
      EXPECT_EQ(0, std::memcmp(&f.rotation, &g.rotation, sizeof f.rotation)) << at;
      EXPECT_NEAR(0.0, glm::length(glm::dvec3(g.eye) - moved.focal - dist * k.dir), 1e-6 * (1 + dist)) << at;
    }
  // Elevation is clamped short of the poles (the up vector stays defined).
  OrbitCamera top;
  top.elevation = 90.0;
  const CameraFrame f = camera_frame(top, 100, 100);
  EXPECT_NEAR(std::sin(glm::radians(89.5)), glm::dvec3(f.rotation[2]).y, 1e-6);
  EXPECT_TRUE(std::isfinite(f.rotation[0].x) && std::isfinite(f.rotation[1].y));
}

TEST(OrbitCamera, PanMovesTheEyeInTheViewPlane) {
  OrbitCamera cam;
  const CameraFrame before = camera_frame(cam, 100, 100);
  pan_camera(cam, 0.3, -0.2, kMaxFocal);
  const CameraFrame after = camera_frame(cam, 100, 100);
  EXPECT_EQ(0, std::memcmp(&before.rotation, &after.rotation, sizeof before.rotation));
  const glm::dvec3 moved = glm::dvec3(after.eye) - glm::dvec3(before.eye);
  EXPECT_NEAR(0.3, glm::dot(moved, glm::dvec3(before.rotation[0])), 1e-6);
  EXPECT_NEAR(-0.2, glm::dot(moved, glm::dvec3(before.rotation[1])), 1e-6);
  EXPECT_NEAR(0.0, glm::dot(moved, glm::dvec3(before.rotation[2])), 1e-6);
  EXPECT_NEAR(glm::length(cam.focal), std::sqrt(0.13), 1e-6);  // the rotation is single precision
  // The focal point stays within the bound.
  pan_camera(cam, 1e3, 0.0, kMaxFocal);
  EXPECT_LE(std::fabs(cam.focal.x), kMaxFocal);
  EXPECT_LE(std::fabs(cam.focal.z), kMaxFocal);
}

TEST(CameraNavigator, ShiftDragAndMiddleDragPanAndResetCentres) {
  CameraNavigator nav;
  nav.set_view_height(kH);
  OrbitCamera cam = front_scene().camera;
  nav.press(1, 10, 10, true);
  EXPECT_TRUE(nav.move(30, 10, cam));
  nav.release(1);
  EXPECT_EQ(0.0, cam.azimuth);  // no rotation
  // 20 pixels of a 48-pixel view 2 d tan(fov/2) high, against the drag.
  EXPECT_NEAR(-20.0 * 2 * 2.0 * std::tan(glm::radians(35.0) / 2) / kH, cam.focal.x, 1e-12);
  EXPECT_NEAR(0.0, cam.focal.y, 1e-12);
  OrbitCamera middle = front_scene().camera;
  nav.press(2, 10, 10);
  EXPECT_TRUE(nav.move(30, 10, middle));
  nav.release(2);
  EXPECT_EQ(cam, middle);
  // A plain drag still rotates; the focal point stays.
  nav.press(1, 0, 0);
  EXPECT_TRUE(nav.move(10, 0, cam));
  EXPECT_EQ(-5.0, cam.azimuth);
  EXPECT_EQ(middle.focal, cam.focal);
  // Shift+Up pans up by a tenth of the view; Up alone tilts.
  OrbitCamera keys;
  EXPECT_TRUE(CameraNavigator::key("Up", keys, true));
  EXPECT_EQ(20.0, keys.elevation);
  EXPECT_GT(keys.focal.y, 0.0);
  EXPECT_TRUE(CameraNavigator::key("r", keys));
  EXPECT_EQ(OrbitCamera{}, keys);
}

class PanRenderTest : public ::testing::Test {
 protected:
  void SetUp() override {
    try {
      egl_ = std::make_unique<EglContext>(-1);
    } catch (const std::exception &e) {
      GTEST_SKIP() << "no EGL context: " << e.what();
    }
    current_ = std::make_unique<EglContext::ScopedCurrent>(*egl_);
    renderer_ = std::make_unique<ProgressiveRenderer>();
    renderer_->raycaster().set_gradient_budget(0);
    renderer_->set_volume(vol_);
    renderer_->set_transfer_function(tf_);
    renderer_->resize(kW, kH);
  }
  void TearDown() override {
    renderer_.reset();
    current_.reset();
    egl_.reset();
  }
  std::vector<uint8_t> render(const Scene &scene) {
    ProgressiveRenderer &r = *renderer_;
    r.begin_frame(scene);
    r.advance({}, 0);
    while (!r.frame_complete()) r.advance_uniform(0);
    std::vector<uint8_t> img(static_cast<size_t>(kW) * kH * 4);
    r.resolve(img.data());
    return img;
  }

  Volume vol_ = blob();
  TransferFunction tf_ = white();
  std::unique_ptr<EglContext> egl_;
  std::unique_ptr<EglContext::ScopedCurrent> current_;
  std::unique_ptr<ProgressiveRenderer> renderer_;
};

// Panning by the box half moves the blob off-centre by the box half's
// projection at the focal distance: 0.5 / (2 d tan(fov/2)) of the image's
// height, 19.0 pixels here; the image equals the CPU reference's.
TEST_F(PanRenderTest, PanningByTheBoxHalfMovesTheVolumeOffCentre) {
  const Scene centred = front_scene();
  const auto a = render(centred);
  const glm::dvec2 ca = centroid(a);
  EXPECT_NEAR(kW / 2.0, ca.x, 0.5);
  EXPECT_NEAR(kH / 2.0, ca.y, 0.5);
  const double shift = 0.5 / (2.0 * 2.0 * std::tan(glm::radians(35.0) / 2.0)) * kH;
  Scene right = centred, up = centred;
  right.camera.focal = glm::dvec3(0.5, 0.0, 0.0);  // the camera moves right: the volume left
  up.camera.focal = glm::dvec3(0.0, 0.5, 0.0);     // up: the volume down (image y grows down)
  const auto b = render(right), c = render(up);
  const glm::dvec2 cb = centroid(b), cc = centroid(c);
  std::printf("centroids: centred (%.2f, %.2f), right (%.2f, %.2f), up (%.2f, %.2f); expected shift %.2f\n", ca.x, ca.y,
              cb.x, cb.y, cc.x, cc.y, shift);
  EXPECT_NEAR(ca.x - shift, cb.x, 1.0);
  EXPECT_NEAR(ca.y, cb.y, 0.25);
  EXPECT_NEAR(ca.y + shift, cc.y, 1.0);
  EXPECT_NEAR(ca.x, cc.x, 0.25);
  EXPECT_NE(a, b);
  const bool exact = egl_->description().find("llvmpipe") != std::string::npos;
  const auto cpu = balance::testing::reference_render(vol_, tf_, right, kW, kH);
  int max_diff = 0;
  for (size_t i = 0; i < cpu.size(); ++i)
    if (i % 4 != 3) max_diff = std::max(max_diff, std::abs(int(cpu[i]) - int(b[i])));
  EXPECT_LE(max_diff, exact ? 1 : 16) << egl_->description();
}

// A pan drag makes the volume follow the pointer: 20 pixels right, 20 pixels.
TEST_F(PanRenderTest, APanDragMovesTheVolumeWithThePointer) {
  Scene scene = front_scene();
  const glm::dvec2 before = centroid(render(scene));
  CameraNavigator nav;
  nav.set_view_height(kH);
  nav.press(1, 10, 10, true);
  nav.move(30, 10, scene.camera);
  const glm::dvec2 after = centroid(render(scene));
  EXPECT_NEAR(before.x + 20.0, after.x, 1.0);
  EXPECT_NEAR(before.y, after.y, 0.25);
}
