// SPDX-License-Identifier: LGPL-2.1-or-later
// Empty-space skipping and precomputed gradients: the min/max grid, the
// occupancy and the distance map against brute force, the gradient rule, and
// the GL renderer with skipping on against off (the same image, byte for byte,
// at every level) and with the gradient volume against differences on the fly.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <memory>
#include <random>

#include "reference_raycaster.h"
#include "egl_test.h"
#include "render/egl_context.h"
#include "render/empty_space.h"
#include "render/gradient_volume.h"
#include "render/io/transfer_function.h"
#include "render/io/volume.h"
#include "render/renderer.h"

using namespace balance;
using balance::testing::dense_tf;
using balance::testing::psnr_rgb;
using balance::testing::sparse_tf;

namespace {

// A blob in the middle of a box of air with faint noise, on an anisotropic
// grid that is no multiple of the cell size: much empty space for a sparse
// transfer function.
Volume blob_volume(bool with_nan = false) {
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
        const double r2 = fx * fx + 1.5 * fy * fy + fz * fz;  // half-width about 0.2 of the box
        v.data[(static_cast<size_t>(z) * v.ny + y) * v.nx + x] =
            static_cast<float>(100.0 * std::exp(-r2 / 0.06)) + noise(rng);
      }
  if (with_nan) {
    // NaN voxels in the air (they sample as NaN) and one in the blob.
    v.data[(static_cast<size_t>(3) * v.ny + 4) * v.nx + 5] = std::nanf("");
    v.data[(static_cast<size_t>(15) * v.ny + 25) * v.nx + 30] = std::nanf("");
    v.data[(static_cast<size_t>(10) * v.ny + 14) * v.nx + 20] = std::nanf("");
  }
  v.min_value = 0.0f;
  v.max_value = 103.0f;
  v.window_low = 0.0f;
  v.window_high = 100.0f;
  return v;
}

Scene skip_scene() {
  Scene s;
  s.camera.azimuth = 40.0;
  s.camera.elevation = 25.0;
  s.camera.distance = 2.0;
  s.window_low = 0.0f;
  s.window_high = 100.0f;
  s.step_voxels = 0.5;
  s.background = glm::vec3(0.1f, 0.1f, 0.2f);
  return s;
}

}  // namespace

// The grid's ranges are those of the voxels a sample in the cell can touch:
// brute force over voxels k B .. k B + B per axis (clamped), NaN as +-inf.
TEST(EmptySpace, MinMaxGridCoversTheVoxelsACellsSamplesTouch) {
  const Volume v = blob_volume(true);
  const MinMaxGrid g = build_min_max_grid(v, 8);
  ASSERT_EQ(g.cells, glm::ivec3(5, 4, 3));
  for (int cz = 0; cz < g.cells.z; ++cz)
    for (int cy = 0; cy < g.cells.y; ++cy)
      for (int cx = 0; cx < g.cells.x; ++cx) {
        float lo = INFINITY, hi = -INFINITY;
        for (int z = cz * 8; z <= std::min(cz * 8 + 8, v.nz - 1); ++z)
          for (int y = cy * 8; y <= std::min(cy * 8 + 8, v.ny - 1); ++y)
            for (int x = cx * 8; x <= std::min(cx * 8 + 8, v.nx - 1); ++x) {
              const float s = v.at(x, y, z);
              lo = std::isnan(s) ? -INFINITY : std::min(lo, s);
              hi = std::isnan(s) ? INFINITY : std::max(hi, s);
              if (std::isnan(s)) break;
            }
        const size_t i = (static_cast<size_t>(cz) * g.cells.y + cy) * g.cells.x + cx;
        if (std::isinf(lo) && lo < 0) {
          EXPECT_EQ(g.lo[i], -INFINITY);
          EXPECT_EQ(g.hi[i], INFINITY);
        } else {
          EXPECT_EQ(g.lo[i], lo) << cx << " " << cy << " " << cz;
          EXPECT_EQ(g.hi[i], hi) << cx << " " << cy << " " << cz;
        }
      }
}

