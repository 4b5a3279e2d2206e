// SPDX-License-Identifier: LGPL-2.1-or-later
// The GLSL raycaster against the CPU reference, and progressive refinement
// against the direct render (Mesa llvmpipe or any EGL device; tiny sizes).
#include <gtest/gtest.h>
#include <pthread.h>

#include <climits>
#include <cmath>
#include <memory>
#include <numeric>
#include <random>
#include <set>
#include <thread>

#include "codec/block_levels.h"
#include "codec/decoder.h"
#include "codec/encoder.h"
#include "codec/quant_tables.h"
#include "codec/sparse_dct.h"
#include "reference_raycaster.h"
#include "sparse_dct_oracle.h"
#include "egl_test.h"
#include "render/egl_context.h"
#include "render/io/transfer_function.h"
#include "render/io/volume.h"
#include "render/reconstruction.h"
#include "render/renderer.h"
#include "render/volume_texture_cache.h"

using namespace balance;
using balance::testing::composite_rgba8;
using balance::testing::psnr_rgb;
using balance::testing::reference_passes;
using balance::testing::reference_render;
using balance::testing::reference_render_passes;

namespace {

// A smooth analytic field on an anisotropic grid: a blob and a ramp.
Volume analytic_volume() {
  Volume v;
  v.nx = 14;
  v.ny = 12;
  v.nz = 10;
  v.spacing = glm::vec3(1.0f, 1.0f, 1.5f);
  v.data.resize(v.voxel_count());
  for (int z = 0; z < v.nz; ++z)
    for (int y = 0; y < v.ny; ++y)
      for (int x = 0; x < v.nx; ++x) {
        const double fx = (x + 0.5) / v.nx - 0.5, fy = (y + 0.5) / v.ny - 0.5, fz = (z + 0.5) / v.nz - 0.5;
        const double r2 = fx * fx + fy * fy + fz * fz;
        v.data[(static_cast<size_t>(z) * v.ny + y) * v.nx + x] =
            static_cast<float>(100.0 * std::exp(-r2 / 0.05) + 20.0 * (fx + 0.5));
      }
  finalize_volume(v);
  v.window_low = 0.0f;
  v.window_high = 110.0f;
  return v;
}

TransferFunction test_tf() {
  return tf_from_points({{0.0f, {0.0f, 0.0f, 0.0f, 0.0f}},
                         {0.15f, {0.2f, 0.4f, 1.0f, 0.04f}},
                         {0.6f, {1.0f, 0.6f, 0.2f, 0.3f}},
                         {1.0f, {1.0f, 1.0f, 1.0f, 0.8f}}},
                        "test");
}

Scene test_scene() {
  Scene s;
  s.camera.azimuth = 35.0;
  s.camera.elevation = 25.0;
  s.camera.distance = 2.0;
  s.window_low = 0.0f;
  s.window_high = 60.0f;
  s.step_voxels = 0.5;
  s.background = glm::vec3(0.1f, 0.1f, 0.2f);
  return s;
}

// How far two RGBA8 images are apart (RGB channels).
struct ImageDiff {
  double psnr = 0.0;
  int max_diff = 0;
  size_t off = 0;  // channels more than 3 apart
  size_t channels = 0;
};

ImageDiff compare(const std::vector<uint8_t> &a, const std::vector<uint8_t> &b) {
  ImageDiff d;
  d.psnr = psnr_rgb(a, b);
  for (size_t i = 0; i < a.size(); ++i) {
    if (i % 4 == 3) continue;
    const int e = std::abs(int(a[i]) - int(b[i]));
    d.max_diff = std::max(d.max_diff, e);
    d.off += e > 3;
    ++d.channels;
  }
  return d;
}

// How close the GL renderer must come to a CPU oracle.  On llvmpipe (Mesa's
// software rasterizer, what CI and this machine run) the renderer and the CPU
// reference compute the same double-checked estimator in float and agree
// exactly: every comparison below measured PSNR inf (max difference 0), so the
// bound is "identical up to one unit of rounding": max difference 1 and
// PSNR >= 60 dB.  On other drivers (hardware texture filtering has 8-bit
// sub-texel weights, and a grazing ray may gain or lose one sample at the box's
// edge) the bound is the earlier PSNR > 40 dB with at most 1 % of the channels
// more than 3 apart.
struct Tolerance {
  bool exact = true;
  const char *why = "";
};

Tolerance device_tolerance(const std::string &description) {
  Tolerance t;
  t.exact = description.find("llvmpipe") != std::string::npos;
  t.why = t.exact ? "llvmpipe: identical up to 1" : "hardware driver: PSNR > 40 dB, <= 1 % off by > 3";
  return t;
}

void expect_close(const ImageDiff &d, const Tolerance &t, const std::string &what) {
  if (t.exact) {
    EXPECT_LE(d.max_diff, 1) << what << " (" << t.why << ")";
    EXPECT_GE(d.psnr, 60.0) << what << " (" << t.why << ")";
  } else {
    EXPECT_GT(d.psnr, 40.0) << what << " (" << t.why << ")";
    EXPECT_LE(d.off, d.channels / 100) << what << " (" << t.why << ")";
  }
}

// The renderer's image with block b at levels[b]: every block to level 0, then
// the blocks below their target one level per iteration.
void refine_to(ProgressiveRenderer &r, const Scene &scene, const std::vector<int> &levels) {
  r.begin_frame(scene);
  r.advance({}, 0);
  for (int step = 1; step <= 7; ++step) {
    std::vector<int> blocks;
    for (int b = 0; b < r.grid().block_count(); ++b)
      if (levels[b] >= step) blocks.push_back(b);
    if (!blocks.empty()) r.advance(blocks, 0);
  }
}

class RaycasterTest : public balance::testing::EglTest {
 protected:
  void SetUp() override {
    EglTest::SetUp();
    if (IsSkipped()) return;
    tolerance_ = device_tolerance(egl_->description());
  }

