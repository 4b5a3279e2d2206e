// SPDX-License-Identifier: LGPL-2.1-or-later
// The orbit camera's focal point and pan (render/scene.h,
// render/camera_navigation.h): the focal point at the box centre is the orbit
// about the origin bit for bit, a pan moves the eye in the view plane and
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

// The orbit camera before it had a focal point: the eye on the sphere about
// the origin, looking at it (written out again here as the oracle).
CameraFrame orbit_about_origin(const OrbitCamera &cam, int width, int height) {
  const double az = glm::radians(cam.azimuth);
  const double el = glm::radians(std::clamp(cam.elevation, -89.5, 89.5));
  const double dist = std::max(cam.distance, 1e-3);
  const glm::dvec3 eye(dist * std::cos(el) * std::sin(az), dist * std::sin(el), dist * std::cos(el) * std::cos(az));
  const glm::dvec3 forward = glm::normalize(-eye);
  const glm::dvec3 right = glm::normalize(glm::cross(forward, glm::dvec3(0, 1, 0)));
  const glm::dvec3 up = glm::cross(right, forward);
  CameraFrame f;
  f.eye = glm::vec3(eye);
  f.rotation = glm::mat3(glm::vec3(right), glm::vec3(up), glm::vec3(-forward));
  const double t = std::tan(glm::radians(std::clamp(cam.fov, 1.0, 170.0)) / 2.0);
  f.tan_half_fov = glm::vec2(static_cast<float>(t * width / height), static_cast<float>(t));
  return f;
}

bool same_bits(const CameraFrame &a, const CameraFrame &b) {
  // +0 and -0 are the same eye; everything else bit for bit.
  return a.eye == b.eye && std::memcmp(&a.rotation, &b.rotation, sizeof a.rotation) == 0 &&
         std::memcmp(&a.tan_half_fov, &b.tan_half_fov, sizeof a.tan_half_fov) == 0;
}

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

TEST(OrbitCamera, FocalPointAtTheCentreIsTheOrbitAboutTheOrigin) {
  for (double az : {0.0, 30.0, -123.4, 180.0, 719.5})
    for (double el : {-89.5, -20.0, 0.0, 20.0, 89.9})
      for (double dist : {0.05, 2.2, 17.0}) {
        OrbitCamera cam;
        cam.azimuth = az;
        cam.elevation = el;
        cam.distance = dist;
        EXPECT_TRUE(same_bits(orbit_about_origin(cam, 640, 360), camera_frame(cam, 640, 360)))
            << az << " " << el << " " << dist;
      }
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
