// SPDX-License-Identifier: LGPL-2.1-or-later
// Bricking: the layout rule (limits, overlap, front-to-back order) and the GL
// renderer with a small volume forced into bricks against the same volume in
// one texture, at every level and on every path (progressive levels, the
// frame-time=0 render, samples-only casts), with shading on and off, the
// gradient volume and differences on the fly, jitter, a clip box, skipping,
// NaN voxels and the eye inside the volume.  A volume no layout holds is an error, not a crash.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <memory>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "render/bricks.h"
#include "egl_test.h"
#include "render/egl_context.h"
#include "render/io/transfer_function.h"
#include "render/io/volume.h"
#include "render/renderer.h"
#include "render/volume_texture_cache.h"

using namespace balance;
using balance::testing::dense_tf;
using balance::testing::sparse_tf;

namespace {

// A blob in air with faint noise on an anisotropic grid no multiple of the
// brick core (as test_fast_paths.cpp's), NaN voxels optional.
Volume blob_volume(bool with_nan) {
  Volume v;
  v.nx = 37;
  v.ny = 30;
  v.nz = 21;
  v.spacing = glm::vec3(1.0f, 1.0f, 1.4f);
  v.data.resize(v.voxel_count());
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> noise(0.0f, 3.0f);
  for (int z = 0; z < v.nz; ++z)
    for (int y = 0; y < v.ny; ++y)
      for (int x = 0; x < v.nx; ++x) {
        const double fx = (x + 0.5) / v.nx - 0.55, fy = (y + 0.5) / v.ny - 0.45, fz = (z + 0.5) / v.nz - 0.5;
        const double r2 = fx * fx + 1.5 * fy * fy + fz * fz;
        v.data[(static_cast<size_t>(z) * v.ny + y) * v.nx + x] =
            static_cast<float>(100.0 * std::exp(-r2 / 0.06)) + noise(rng);
      }
  if (with_nan) {
    v.data[(static_cast<size_t>(3) * v.ny + 4) * v.nx + 5] = std::nanf("");
    v.data[(static_cast<size_t>(10) * v.ny + 14) * v.nx + 20] = std::nanf("");
    v.data[(static_cast<size_t>(11) * v.ny + 12) * v.nx + 12] = std::nanf("");  // on brick faces at core 12
  }
  v.min_value = 0.0f;
  v.max_value = 103.0f;
  v.window_low = 0.0f;
  v.window_high = 100.0f;
  return v;
}

}  // namespace

TEST(BrickLayout, OneTextureWhereItFits) {
  const BrickLayout l = plan_bricks(glm::ivec3(37, 30, 21), 2048, size_t(1) << 30);
  ASSERT_EQ(l.count(), 1u);
  EXPECT_EQ(l.bricks[0].tex_lo, glm::ivec3(0));
  EXPECT_EQ(l.bricks[0].tex_dims, glm::ivec3(37, 30, 21));
  EXPECT_EQ(l.describe(), "1");
}

// Every core voxel in exactly one brick; each texture its core and two voxels
// more per side, clamped to the volume, within the limits.
TEST(BrickLayout, CoresPartitionTheVolumeAndTexturesOverlapByTwo) {
  for (const auto &[dims, edge, bytes] : {std::tuple{glm::ivec3(37, 30, 21), 16, size_t(1) << 30},
                                          std::tuple{glm::ivec3(1024, 1024, 1024), 2048, size_t(1) << 30},
                                          std::tuple{glm::ivec3(300, 40, 7), 2048, size_t(300 * 40 * 7)}}) {
    const BrickLayout l = plan_bricks(dims, edge, bytes);
    ASSERT_GT(l.count(), 1u);
    const bool small = dims.x <= 512;  // 1024^3: the limits only
    std::vector<int> owners(small ? size_t(dims.x) * dims.y * dims.z : 0, 0);
    for (const Brick &b : l.bricks) {
      EXPECT_LE(b.texels() * 4, bytes);
      for (int a = 0; a < 3; ++a) {
        EXPECT_LE(b.tex_dims[a], edge);
        EXPECT_EQ(b.tex_lo[a], std::max(0, b.lo[a] - kBrickOverlap));
        EXPECT_EQ(b.tex_lo[a] + b.tex_dims[a], std::min(dims[a], b.hi[a] + kBrickOverlap));
      }
      if (!small) continue;
      for (int z = b.lo.z; z < b.hi.z; ++z)
        for (int y = b.lo.y; y < b.hi.y; ++y)
          for (int x = b.lo.x; x < b.hi.x; ++x) ++owners[(size_t(z) * dims.y + y) * dims.x + x];
    }
    for (int o : owners) ASSERT_EQ(o, 1);
  }
  EXPECT_EQ(plan_bricks(glm::ivec3(1024, 1024, 1024), 2048, size_t(1) << 30).describe(), "2x2x2 (514x514x514 texels)");
}