TEST(EmptySpace, OccupancyFollowsTheTransferFunctionAndWindow) {
  MinMaxGrid g;
  g.cells = glm::ivec3(5, 1, 1);
  g.lo = {0.0f, 10.0f, 24.0f, 30.0f, -INFINITY};
  g.hi = {5.0f, 20.0f, 26.0f, 90.0f, INFINITY};
  const TransferFunction tf = sparse_tf();  // entries up to 0.25 * 255 = 63.75 have opacity 0
  EXPECT_EQ(cell_occupancy(g, tf, 0.0f, 100.0f), (std::vector<uint8_t>{0, 0, 1, 1, 1}));
  // A narrower window moves the threshold to value 5: everything but the first cell.
  EXPECT_EQ(cell_occupancy(g, tf, 0.0f, 20.0f), (std::vector<uint8_t>{1, 1, 1, 1, 1}));
  EXPECT_EQ(cell_occupancy(g, tf, 0.0f, 40.0f), (std::vector<uint8_t>{0, 1, 1, 1, 1}));
  TransferFunction none = tf;
  for (auto &e : none.table) e.a = 0.0f;
  EXPECT_EQ(cell_occupancy(g, none, 0.0f, 100.0f), (std::vector<uint8_t>(5, 0)));  // NaN cell too
  // Range maxima against brute force.
  const OpacityRangeMax range(dense_tf());
  for (int i0 = 0; i0 < 256; i0 += 7)
    for (int i1 = i0; i1 < 256; i1 += 5) {
      float m = 0.0f;
      for (int i = i0; i <= i1; ++i) m = std::max(m, dense_tf().table[i].a);
      EXPECT_EQ(range.max(i0, i1), m);
    }
}

TEST(EmptySpace, DistanceMapIsTheChebyshevDistanceToAnOccupiedCell) {
  const glm::ivec3 c(9, 7, 5);
  std::vector<uint8_t> occ(static_cast<size_t>(c.x) * c.y * c.z, 0);
  std::mt19937 rng(3);
  for (int k = 0; k < 4; ++k) occ[rng() % occ.size()] = 1;
  const std::vector<uint8_t> d = cell_distance_map(occ, c);
  for (int z = 0; z < c.z; ++z)
    for (int y = 0; y < c.y; ++y)
      for (int x = 0; x < c.x; ++x) {
        int best = kSkipDistanceCap;
        for (int qz = 0; qz < c.z; ++qz)
          for (int qy = 0; qy < c.y; ++qy)
            for (int qx = 0; qx < c.x; ++qx)
              if (occ[(static_cast<size_t>(qz) * c.y + qy) * c.x + qx])
                best = std::min(best, std::max({std::abs(x - qx), std::abs(y - qy), std::abs(z - qz)}));
        EXPECT_EQ(d[(static_cast<size_t>(z) * c.y + y) * c.x + x], best);
      }
  EXPECT_EQ(cell_distance_map(std::vector<uint8_t>(occ.size(), 0), c),
            std::vector<uint8_t>(occ.size(), kSkipDistanceCap));
}

TEST(EmptySpace, OccupiedBoxIsTheSmallestBoxOfTheOccupiedCells) {
  const glm::ivec3 c(9, 7, 5);
  std::vector<uint8_t> occ(static_cast<size_t>(c.x) * c.y * c.z, 0);
  EXPECT_TRUE(occupied_cell_box(occ, c).empty());
  auto at = [&](int x, int y, int z) -> uint8_t & { return occ[(static_cast<size_t>(z) * c.y + y) * c.x + x]; };
  at(3, 2, 1) = 1;
  CellBox b = occupied_cell_box(occ, c);
  EXPECT_FALSE(b.empty());
  EXPECT_EQ(b.lo, glm::ivec3(3, 2, 1));
  EXPECT_EQ(b.hi, glm::ivec3(4, 3, 2));
  at(8, 0, 4) = 1;
  b = occupied_cell_box(occ, c);
  EXPECT_EQ(b.lo, glm::ivec3(3, 0, 1));
  EXPECT_EQ(b.hi, glm::ivec3(9, 3, 5));
}

TEST(EmptySpace, CellsOfFourUpTo256Cubed) {
  EXPECT_EQ(skip_cell_voxels_for(glm::ivec3(256, 256, 256)), 4);
  EXPECT_EQ(skip_cell_voxels_for(glm::ivec3(37, 30, 21)), 4);
  EXPECT_EQ(skip_cell_voxels_for(glm::ivec3(257, 256, 256)), 8);
  EXPECT_EQ(skip_cell_voxels_for(glm::ivec3(512, 512, 512)), 8);
}