  // Renders to level 7: direct (all passes at once) or one level per iteration.
  std::vector<uint8_t> render(ProgressiveRenderer &r, const Scene &scene, bool progressive, uint64_t *samples, int w,
                              int h) {
    r.resize(w, h);
    r.begin_frame(scene);
    uint64_t total = 0;
    if (progressive) {
      total += r.advance({}, 0).samples;
      while (!r.frame_complete()) total += r.advance_uniform(0).samples;
    } else {
      std::vector<uint32_t> tasks;
      for (int y = 0; y < ((h + 7) / 8) * 8; ++y)
        for (int x = 0; x < ((w + 7) / 8) * 8; ++x)
          for (uint32_t p = 0; p < 4; ++p) tasks.push_back(pack_task(x, y, p));
      total = r.raycaster().cast(tasks, scene).samples;
    }
    if (samples) *samples = total;
    std::vector<uint8_t> img(static_cast<size_t>(w) * h * 4);
    if (progressive) {
      r.resolve(img.data());
    } else {
      std::vector<int8_t> levels(static_cast<size_t>(((w + 7) / 8) * ((h + 7) / 8)), 7);
      r.raycaster().resolve(levels, scene, img.data());
    }
    return img;
  }

  Tolerance tolerance_;
};

TEST_F(RaycasterTest, MatchesCpuReference) {
  const Volume vol = analytic_volume();
  const TransferFunction tf = test_tf();
  for (int variant = 0; variant < 4; ++variant) {
    Scene scene = test_scene();
    scene.features.shading = variant & 1;
    scene.features.jitter = variant == 2;
    scene.features.clip = variant == 3;
    scene.clip_lo = glm::vec3(0.2f, 0.0f, 0.1f);
    scene.clip_hi = glm::vec3(0.9f, 0.7f, 1.0f);
    ProgressiveRenderer r;
    r.raycaster().set_gradient_budget(0);  // the CPU reference differences on the fly
    r.set_volume(vol);
    r.set_transfer_function(tf);
    const int w = 40, h = 24;
    const auto gpu = render(r, scene, false, nullptr, w, h);
    const auto cpu = reference_render(vol, tf, scene, w, h);
    const ImageDiff d = compare(gpu, cpu);
    std::printf(
        "variant %d (shading %d jitter %d clip %d): PSNR %.2f dB vs CPU, max diff %d, "
        "%zu of %zu channels off by more than 3 [%s]\n",
        variant, scene.features.shading, scene.features.jitter, scene.features.clip, d.psnr, d.max_diff, d.off,
        d.channels, egl_->description().c_str());
    // Measured on llvmpipe: PSNR inf, max diff 0 for all four variants
    // (device_tolerance above).
    expect_close(d, tolerance_, "variant " + std::to_string(variant));
    // The image is not trivially empty.
    // The image is not trivially empty: most pixels show the volume.
    int lit = 0;
    for (size_t i = 0; i < cpu.size(); i += 4)
      lit += std::abs(cpu[i] - 26) + std::abs(cpu[i + 1] - 26) + std::abs(cpu[i + 2] - 51) > 30;
    std::printf("  %d of %d pixels differ from the background\n", lit, w * h);
    EXPECT_GT(lit, w * h / 5);
  }
}

// Sessions of one process showing the same Volume share one volume texture
// (render/volume_texture_cache.h): the second context's renderer uploads
// nothing, samples the first one's texture from another thread, and renders
// the same pixels as a renderer with a private upload; the texture goes with
// its last holder, also when no context is current then.
TEST_F(RaycasterTest, SessionsShareOneVolumeTexture) {
  if (!egl_->shares_objects()) GTEST_SKIP() << "this EGL gave no shared context: " << egl_->description();
  const auto vol = std::make_shared<const Volume>(analytic_volume());
  const TransferFunction tf = test_tf();
  const Scene scene = test_scene();
  const int w = 40, h = 24;
  const auto before = VolumeTextureCache::stats();
  auto a = std::make_unique<ProgressiveRenderer>();
  a->set_volume(vol);
  a->set_transfer_function(tf);
  const auto image_a = render(*a, scene, false, nullptr, w, h);
  const GLuint name_a = a->raycaster().volume_texture();
  auto after_a = VolumeTextureCache::stats();
  EXPECT_EQ(after_a.uploads, before.uploads + 1);
  EXPECT_EQ(after_a.live, before.live + 1);
  EXPECT_EQ(after_a.live_bytes, before.live_bytes + vol->data.size() * sizeof(float));
  {
    ProgressiveRenderer own;  // the private upload of before
    own.set_volume(*vol);
    own.set_transfer_function(tf);
    EXPECT_NE(own.raycaster().volume_texture(), name_a);
    EXPECT_EQ(render(own, scene, false, nullptr, w, h), image_a);
  }
  current_.reset();  // context A is free; B renders in a thread of its own

  std::vector<uint8_t> image_b;
  GLuint name_b = 0;
  VolumeTextureCache::Stats during{};
  std::string error;
  std::thread session_b([&] {
    try {
      EglContext b(-1);
      EXPECT_TRUE(b.shares_objects());
      EglContext::ScopedCurrent cb(b);
      ProgressiveRenderer rb;
      rb.set_volume(vol);
      rb.set_transfer_function(tf);
      name_b = rb.raycaster().volume_texture();
      during = VolumeTextureCache::stats();
      image_b = render(rb, scene, false, nullptr, w, h);
      // A second volume, released with no context current: the share root
      // deletes it.
      auto other = std::make_shared<Volume>(analytic_volume());
      auto t = VolumeTextureCache::get(other);
      EXPECT_EQ(VolumeTextureCache::stats().live, before.live + 2);
      b.release_current();
      t.reset();
      EXPECT_EQ(VolumeTextureCache::stats().live, before.live + 1);
      b.make_current();  // for rb's destructor (cb releases it afterwards)
    } catch (const std::exception &e) {
      error = e.what();
    }
  });
  session_b.join();
  ASSERT_TRUE(error.empty()) << error;
  EXPECT_EQ(name_b, name_a);
  EXPECT_EQ(during.uploads, after_a.uploads);  // nothing uploaded again
  EXPECT_EQ(during.hits, after_a.hits + 1);
  EXPECT_EQ(during.live, after_a.live);
  EXPECT_EQ(image_b, image_a);
  EXPECT_EQ(VolumeTextureCache::stats().live, before.live + 1);  // A still holds it

  current_ = std::make_unique<EglContext::ScopedCurrent>(*egl_);
  a.reset();
  EXPECT_EQ(VolumeTextureCache::stats().live, before.live);
  EXPECT_EQ(VolumeTextureCache::stats().live_bytes, before.live_bytes);
  // The same Volume again: uploaded anew (the entry went with its texture).
  ProgressiveRenderer again;
  again.set_volume(vol);
  EXPECT_EQ(VolumeTextureCache::stats().uploads, before.uploads + 3);
}

TEST_F(RaycasterTest, ProgressiveEqualsDirectAndCostsNoMore) {
  const Volume vol = analytic_volume();
  ProgressiveRenderer r;
  r.set_volume(vol);
  r.set_transfer_function(test_tf());
  const Scene scene = test_scene();
  uint64_t direct_samples = 0, progressive_samples = 0;
  const auto direct = render(r, scene, false, &direct_samples, 48, 32);
  const auto progressive = render(r, scene, true, &progressive_samples, 48, 32);
  EXPECT_EQ(direct, progressive);  // bit-identical: the same samples, the same order
  ASSERT_GT(direct_samples, 0u);
  EXPECT_LE(static_cast<double>(progressive_samples), 1.15 * direct_samples);
  EXPECT_EQ(progressive_samples, direct_samples);
}

TEST_F(RaycasterTest, LevelsRefineTowardsReference) {
  const Volume vol = analytic_volume();
  ProgressiveRenderer r;
  r.set_volume(vol);
  r.set_transfer_function(test_tf());
  const Scene scene = test_scene();
  const int w = 48, h = 32;
  const auto ref = render(r, scene, false, nullptr, w, h);
  r.begin_frame(scene);
  r.advance({}, 0);
  double last = 0.0;
  std::vector<uint8_t> img(static_cast<size_t>(w) * h * 4);
  for (int level = 0; level <= 7; ++level) {
    r.resolve(img.data());
    const double p = psnr_rgb(img, ref);
    if (level == 7) {
      EXPECT_TRUE(std::isinf(p));
    }
    if (level >= 2) {
      EXPECT_GE(p, last - 0.5) << "level " << level;
    }
    last = p;
    if (level < 7) r.advance_uniform(0);
    EXPECT_EQ(r.grid().min_level(), std::min(level + 1, 7));
  }
}

// Resolving only the blocks that changed level (what volraysrc does per
// iteration) gives the image a full resolve gives, byte for byte, on a frame
// size that is not a multiple of 8 (clipped edge blocks).
TEST_F(RaycasterTest, ResolvingChangedBlocksEqualsAFullResolve) {
  const Volume vol = analytic_volume();
  ProgressiveRenderer r;
  r.set_volume(vol);
  r.set_transfer_function(test_tf());
  const int w = 53, h = 37;  // 7 x 5 blocks, the last column and row partial
  r.resize(w, h);
  r.begin_frame(test_scene());
  r.advance({}, 0);
  std::vector<uint8_t> incremental(static_cast<size_t>(w) * h * 4, 0), full(incremental.size());
  r.resolve_changed(incremental.data());
  int partial = 0;
  for (int it = 0; it < 12; ++it) {
    // A few blocks each time, some of them on the clipped edge.
    std::vector<int> blocks;
    for (int b = it % 5; b < r.grid().block_count(); b += 4 + it % 3) blocks.push_back(b);
    r.advance(blocks, 0);
    EXPECT_LE(r.changed_blocks(), blocks.size());
    partial += r.changed_blocks() * 2 <= static_cast<size_t>(r.grid().block_count());
    r.resolve_changed(incremental.data());
    EXPECT_EQ(r.changed_blocks(), 0u);
    r.resolve(full.data());
    ASSERT_EQ(incremental, full) << "iteration " << it;
  }
  EXPECT_GT(partial, 5);  // the block-list path ran, not only the full one
}

// Samples-only resolve (for the codec, which reads only the samples of blocks
// at levels 0..4): sampled pixels as in the full resolve (the reconstruction
// interpolates its samples; at most 1 of 255 apart from float rounding), the
// other pixels of those blocks the background, levels 5..7 unchanged.
TEST_F(RaycasterTest, SamplesOnlyResolveKeepsTheSamples) {
  const Volume vol = analytic_volume();
  ProgressiveRenderer r;
  r.set_volume(vol);
  r.set_transfer_function(test_tf());
  const int w = 48, h = 32;
  r.resize(w, h);
  Scene scene = test_scene();
  scene.background = glm::vec3(0.0f, 0.0f, 1.0f);
  r.begin_frame(scene);
  r.advance({}, 0);
  // Blocks spread over the levels 0..7.
  for (int step = 1; step <= 7; ++step) {
    std::vector<int> blocks;
    for (int b = 0; b < r.grid().block_count(); ++b)
      if (b % 8 >= step) blocks.push_back(b);
    r.advance(blocks, 0);
  }
  std::vector<uint8_t> full(static_cast<size_t>(w) * h * 4), samples(full.size());
  r.resolve(full.data());
  r.set_samples_only(true);
  r.resolve(samples.data());
  const auto &order = level_pixel_order();
  size_t sampled = 0, equal = 0;
  for (int b = 0; b < r.grid().block_count(); ++b) {
    const int level = r.grid().level(b), bx = b % (w / 8), by = b / (w / 8);
    std::vector<bool> is_sample(64, level >= kFirstFullLevel);
    for (int i = 0; level < kFirstFullLevel && i < level_sample_count(level); ++i) is_sample[order[i]] = true;
    for (int q = 0; q < 64; ++q) {
      const size_t o = ((by * 8 + q / 8) * w + bx * 8 + q % 8) * 4;
      if (is_sample[q]) {
        ++sampled;
        int d = 0;
        for (int c = 0; c < 4; ++c) d = std::max(d, std::abs(int(full[o + c]) - int(samples[o + c])));
        ASSERT_LE(d, 1) << "block " << b << " pixel " << q;
        equal += d == 0;
      } else {
        ASSERT_EQ(samples[o + 0], 0);  // the background, blue
        ASSERT_EQ(samples[o + 2], 255);
      }
    }
  }
  EXPECT_GT(equal, sampled * 95 / 100);
}

// The samples-only incremental resolve (volraysrc when balanceenc steers):
// pixel by pixel what SamplesOnlyResolveKeepsTheSamples checks for the block
// resolve -- the sampled pixels as the full resolve shows them (within one of
// 255), the others the background -- after every iteration of a frame, and
// the blocks at levels 5..7 exactly as the full resolve.
TEST_F(RaycasterTest, SamplesOnlyIncrementalResolveMatchesTheFullOne) {
  const Volume vol = analytic_volume();
  ProgressiveRenderer r;
  r.set_volume(vol);
  r.set_transfer_function(test_tf());
  const int w = 53, h = 37;
  r.resize(w, h);
  Scene scene = test_scene();
  scene.background = glm::vec3(1.0f, 0.0f, 0.0f);
  r.set_samples_only(true);
  std::vector<uint8_t> inc(static_cast<size_t>(w) * h * 4, 7), full(inc.size());
  const auto &order = level_pixel_order();
  for (int frame = 0; frame < 2; ++frame) {  // the second frame starts from the first's image
    r.begin_frame(scene);
    r.advance({}, 0);
    r.resolve_changed(inc.data());
    for (int it = 0; it < 16 && !r.frame_complete(); ++it) {
      std::vector<int> blocks;
      for (int b = (it + frame) % 3; b < r.grid().block_count(); b += 2 + it % 2) blocks.push_back(b);
      r.advance(blocks, 0);
      r.resolve_changed(inc.data());
      r.set_samples_only(false);
      r.resolve(full.data());  // the reconstruction, for comparison
      r.set_samples_only(true);
      for (int b = 0; b < r.grid().block_count(); ++b) {
        const int level = r.grid().level(b), bx = b % 7, by = b / 7;
        std::vector<bool> is_sample(64, level >= kFirstFullLevel);
        for (int i = 0; level < kFirstFullLevel && i < level_sample_count(level); ++i) is_sample[order[i]] = true;
        for (int q = 0; q < 64; ++q) {
          const int x = bx * 8 + q % 8, y = by * 8 + q / 8;
          if (x >= w || y >= h) continue;
          const size_t o = (static_cast<size_t>(y) * w + x) * 4;
          if (is_sample[q]) {
            for (int c = 0; c < 4; ++c)
              ASSERT_LE(std::abs(int(inc[o + c]) - int(full[o + c])), level >= kFirstFullLevel ? 0 : 1)
                  << "frame " << frame << " iteration " << it << " block " << b << " pixel " << q;
          } else {
            ASSERT_EQ(inc[o + 0], 255);
            ASSERT_EQ(inc[o + 1], 0);
          }
        }
      }
    }
  }
}

// The samples-only casts show their own pixels (Raycaster::cast_shown,
// output_displayed.glsl), so resolve_changed() only copies them: byte for byte
// what the whole-image samples-only resolve (resolve.comp.glsl, another
// shader) shows, after every iteration -- one advance or several between two
// resolves -- through every level to 7 (the two passes of 6 -> 7 cast in one
// dispatch, in either order), over three frames (the per-pixel pending counts
// of level 7 must be back at 0 after each).  A block listed twice in one
// advance rises one level.
TEST_F(RaycasterTest, SamplesOnlyCastsShowWhatTheResolveShows) {
  const Volume vol = analytic_volume();
  ProgressiveRenderer r;
  r.set_volume(vol);
  r.set_transfer_function(test_tf());
  const int w = 45, h = 30;
  r.resize(w, h);
  Scene scene = test_scene();
  scene.background = glm::vec3(0.2f, 0.9f, 0.4f);
  r.set_samples_only(true);
  std::vector<uint8_t> inc(static_cast<size_t>(w) * h * 4, 3), ref(inc.size());
  for (int frame = 0; frame < 3; ++frame) {
    r.begin_frame(scene);
    r.advance({}, 0);
    if (frame != 1) r.resolve_changed(inc.data());  // frame 1: iteration 0's cast and the next in one resolve
    int it = 0;
    while (!r.frame_complete()) {
      ASSERT_LT(it, 64);
      std::vector<int> blocks;
      for (int b = (it + frame) % 3; b < r.grid().block_count(); b += 1 + (it + frame) % 2) blocks.push_back(b);
      if (it == 2 && !blocks.empty()) {
        const int once = blocks.front(), before = r.grid().level(once);
        blocks.push_back(once);
        r.advance(blocks, 0);
        ASSERT_EQ(r.grid().level(once), std::min(before + 1, int(kMaxLevel)));
      } else {
        r.advance(blocks, 0);
      }
      ++it;
      if (frame == 2 && it % 3 != 0 && !r.frame_complete()) continue;  // several casts, one resolve
      r.resolve_changed(inc.data());
      r.resolve(ref.data());
      ASSERT_EQ(inc, ref) << "frame " << frame << " iteration " << it;
    }
    ASSERT_GT(it, 7);
  }
}

// Levels 5 and 6 against the CPU reference: the mean of ray passes {0} and
// {0, 2} (docs/design/codec.md), and level 7 (all four) for comparison.
// Measured (llvmpipe, this scene, 48x32): PSNR inf, max diff 0 at levels 5, 6
// and 7; bound device_tolerance (llvmpipe: max diff 1).
TEST_F(RaycasterTest, PassLevelsMatchTheMeanOfTheReferencePasses) {
  const Volume vol = analytic_volume();
  const TransferFunction tf = test_tf();
  const Scene scene = test_scene();
  ProgressiveRenderer r;
  r.raycaster().set_gradient_budget(0);  // the CPU reference differences on the fly
  r.set_volume(vol);
  r.set_transfer_function(tf);
  const int w = 48, h = 32;
  r.resize(w, h);
  std::vector<uint8_t> img(static_cast<size_t>(w) * h * 4);
  for (int level : {5, 6, 7}) {
    refine_to(r, scene, std::vector<int>(r.grid().block_count(), level));
    ASSERT_EQ(r.grid().min_level(), level);
    r.resolve(img.data());
    const auto cpu = reference_render_passes(vol, tf, scene, w, h, level_pass_mask(level));
    const ImageDiff d = compare(img, cpu);
    std::printf("level %d: PSNR %.2f dB vs the CPU passes, max diff %d, %zu of %zu channels off by more than 3\n",
                level, d.psnr, d.max_diff, d.off, d.channels);
    expect_close(d, tolerance_, "level " + std::to_string(level));
    // And the levels differ from each other (the oracle can tell them apart).
    if (level < 7) {
      EXPECT_LT(psnr_rgb(img, reference_render(vol, tf, scene, w, h)), 60.0) << "level " << level;
    }
  }
}

// Levels 0..4 against an independent sparse-DCT solve (sparse_dct_oracle.h)
// of the CPU reference's pass-0 samples, per premultiplied RGBA channel,
// composited over the background as the resolve does.
TEST_F(RaycasterTest, SparseLevelsMatchAnIndependentReconstruction) {
  const Volume vol = analytic_volume();
  const TransferFunction tf = test_tf();
  const Scene scene = test_scene();
  ProgressiveRenderer r;
  r.raycaster().set_gradient_budget(0);  // the CPU reference differences on the fly
  r.set_volume(vol);
  r.set_transfer_function(tf);
  const int w = 48, h = 32, bx = w / 8;
  r.resize(w, h);
  const auto passes = reference_passes(vol, tf, scene, w, h);
  const auto &order = level_pixel_order();
  std::vector<uint8_t> img(static_cast<size_t>(w) * h * 4), cpu(img.size());
  for (int level = 0; level < kFirstFullLevel; ++level) {
    refine_to(r, scene, std::vector<int>(r.grid().block_count(), level));
    ASSERT_EQ(r.grid().min_level(), level);
    r.resolve(img.data());
    const int n = level_sample_count(level);
    for (int b = 0; b < r.grid().block_count(); ++b) {
      const int x0 = (b % bx) * 8, y0 = (b / bx) * 8;
      std::array<std::array<double, 64>, 4> rec;
      for (int c = 0; c < 4; ++c) {
        Eigen::VectorXd s(n);
        for (int i = 0; i < n; ++i)
          s(i) = passes[(static_cast<size_t>(y0 + order[i] / 8) * w + x0 + order[i] % 8) * 4][c];
        rec[c] = oracle::reconstruct(level, s);
      }
      for (int q = 0; q < 64; ++q)
        composite_rgba8(glm::dvec4(rec[0][q], rec[1][q], rec[2][q], rec[3][q]), scene,
                        &cpu[(static_cast<size_t>(y0 + q / 8) * w + x0 + q % 8) * 4]);
    }
    const ImageDiff d = compare(img, cpu);
    std::printf(
        "level %d: PSNR %.2f dB vs the independent reconstruction, max diff %d, "
        "%zu of %zu channels off by more than 3\n",
        level, d.psnr, d.max_diff, d.off, d.channels);
    // Measured (llvmpipe): PSNR inf, max diff 0 at every level 0..4; bound
    // device_tolerance (llvmpipe: max diff 1).
    expect_close(d, tolerance_, "level " + std::to_string(level));
  }
}

// Levels 0..4 against the decoder: the renderer shows what an unquantized
// transmission shows (docs/design/codec.md).  The samples-only resolve (what
// balanceenc reads) encoded as a key frame at the smallest alpha and decoded
// equals the full resolve up to the codec's 8-bit YCbCr rounding and the
// quantization at alpha 0.02 (steps 1 for the low frequencies).
TEST_F(RaycasterTest, SparseLevelsMatchTheDecoderAtTheSmallestAlpha) {
  const Volume vol = analytic_volume();
  ProgressiveRenderer r;
  r.set_volume(vol);
  r.set_transfer_function(test_tf());
  const Scene scene = test_scene();
  const int w = 48, h = 32;
  r.resize(w, h);
  std::vector<int> target(r.grid().block_count());
  for (int b = 0; b < r.grid().block_count(); ++b) target[b] = (b * 3 + b / 6) % 5;  // levels 0..4, mixed
  for (int pass = 0; pass < 2; ++pass) {
    // Pass 0: mixed levels; pass 1: every block at level 4 (most pixels reconstructed).
    if (pass == 1) std::fill(target.begin(), target.end(), 4);
    refine_to(r, scene, target);
    std::vector<uint8_t> full(static_cast<size_t>(w) * h * 4), samples(full.size()), decoded(full.size());
    r.set_samples_only(false);
    r.resolve(full.data());
    r.set_samples_only(true);
    r.resolve(samples.data());
    r.set_samples_only(false);
    std::vector<uint8_t> levels(r.grid().block_count());
    for (int b = 0; b < r.grid().block_count(); ++b) levels[b] = static_cast<uint8_t>(r.grid().level(b));
    Encoder enc(w, h);
    Decoder dec;
    std::vector<uint8_t> bits;
    enc.encode(samples.data(), w * 4, levels.data(), kAlphaMin, true, bits);
    dec.decode(bits.data(), bits.size(), decoded.data(), w * 4);
    ASSERT_EQ(dec.levels(), levels);
    const ImageDiff d = compare(full, decoded);
    std::printf(
        "%s: decoder at alpha %.2f vs the renderer: PSNR %.2f dB, max diff %d, "
        "%zu of %zu channels off by more than 3\n",
        pass ? "level 4" : "levels 0..4", kAlphaMin, d.psnr, d.max_diff, d.off, d.channels);
    // Measured (llvmpipe): 53.7 dB, max diff 7, 4 of 4608 channels more than 3
    // apart (mixed levels); 52.2 dB, max diff 7, 8 of 4608 (all at level 4).
    // The largest differences are where the reconstructed opacity overshoots
    // 1: the resolve clamps it before compositing over the background, the
    // decoder reconstructs the composited samples (up to 0.2 x 255 x the
    // overshoot on this background).  Bounds: >= 50 dB (1.6x the measured
    // squared error at most), max diff <= 10, <= 0.5 % of the channels more
    // than 3 apart.  A planted wrong basis gave 42.2 / 43.9 dB, max diff 64 / 34
    // (docs/dev/testing.md).
    EXPECT_GE(d.psnr, 50.0);
    EXPECT_LE(d.max_diff, 10);
    EXPECT_LE(d.off, d.channels / 200);
  }
}

TEST_F(RaycasterTest, RayBudgetIsRespected) {
  ProgressiveRenderer r;
  r.set_volume(analytic_volume());
  r.set_transfer_function(test_tf());
  r.resize(64, 64);
  r.begin_frame(test_scene());
  EXPECT_EQ(r.advance({}, 0).rays, 64u);  // level 0: one ray per block
  // Level 1 needs 3 rays a block: a budget of 10 advances three blocks.
  const IterationStats s = r.advance({5, 7, 9, 11, 13}, 10);
  EXPECT_EQ(s.blocks_advanced, 3);
  EXPECT_EQ(s.rays, 9u);
  EXPECT_EQ(r.grid().level(5), 1);
  EXPECT_EQ(r.grid().level(11), 0);
}

TEST_F(RaycasterTest, EmptyAndOpaqueVolumesStayFinite) {
  Volume v;
  v.nx = v.ny = v.nz = 4;
  v.data.assign(64, 0.0f);
  finalize_volume(v);
  for (float value : {0.0f, 1.0f}) {
    std::fill(v.data.begin(), v.data.end(), value);
    ProgressiveRenderer r;
    r.set_volume(v);
    r.set_transfer_function(tf_from_points({{0.0f, {0, 0, 0, 0}}, {1.0f, {1, 1, 1, 1}}}, "ramp"));
    Scene s = test_scene();
    s.window_low = 0.0f;
    s.window_high = 1.0f;
    const auto img = render(r, s, true, nullptr, 16, 16);
    // Centre pixel: background for the empty volume, white for the opaque one.
    const uint8_t *c = &img[(8 * 16 + 8) * 4];
    if (value == 0.0f)
      EXPECT_EQ(c[2], 51);
    else
      EXPECT_EQ(c[0], 255);
  }
}

TEST(Reconstruction, InterpolatesTheSamples) {
  const auto &order = level_pixel_order();
  for (int l = 0; l < 5; ++l) {
    const int n = level_sample_count(l);
    const auto r = reconstruction_matrix(l);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) EXPECT_NEAR(r[order[i] * n + j], i == j ? 1.0 : 0.0, 1e-5) << "level " << l;
    // A constant block reconstructs as the constant.
    for (int q = 0; q < 64; ++q) {
      double sum = 0;
      for (int j = 0; j < n; ++j) sum += r[q * n + j];
      EXPECT_NEAR(sum, 1.0, 1e-5);
    }
  }
}