// Along any ray the bricks come in the order's sequence: their positions in
// it grow along the ray, for eyes inside and outside the volume.
TEST(BrickLayout, OrderIsFrontToBackAlongEveryRay) {
  const BrickLayout l = plan_bricks(glm::ivec3(37, 30, 21), 12, size_t(1) << 30);
  ASSERT_GE(l.grid.x, 3);
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> u(-30.0f, 70.0f), d(-1.0f, 1.0f);
  for (int k = 0; k < 200; ++k) {
    const glm::vec3 eye(u(rng), u(rng), u(rng));
    const glm::vec3 dir(d(rng), d(rng), d(rng));
    const std::vector<int> order = l.order(eye);
    std::vector<int> rank(order.size());
    for (size_t i = 0; i < order.size(); ++i) rank[order[i]] = static_cast<int>(i);
    int last = -1, last_brick = -1;
    for (float t = 0.0f; t < 200.0f; t += 0.05f) {
      const glm::vec3 x = eye + t * dir;
      if (glm::any(glm::lessThan(x, glm::vec3(0.0f))) || glm::any(glm::greaterThanEqual(x, glm::vec3(l.dims))))
        continue;
      const glm::ivec3 b = glm::min(glm::ivec3(x) / l.core, l.grid - 1);
      const int i = (b.z * l.grid.y + b.y) * l.grid.x + b.x;
      if (i == last_brick) continue;
      ASSERT_GT(rank[i], last) << "ray " << k;
      last = rank[i];
      last_brick = i;
    }
  }
}

TEST(BrickLayout, AVolumeNoLayoutHoldsIsAnError) {
  EXPECT_THROW(plan_bricks(glm::ivec3(37, 30, 21), 4, size_t(1) << 30), GlError);  // overlap alone fills 4
  EXPECT_THROW(plan_bricks(glm::ivec3(37, 30, 21), 2048, 100), GlError);
  EXPECT_THROW(plan_bricks(glm::ivec3(100000, 100000, 100000), 2048, size_t(1) << 30), GlError);  // > kMaxBricks
  try {
    plan_bricks(glm::ivec3(37, 30, 21), 4, size_t(1) << 30);
  } catch (const GlError &e) {
    EXPECT_NE(std::string(e.what()).find("cannot be held"), std::string::npos) << e.what();
  }
}

TEST(BrickLayout, TheByteCapComesFromTheEnvironment) {
  unsetenv("BALANCE_BRICK_BYTES");
  EXPECT_EQ(brick_byte_cap(), kDefaultBrickByteCap);
  setenv("BALANCE_BRICK_BYTES", "123456", 1);
  EXPECT_EQ(brick_byte_cap(), 123456u);
  setenv("BALANCE_BRICK_BYTES", "lots", 1);
  EXPECT_EQ(brick_byte_cap(), kDefaultBrickByteCap);
  unsetenv("BALANCE_BRICK_BYTES");
}

class BrickTest : public balance::testing::EglTest {
 protected:
  // The image at every level 0..7 of uniform refinement, then the
  // frame-time=0 render (one invocation per pixel).
  static std::vector<std::vector<uint8_t>> images(ProgressiveRenderer &r, const Scene &scene) {
    std::vector<std::vector<uint8_t>> out;
    const size_t bytes = static_cast<size_t>(r.grid().width()) * r.grid().height() * 4;
    r.begin_frame(scene);
    r.advance({}, 0);
    for (int level = 0; level <= 7; ++level) {
      out.emplace_back(bytes);
      r.resolve(out.back().data());
      if (level < 7) r.advance_uniform(0);
    }
    out.emplace_back(bytes);
    r.begin_frame(scene);
    r.refine_within(0.0);
    r.resolve(out.back().data());
    return out;
  }
};