TEST(GradientVolume, TheRuleIsEightBytesPerVoxelWithinTheBudget) {
  EXPECT_TRUE(gradient_volume_fits(glm::ivec3(406, 406, 406), kDefaultGradientBudget));   // 510.6 MiB
  EXPECT_FALSE(gradient_volume_fits(glm::ivec3(407, 407, 407), kDefaultGradientBudget));  // 514.4 MiB
  EXPECT_TRUE(gradient_volume_fits(glm::ivec3(301, 370, 316), kDefaultGradientBudget));   // the MRI of render.md
  EXPECT_TRUE(gradient_volume_fits(glm::ivec3(16, 16, 16), 16 * 16 * 16 * 8));
  EXPECT_FALSE(gradient_volume_fits(glm::ivec3(16, 16, 16), 16 * 16 * 16 * 8 - 1));
  EXPECT_FALSE(gradient_volume_fits(glm::ivec3(16, 16, 16), 0));
  EXPECT_FALSE(gradient_volume_fits(glm::ivec3(0, 16, 16), kDefaultGradientBudget));
}

class FastPathTest : public balance::testing::EglTest {
 protected:
  // The image at every level 0..7 of uniform refinement, and the samples taken.
  static std::vector<std::vector<uint8_t>> levels(ProgressiveRenderer &r, const Scene &scene, uint64_t *samples) {
    std::vector<std::vector<uint8_t>> out;
    r.begin_frame(scene);
    uint64_t n = r.advance({}, 0).samples;
    for (int level = 0; level <= 7; ++level) {
      out.emplace_back(static_cast<size_t>(r.grid().width()) * r.grid().height() * 4);
      r.resolve(out.back().data());
      if (level < 7) n += r.advance_uniform(0).samples;
    }
    if (samples) *samples = n;
    return out;
  }
};

// Skipping leaves out only samples of opacity 0: every level's image is the
// same byte for byte, with shading, jitter, a clip box and NaN voxels, over
// cells of 4 and of 8 voxels, while fewer samples are taken.
TEST_F(FastPathTest, SkippingChangesNoPixelAtAnyLevel) {
  for (int variant = 0; variant < 6; ++variant) {
    const Volume vol = blob_volume(variant == 4);
    Scene scene = skip_scene();
    scene.features.shading = variant != 0;
    scene.features.jitter = variant == 2 || variant == 4;
    scene.features.clip = variant == 3;
    scene.clip_lo = glm::vec3(0.1f, 0.0f, 0.2f);
    scene.clip_hi = glm::vec3(0.8f, 0.6f, 1.0f);
    ProgressiveRenderer on, off;
    for (ProgressiveRenderer *r : {&on, &off}) {
      r->set_volume(vol);
      r->set_transfer_function(sparse_tf());
      r->resize(45, 38);
    }
    off.raycaster().set_skipping(false);
    if (variant == 5) {  // cells of 8 voxels (this volume's own are 4) with every effect
      on.raycaster().set_skip_cell_voxels(8);
      on.set_volume(vol);
      scene.features.jitter = scene.features.clip = true;
    }
    uint64_t n_on = 0, n_off = 0;
    const auto a = levels(on, scene, &n_on);
    const auto b = levels(off, scene, &n_off);
    for (int l = 0; l <= 7; ++l) EXPECT_EQ(a[l], b[l]) << "variant " << variant << " level " << l;
    EXPECT_GT(on.raycaster().skip_map().empty_cells(), 0u);
    EXPECT_EQ(on.raycaster().skip_map().cell_voxels(), variant == 5 ? 8 : 4);
    if (variant != 4) {
      // Rays enter and leave the occupied box inside the volume along x; it
      // reaches the z faces (cells of 4), so the box past a face is used too.
      const CellBox box = on.raycaster().skip_map().occupied_box();
      const glm::ivec3 cells = on.raycaster().skip_map().cells();
      EXPECT_TRUE(box.lo.x > 0 && box.hi.x < cells.x) << "variant " << variant;
      if (variant != 5) {
        EXPECT_TRUE(box.lo.z == 0 || box.hi.z == cells.z) << "variant " << variant;
      }
    }
    EXPECT_LT(n_on, n_off * 3 / 4) << "variant " << variant;
    size_t lit = 0;  // pixels unlike the corner's background
    for (size_t i = 0; i < a[7].size(); i += 4) lit += std::abs(int(a[7][i]) - int(a[7][0])) > 2;
    EXPECT_GT(lit, a[7].size() / 4 / 20) << "variant " << variant << ": the blob is in the image";
    std::printf("variant %d: %zu of %zu pixels lit, %llu of %llu samples taken with skipping\n", variant, lit,
                a[7].size() / 4, static_cast<unsigned long long>(n_on), static_cast<unsigned long long>(n_off));
  }
}