// The reconstruction matrices against the independent solve of
// sparse_dct_oracle.h on random samples, and the codec's sparse DCT
// coefficients against the same solve: a wrong basis, sample set or frequency
// anywhere in render/ or codec/ shows here (InterpolatesTheSamples accepts
// any interpolating matrix).  Measured: largest difference 8.6e-8 (pixels) and
// 8e-7 (coefficients, which reach about 8 for samples in [0, 1]), float
// rounding; bounds 1e-5 and 8e-5 (100x: float32 matrices on other compilers).
TEST(Reconstruction, MatchesAnIndependentSparseDctSolve) {
  const auto &order = level_pixel_order();
  std::mt19937 rng(13);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  double worst_pixel = 0.0, worst_coef = 0.0;
  for (int l = 0; l < kFirstFullLevel; ++l) {
    const int n = level_sample_count(l);
    // The documented sample sets.
    EXPECT_EQ(std::set<int>(order.begin(), order.begin() + n), oracle::documented_samples(l)) << "level " << l;
    const auto r = reconstruction_matrix(l);
    ASSERT_EQ(r.size(), static_cast<size_t>(64) * n);
    for (int trial = 0; trial < 20; ++trial) {
      Eigen::VectorXd s(n);
      std::vector<float> sf(n), coef(n);
      for (int i = 0; i < n; ++i) sf[i] = static_cast<float>(s(i) = u01(rng));
      const auto expected = oracle::reconstruct(l, s);
      for (int q = 0; q < 64; ++q) {
        double got = 0.0;
        for (int i = 0; i < n; ++i) got += r[q * n + i] * s(i);
        worst_pixel = std::max(worst_pixel, std::abs(got - expected[q]));
        ASSERT_NEAR(got, expected[q], 1e-5) << "level " << l << " pixel " << q;
      }
      const Eigen::VectorXd f = oracle::sparse_coefficients(l, s);
      SparseDct::get().forward(l, sf.data(), coef.data());
      for (int k = 0; k < n; ++k) {
        worst_coef = std::max(worst_coef, std::abs(coef[k] - f(k)));
        ASSERT_NEAR(coef[k], f(k), 8e-5) << "level " << l << " frequency " << k;
      }
    }
  }
  std::printf("largest difference from the independent solve: %.2g (pixels), %.2g (coefficients)\n", worst_pixel,
              worst_coef);
}