struct Difference {
  int max = 0;
  size_t bytes = 0;
};

Difference compare(const std::vector<uint8_t> &a, const std::vector<uint8_t> &b) {
  Difference d;
  for (size_t i = 0; i < a.size(); ++i) {
    const int e = std::abs(int(a[i]) - int(b[i]));
    d.max = std::max(d.max, e);
    d.bytes += e != 0;
  }
  return d;
}

// A sample's value and gradient in a brick are the one texture's
// interpolation of the same voxels; only the brick's texture coordinate (one
// multiply-add from the volume's) rounds differently, a few ulp of the
// position, so a channel may round to the next 8-bit step: at most 1 apart,
// in at most 1 % of the bytes.
TEST_F(BrickTest, BrickedRendersTheOneTextureImageAtEveryLevel) {
  for (int variant = 0; variant < 8; ++variant) {
    const Volume vol = blob_volume(variant == 4);
    Scene scene;
    scene.camera.azimuth = 40.0;
    scene.camera.elevation = 25.0;
    scene.camera.distance = variant == 7 ? 0.3 : 2.0;  // 7: the eye inside the volume, among the bricks
    scene.window_low = 0.0f;
    scene.window_high = 100.0f;
    scene.background = glm::vec3(0.1f, 0.1f, 0.2f);
    scene.features.shading = variant != 0 && variant != 6;
    scene.features.jitter = variant == 2 || variant == 4 || variant == 5;
    scene.features.clip = variant == 3 || variant == 5;
    scene.clip_lo = glm::vec3(0.1f, 0.0f, 0.2f);
    scene.clip_hi = glm::vec3(0.8f, 0.6f, 1.0f);
    ProgressiveRenderer one, bricked;
    bricked.raycaster().set_brick_limits(16, 0);  // cores of at most 12 voxels: 4x3x2 bricks
    for (ProgressiveRenderer *r : {&one, &bricked}) {
      if (variant == 5) r->raycaster().set_gradient_budget(0);  // differences on the fly
      if (variant == 6) r->raycaster().set_skipping(false);
      r->set_volume(vol);
      r->set_transfer_function(variant == 1 ? dense_tf() : sparse_tf());
      r->resize(45, 38);
    }
    ASSERT_EQ(one.raycaster().bricks(), 1u);
    ASSERT_EQ(bricked.raycaster().bricks(), 24u);
    const auto a = images(one, scene), b = images(bricked, scene);
    EXPECT_EQ(one.raycaster().has_gradient_volume(), bricked.raycaster().has_gradient_volume());
    size_t lit = 0;  // pixels unlike the corner's background: the blob is in the image
    for (size_t i = 0; i < a[7].size(); i += 4) lit += std::abs(int(a[7][i]) - int(a[7][0])) > 2;
    if (variant != 7) {
      EXPECT_GT(lit, a[7].size() / 4 / 20) << "variant " << variant;
    }
    for (size_t l = 0; l < a.size(); ++l) {
      const Difference d = compare(a[l], b[l]);
      EXPECT_LE(d.max, 1) << "variant " << variant << " image " << l << " bytes " << d.bytes << " max " << d.max;
      EXPECT_LE(d.bytes, a[l].size() / 100) << "variant " << variant << " image " << l;
      if (l == a.size() - 1)
        std::printf("variant %d: frame-time=0 image, %zu of %zu bytes differ (max %d)\n", variant, d.bytes, a[l].size(),
                    d.max);
    }
  }
}