// A transfer function with no opacity anywhere leaves no cell occupied: every
// ray misses the occupied box and takes no sample; the image is the
// background, as without skipping, at every level.
TEST_F(FastPathTest, NoOccupiedCellTakesNoSample) {
  const Volume vol = blob_volume(false);
  TransferFunction clear = sparse_tf();
  for (auto &e : clear.table) e.a = 0.0f;
  Scene scene = skip_scene();
  scene.features.shading = true;
  scene.features.jitter = true;
  ProgressiveRenderer on, off;
  for (ProgressiveRenderer *r : {&on, &off}) {
    r->set_volume(vol);
    r->set_transfer_function(clear);
    r->resize(33, 20);
  }
  off.raycaster().set_skipping(false);
  uint64_t n_on = 1, n_off = 0;
  const auto a = levels(on, scene, &n_on);
  const auto b = levels(off, scene, &n_off);
  for (int l = 0; l <= 7; ++l) EXPECT_EQ(a[l], b[l]) << "level " << l;
  EXPECT_TRUE(on.raycaster().skip_map().occupied_box().empty());
  EXPECT_EQ(n_on, 0u);
  EXPECT_GT(n_off, 0u);
  std::vector<uint8_t> full(a[7].size());
  on.begin_frame(scene);
  EXPECT_EQ(on.refine_within(0.0).samples, 0u);
  on.resolve(full.data());
  EXPECT_EQ(full, a[7]);
}

// The distance map follows the transfer function and the window between
// frames; a dense transfer function leaves no cell to skip.
TEST_F(FastPathTest, SkippingFollowsTransferFunctionAndWindowChanges) {
  const Volume vol = blob_volume();
  ProgressiveRenderer on, off;
  for (ProgressiveRenderer *r : {&on, &off}) {
    r->set_volume(vol);
    r->set_transfer_function(sparse_tf());
    r->resize(40, 32);
  }
  off.raycaster().set_skipping(false);
  Scene scene = skip_scene();
  EXPECT_EQ(levels(on, scene, nullptr), levels(off, scene, nullptr));
  const size_t first = on.raycaster().skip_map().rebuilds();
  EXPECT_EQ(levels(on, scene, nullptr), levels(off, scene, nullptr));
  EXPECT_EQ(on.raycaster().skip_map().rebuilds(), first) << "same TF and window: no rebuild";
  const size_t empty_wide = on.raycaster().skip_map().empty_cells();
  scene.window_high = 30.0f;  // most of the noise now above a quarter of the window
  EXPECT_EQ(levels(on, scene, nullptr), levels(off, scene, nullptr));
  EXPECT_LT(on.raycaster().skip_map().empty_cells(), empty_wide);
  EXPECT_EQ(on.raycaster().skip_map().rebuilds(), first + 1);
  for (ProgressiveRenderer *r : {&on, &off}) r->set_transfer_function(dense_tf());
  uint64_t n_on = 0, n_off = 0;
  EXPECT_EQ(levels(on, scene, &n_on), levels(off, scene, &n_off));
  EXPECT_EQ(on.raycaster().skip_map().empty_cells(), 0u);
  EXPECT_EQ(n_on, n_off);
}