TEST(ShaderVariants, PayOnlyForUsedEffects) {
  RenderFeatures none;
  none.shading = false;
  const std::string plain = Raycaster::variant_source(none);
  EXPECT_EQ(plain.find("u_voxel"), std::string::npos);  // no gradient fetch
  EXPECT_EQ(plain.find("u_clip"), std::string::npos);
  EXPECT_EQ(plain.find("5bd1e995"), std::string::npos);  // no jitter hash
  RenderFeatures all;
  all.shading = all.clip = all.jitter = true;
  const std::string full = Raycaster::variant_source(all);
  EXPECT_NE(full.find("u_voxel"), std::string::npos);
  EXPECT_NE(full.find("u_clip_lo"), std::string::npos);
  EXPECT_NE(full.find("5bd1e995"), std::string::npos);
}

}  // namespace

// The thread-specific values this thread holds (pthread keys with a value):
// libglvnd's EGL thread state is one, and with it its thread-exit destructor.
std::set<pthread_key_t> thread_values() {
  std::set<pthread_key_t> out;
  for (pthread_key_t k = 0; k < PTHREAD_KEYS_MAX; ++k)
    if (pthread_getspecific(k) != nullptr) out.insert(k);
  return out;
}

// A thread that makes, uses and destroys a context holds no more thread values
// than before (egl_context.cpp: the destructor releases the EGL state after
// eglDestroyContext, which made it again): a gst-rtsp-server pool thread that
// ended a media's volraysrc and exited during the process's exit handlers
// crashed in libglvnd's thread-exit destructor.
TEST_F(RaycasterTest, DestroyingAContextReleasesTheThreadsEglState) {
  std::set<pthread_key_t> before, after;
  bool made = false;
  std::thread t([&] {
    before = thread_values();
    {
      EglContext c(-1);
      EglContext::ScopedCurrent in(c);
      made = eglGetCurrentContext() != EGL_NO_CONTEXT;
    }
    after = thread_values();
  });
  t.join();
  EXPECT_TRUE(made);
  EXPECT_EQ(before, after);
}

// A thread that leaves a ScopedCurrent keeps no EGL thread state (egl_context.cpp,
// unbind_thread): a pool thread exiting during the process's exit handlers
// crashed in libglvnd's thread-state destructor.  eglQueryAPI() is back at its
// initial EGL_OPENGL_ES_API only when the state was released.
TEST_F(RaycasterTest, LeavingAScopeReleasesTheThreadsEglState) {
  current_.reset();  // the context is free for the thread below
  bool inside = false;
  EGLContext after = EGL_NO_CONTEXT;
  EGLenum api = 0;
  std::thread t([&] {
    eglBindAPI(EGL_OPENGL_API);
    {
      EglContext::ScopedCurrent in(*egl_);
      inside = eglGetCurrentContext() != EGL_NO_CONTEXT;
    }
    after = eglGetCurrentContext();
    api = eglQueryAPI();
  });
  t.join();
  EXPECT_TRUE(inside);
  EXPECT_EQ(after, EGL_NO_CONTEXT);
  EXPECT_EQ(api, static_cast<EGLenum>(EGL_OPENGL_ES_API));
  current_ = std::make_unique<EglContext::ScopedCurrent>(*egl_);
}