// Samples-only casts (cast_shown) show the same values bricked.
TEST_F(BrickTest, SamplesOnlyCastsShowTheOneTextureValues) {
  const Volume vol = blob_volume(false);
  Scene scene;
  scene.camera.azimuth = -70.0;
  scene.camera.elevation = 10.0;
  scene.window_high = 100.0f;
  scene.features.jitter = true;
  ProgressiveRenderer one, bricked;
  bricked.raycaster().set_brick_limits(20, 0);
  std::vector<std::vector<uint8_t>> img(2, std::vector<uint8_t>(size_t(40) * 32 * 4, 0));
  int k = 0;
  for (ProgressiveRenderer *r : {&one, &bricked}) {
    r->set_volume(vol);
    r->set_transfer_function(sparse_tf());
    r->resize(40, 32);
    r->set_samples_only(true);
    r->begin_frame(scene);
    r->advance({}, 0);
    r->resolve_changed(img[k].data());
    for (int l = 0; l < 7; ++l) {
      r->advance_uniform(0);
      r->resolve_changed(img[k].data());
    }
    ++k;
  }
  EXPECT_GT(bricked.raycaster().bricks(), 1u);
  size_t lit = 0;
  for (size_t i = 0; i < img[0].size(); i += 4) lit += img[0][i] > 10;
  EXPECT_GT(lit, img[0].size() / 4 / 20) << "the blob is in the image";
  const Difference d = compare(img[0], img[1]);
  EXPECT_LE(d.max, 1);
  EXPECT_LE(d.bytes, img[0].size() / 100);
}

// A volume no layout holds: a GlError at set_volume naming it, and the
// raycaster takes another volume afterwards.
TEST_F(BrickTest, AVolumeThatCannotBeHeldIsAnError) {
  const Volume vol = blob_volume(false);
  ProgressiveRenderer r;
  r.raycaster().set_brick_limits(4, 0);
  try {
    r.set_volume(vol);
    ADD_FAILURE() << "no error";
  } catch (const GlError &e) {
    EXPECT_NE(std::string(e.what()).find("cannot be held"), std::string::npos) << e.what();
  }
  r.raycaster().set_brick_limits(0, 0);
  r.set_volume(vol);
  EXPECT_EQ(r.raycaster().bricks(), 1u);
  r.raycaster().set_brick_limits(0, 20000);  // bytes: 20000 / 4 texels per brick
  r.set_volume(vol);
  EXPECT_GT(r.raycaster().bricks(), 1u);
  EXPECT_EQ(r.raycaster().volume_texture(), 0u);
  EXPECT_GT(r.raycaster().memory().volume_bytes, vol.voxel_count() * 4);  // the overlaps
}

// The shared-volume path (volraysrc's SceneCache) bricks the same way, and a
// raycaster goes from bricks back to one texture and on to bricks again.
TEST_F(BrickTest, SharedVolumesBrickAndTheRaycasterSwitchesBack) {
  const auto vol = std::make_shared<const Volume>(blob_volume(false));
  Scene scene;
  scene.camera.azimuth = 120.0;
  scene.window_high = 100.0f;
  scene.features.shading = true;
  ProgressiveRenderer one, r;
  one.set_volume(vol);
  r.raycaster().set_brick_limits(20, 0);
  r.set_volume(vol);
  EXPECT_GT(r.raycaster().bricks(), 1u);
  EXPECT_EQ(r.raycaster().volume_texture(), 0u);
  std::vector<std::vector<uint8_t>> img(3, std::vector<uint8_t>(size_t(32) * 24 * 4));
  auto render = [&](ProgressiveRenderer &p, std::vector<uint8_t> &out) {
    p.set_transfer_function(sparse_tf());
    p.resize(32, 24);
    p.begin_frame(scene);
    p.refine_within(0.0);
    p.resolve(out.data());
  };
  render(one, img[0]);
  render(r, img[1]);
  size_t lit = 0;
  for (size_t i = 0; i < img[0].size(); i += 4) lit += img[0][i] > 10;
  EXPECT_GT(lit, img[0].size() / 4 / 20) << "the blob is in the image";
  EXPECT_LE(compare(img[0], img[1]).max, 1);
  r.raycaster().set_brick_limits(0, 0);
  r.set_volume(vol);  // one texture again: the shared one
  EXPECT_EQ(r.raycaster().bricks(), 1u);
  EXPECT_EQ(r.raycaster().volume_texture(), one.raycaster().volume_texture());
  render(r, img[2]);
  EXPECT_EQ(img[2], img[0]);
}