// The gradient volume shades as the differences on the fly do, up to its
// half-float rounding and the half voxel at the faces where the two clamp
// differently: PSNR >= 45 dB at every level.  It exists only once a shaded
// scene was cast and only within the budget.
TEST_F(FastPathTest, GradientVolumeShadesLikeDifferencesOnTheFly) {
  const Volume vol = blob_volume();
  ProgressiveRenderer pre, fly;
  for (ProgressiveRenderer *r : {&pre, &fly}) {
    r->set_volume(vol);
    r->set_transfer_function(dense_tf());
    r->resize(45, 38);
  }
  fly.raycaster().set_gradient_budget(0);
  Scene scene = skip_scene();
  scene.features.shading = false;
  levels(pre, scene, nullptr);
  EXPECT_FALSE(pre.raycaster().has_gradient_volume()) << "shading off: no gradient volume";
  scene.features.shading = true;
  const auto a = levels(pre, scene, nullptr);
  const auto b = levels(fly, scene, nullptr);
  EXPECT_TRUE(pre.raycaster().has_gradient_volume());
  EXPECT_FALSE(fly.raycaster().has_gradient_volume());
  for (int l = 0; l <= 7; ++l) {
    const double p = psnr_rgb(a[l], b[l]);
    EXPECT_GE(p, 45.0) << "level " << l;
    if (l == 7) std::printf("gradient volume vs on the fly, level 7: PSNR %.1f dB\n", p);
  }
  pre.raycaster().set_gradient_budget(vol.voxel_count() * kGradientBytesPerVoxel - 1);
  EXPECT_FALSE(pre.raycaster().has_gradient_volume()) << "over the budget: on the fly";
  EXPECT_EQ(levels(pre, scene, nullptr), b);
}

// The scene picks the variant: with shading off neither gradient stage
// exists, with the gradient volume no differences are taken, without
// skipping no cell lookup; the opacity correction squares where the pass step
// is a power of two voxels.
TEST(FastPathVariants, TheSceneChoosesTheStages) {
  RenderFeatures shaded, flat;
  flat.shading = false;
  const std::string none = Raycaster::variant_source(flat, false, true, true);
  EXPECT_EQ(none.find("u_gradient"), std::string::npos);
  EXPECT_EQ(none.find("u_voxel;"), std::string::npos);
  EXPECT_NE(none.find("u_cell_distance"), std::string::npos);
  const std::string volume = Raycaster::variant_source(shaded, false, false, true);
  EXPECT_NE(volume.find("u_gradient"), std::string::npos);
  EXPECT_EQ(volume.find("u_voxel;"), std::string::npos);
  EXPECT_EQ(volume.find("u_cell_distance"), std::string::npos);
  const std::string fly = Raycaster::variant_source(shaded, false, false, false);
  EXPECT_EQ(fly.find("u_gradient"), std::string::npos);
  EXPECT_NE(fly.find("u_voxel;"), std::string::npos);
  EXPECT_EQ(Raycaster::pass_squarings(0.5), 1);
  EXPECT_EQ(Raycaster::pass_squarings(0.25), 0);
  EXPECT_EQ(Raycaster::pass_squarings(1.0), 2);
  EXPECT_EQ(Raycaster::pass_squarings(2.0), 3);
  EXPECT_EQ(Raycaster::pass_squarings(0.3), -1);
  EXPECT_NE(Raycaster::variant_source(shaded, false, false, false, 1).find("#define PASS_SQUARINGS 1"),
            std::string::npos);
  EXPECT_EQ(Raycaster::variant_source(shaded).find("#define PASS_SQUARINGS"), std::string::npos);
}

// A step that is no power of two (pow) and one that is (squaring) both match
// the CPU reference, which uses pow in double.
TEST_F(FastPathTest, OpacityCorrectionBySquaringMatchesPow) {
  const Volume vol = blob_volume();
  for (double step : {0.5, 0.3, 1.0}) {
    Scene scene = skip_scene();
    scene.step_voxels = step;
    scene.features.shading = false;
    ProgressiveRenderer squared, plain;
    for (ProgressiveRenderer *r : {&squared, &plain}) {
      r->set_volume(vol);
      r->set_transfer_function(dense_tf());
      r->resize(32, 24);
    }
    plain.raycaster().set_power_by_squaring(false);
    const auto a = levels(squared, scene, nullptr)[7];
    const auto b = levels(plain, scene, nullptr)[7];
    const auto ref = balance::testing::reference_render(vol, dense_tf(), scene, 32, 24);
    int worst = 0;
    for (size_t i = 0; i < a.size(); ++i) {
      worst = std::max(worst, std::abs(int(a[i]) - int(b[i])));
      EXPECT_LE(std::abs(int(a[i]) - int(ref[i])), 1) << "step " << step;
    }
    EXPECT_LE(worst, 1) << "step " << step;
  }
}