// Sessions showing the same shared volume with the same brick limits hold one
// set of bricks (VolumeTextureCache::get_bricks), in this context and in
// another of the share group; other limits, or a private volume, get their own;
// the set goes with its last holder.
TEST_F(BrickTest, SessionsShareOneSetOfBricks) {
  if (!egl_->shares_objects()) GTEST_SKIP() << "this EGL gave no shared context: " << egl_->description();
  const auto vol = std::make_shared<const Volume>(blob_volume(false));
  Scene scene;
  scene.camera.azimuth = 70.0;
  scene.window_high = 100.0f;
  scene.features.shading = true;
  auto render = [&](ProgressiveRenderer &p) {
    std::vector<uint8_t> out(size_t(32) * 24 * 4);
    p.set_transfer_function(sparse_tf());
    p.resize(32, 24);
    p.begin_frame(scene);
    p.refine_within(0.0);
    p.resolve(out.data());
    return out;
  };
  const auto before = VolumeTextureCache::stats();
  auto a = std::make_unique<ProgressiveRenderer>();
  a->raycaster().set_brick_limits(20, 0);
  a->set_volume(vol);
  ASSERT_GT(a->raycaster().bricks(), 1u);
  const auto after_a = VolumeTextureCache::stats();
  EXPECT_EQ(after_a.uploads, before.uploads + 1);
  EXPECT_EQ(after_a.live, before.live + 1);
  const size_t brick_bytes = after_a.live_bytes - before.live_bytes;
  EXPECT_GT(brick_bytes, vol->data.size() * sizeof(float));  // the bricks overlap
  const auto image_a = render(*a);
  {
    ProgressiveRenderer b;  // the same limits: the same bricks
    b.raycaster().set_brick_limits(20, 0);
    b.set_volume(vol);
    const auto during = VolumeTextureCache::stats();
    EXPECT_EQ(during.uploads, after_a.uploads);
    EXPECT_EQ(during.hits, after_a.hits + 1);
    EXPECT_EQ(during.live, after_a.live);
    EXPECT_EQ(render(b), image_a);
    ProgressiveRenderer c;  // other limits: another layout, its own bricks
    c.raycaster().set_brick_limits(16, 0);
    c.set_volume(vol);
    EXPECT_NE(c.raycaster().bricks(), a->raycaster().bricks());
    EXPECT_EQ(VolumeTextureCache::stats().uploads, after_a.uploads + 1);
    EXPECT_EQ(VolumeTextureCache::stats().live, after_a.live + 1);
    EXPECT_LE(compare(render(c), image_a).max, 1);
    ProgressiveRenderer own;  // a private volume: not in the cache
    own.raycaster().set_brick_limits(20, 0);
    own.set_volume(*vol);
    EXPECT_EQ(VolumeTextureCache::stats().uploads, after_a.uploads + 1);
    EXPECT_EQ(render(own), image_a);
  }
  EXPECT_EQ(VolumeTextureCache::stats().live, after_a.live);  // b's share stays with a; c's set went with c

  // Another context of the share group, in a thread of its own.
  current_.reset();
  std::vector<uint8_t> image_b;
  VolumeTextureCache::Stats during{};
  std::string error;
  std::thread session_b([&] {
    try {
      EglContext other(-1);
      EglContext::ScopedCurrent cb(other);
      ProgressiveRenderer rb;
      rb.raycaster().set_brick_limits(20, 0);
      rb.set_volume(vol);
      during = VolumeTextureCache::stats();
      image_b = render(rb);
    } catch (const std::exception &e) {
      error = e.what();
    }
  });
  session_b.join();
  ASSERT_TRUE(error.empty()) << error;
  current_ = std::make_unique<EglContext::ScopedCurrent>(*egl_);
  EXPECT_EQ(during.uploads, after_a.uploads + 1);  // only c's layout was uploaded since a
  EXPECT_EQ(during.live, after_a.live);
  EXPECT_EQ(image_b, image_a);
  a.reset();
  EXPECT_EQ(VolumeTextureCache::stats().live, before.live);
  EXPECT_EQ(VolumeTextureCache::stats().live_bytes, before.live_bytes);
}