// The R16F volume texture (a measurement knob) holds integer-valued voxels
// exactly, so it renders the R32F image; a volume with other values stays R32F.
TEST_F(FastPathTest, HalfFloatVolumeOnlyWhereExact) {
  Volume vol = blob_volume();
  for (float &v : vol.data) v = std::round(v);
  Scene scene = skip_scene();
  ProgressiveRenderer half, full;
  half.raycaster().set_half_float_volume(true);
  for (ProgressiveRenderer *r : {&half, &full}) {
    r->set_volume(vol);
    r->set_transfer_function(sparse_tf());
    r->resize(32, 24);
  }
  EXPECT_TRUE(half.raycaster().half_float_volume());
  EXPECT_EQ(levels(half, scene, nullptr)[7], levels(full, scene, nullptr)[7]);
  half.set_volume(blob_volume());  // noise is not a half float exactly
  EXPECT_FALSE(half.raycaster().half_float_volume());
}

// A task list of whole pixels (passes 0..3 in a row) is what the raycaster
// casts one invocation per pixel; anything else keeps one per ray pass.
TEST(FastPathVariants, AllPassesListsAreWholePixelsInPassOrder) {
  std::vector<uint32_t> whole;
  for (uint32_t p = 0; p < 4; ++p) whole.push_back(pack_task(3, 5, p));
  for (uint32_t p = 0; p < 4; ++p) whole.push_back(pack_task(4, 5, p));
  EXPECT_TRUE(Raycaster::is_all_passes(whole));
  std::vector<uint32_t> swapped = whole;
  std::swap(swapped[1], swapped[2]);
  EXPECT_FALSE(Raycaster::is_all_passes(swapped));
  EXPECT_FALSE(Raycaster::is_all_passes(std::vector<uint32_t>(whole.begin(), whole.begin() + 3)));
  EXPECT_FALSE(Raycaster::is_all_passes({}));
  BlockGrid grid(20, 12);
  std::vector<uint32_t> tasks;
  EXPECT_EQ(grid.complete(3, tasks), 256u);  // block 3 of 3x2: pixels 0..7, 8..15
  EXPECT_EQ(grid.level(3), 7);
  EXPECT_TRUE(Raycaster::is_all_passes(tasks));
  EXPECT_EQ(grid.complete(3, tasks), 0u) << "a block already refined is left alone";
  EXPECT_NE(std::find(tasks.begin(), tasks.end(), pack_task(7, 8 + 7, 3)), tasks.end());
  std::vector<uint32_t> step;
  grid.advance(0, step);
  EXPECT_FALSE(Raycaster::is_all_passes(step)) << "level 0 is one pass of some pixels";
}

// One invocation per pixel takes the samples of four per ray pass and sums
// them in the same order: the frame-time=0 render (refine_within(0), one cast
// of whole pixels) equals level 7 reached level by level byte for byte, with
// skipping on and off, shading, jitter, a clip box, NaN voxels and early
// termination, and a direct cast of whole pixels equals one per pass.
TEST_F(FastPathTest, AllPassesInOneInvocationChangesNoPixel) {
  for (int variant = 0; variant < 6; ++variant) {
    const Volume vol = blob_volume(variant == 4);
    Scene scene = skip_scene();
    scene.features.shading = variant != 0;
    scene.features.jitter = variant == 2 || variant == 4;
    scene.features.clip = variant == 3;
    scene.clip_lo = glm::vec3(0.1f, 0.0f, 0.2f);
    scene.clip_hi = glm::vec3(0.8f, 0.6f, 1.0f);
    if (variant == 5) scene.termination = 0.3f;  // most rays end early, each pass on its own
    ProgressiveRenderer r;
    r.set_volume(vol);
    r.set_transfer_function(sparse_tf());
    r.resize(45, 38);
    r.raycaster().set_skipping(variant != 1);
    const auto stepwise = levels(r, scene, nullptr);
    const uint64_t before = r.raycaster().all_pass_casts();
    r.begin_frame(scene);
    r.refine_within(0.0);
    EXPECT_TRUE(r.grid().complete());
    EXPECT_EQ(r.raycaster().all_pass_casts(), before + 1) << "variant " << variant;
    EXPECT_TRUE(r.raycaster().cast_wrote_image()) << "the resolve only reads the cast's image back";
    std::vector<uint8_t> full(stepwise[7].size());
    r.resolve(full.data());
    EXPECT_EQ(full, stepwise[7]) << "variant " << variant;

    std::vector<uint32_t> tasks;
    for (uint32_t y = 0; y < 40; ++y)
      for (uint32_t x = 0; x < 48; ++x)
        for (uint32_t p = 0; p < 4; ++p) tasks.push_back(pack_task(x, y, p));
    const std::vector<int8_t> top(static_cast<size_t>(r.grid().block_count()), 7);
    std::vector<uint8_t> merged(full.size()), per_pass(full.size());
    r.begin_frame(scene);
    const CastStats a = r.raycaster().cast(tasks, scene);
    r.raycaster().resolve(top, scene, merged.data());
    EXPECT_TRUE(r.raycaster().cast_wrote_image());
    r.raycaster().set_merge_passes(false);
    const CastStats b = r.raycaster().cast(tasks, scene);
    EXPECT_FALSE(r.raycaster().cast_wrote_image()) << "one invocation per pass: the resolve dispatch makes the image";
    r.raycaster().resolve(top, scene, per_pass.data());
    EXPECT_EQ(merged, per_pass) << "variant " << variant;
    EXPECT_EQ(merged, stepwise[7]) << "variant " << variant;
    if (variant == 1) {
      EXPECT_EQ(a.samples, b.samples) << "without skipping both take every sample";
    }
    // The frame-time=0 render with one invocation per pass (cast_pixels
    // expands its pixels into passes): the same image.
    r.begin_frame(scene);
    r.refine_within(0.0);
    EXPECT_FALSE(r.raycaster().cast_wrote_image());
    r.resolve(per_pass.data());
    EXPECT_EQ(per_pass, stepwise[7]) << "variant " << variant;
  }
}

// The gradient volume carries the value in w where its format holds the
// voxels exactly: one read per shaded sample gives the same image byte for
// byte at every level (and in the frame-time=0 render) as the value read from
// the volume texture; volumes of other values keep the volume texture's read.
TEST_F(FastPathTest, ValueFromTheGradientVolumeChangesNoPixel) {
  Volume vol = blob_volume(true);
  for (float &v : vol.data) v = std::round(v * 4.0f) / 4.0f;  // quarter steps: half floats exactly
  Scene scene = skip_scene();
  scene.features.shading = true;
  scene.features.jitter = true;
  for (int tf = 0; tf < 2; ++tf) {
    ProgressiveRenderer one, two;
    two.raycaster().set_value_in_gradient(false);
    for (ProgressiveRenderer *r : {&one, &two}) {
      r->set_volume(vol);
      r->set_transfer_function(tf ? dense_tf() : sparse_tf());
      r->resize(45, 38);
    }
    const auto a = levels(one, scene, nullptr);
    EXPECT_TRUE(one.raycaster().value_in_gradient_used());
    const auto b = levels(two, scene, nullptr);
    EXPECT_FALSE(two.raycaster().value_in_gradient_used());
    for (int l = 0; l <= 7; ++l) EXPECT_EQ(a[l], b[l]) << "tf " << tf << " level " << l;
    one.begin_frame(scene);
    one.refine_within(0.0);
    std::vector<uint8_t> full(a[7].size());
    one.resolve(full.data());
    EXPECT_EQ(full, b[7]) << "tf " << tf;
  }
  ProgressiveRenderer noisy;
  noisy.set_volume(blob_volume());
  noisy.set_transfer_function(sparse_tf());
  noisy.resize(16, 12);
  levels(noisy, scene, nullptr);
  EXPECT_TRUE(noisy.raycaster().has_gradient_volume());
  EXPECT_FALSE(noisy.raycaster().value_in_gradient_used()) << "noise is not a half float exactly";
}
