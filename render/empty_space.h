// SPDX-License-Identifier: LGPL-2.1-or-later
// Empty-space skipping, the CPU half: a min/max grid over macro cells of the
// volume and, per transfer function and value window, a distance map of the
// cells the raycaster may leap over (render/shaders/skip_cells.glsl).
//
// Cells.  Continuous voxel coordinates x = tex * n - 0.5 put voxel centres at
// integers.  Cell k along an axis holds the sample positions x in
// [k B, (k + 1) B) (the first cell also x < 0, the last also x beyond; the
// texture clamps there).  Trilinear interpolation at x reads voxels floor(x)
// and floor(x) + 1, so cell k's value range is taken over voxels k B ..
// (k + 1) B inclusive (one voxel of overlap with the next cell), clamped to
// the volume.  A sample's interpolated value is a convex combination of those
// voxels, hence inside [min, max] of its cell.  A cell holding a NaN voxel gets
// the range [-inf, +inf] (never empty while the transfer function has any
// opacity); loaders replace NaN already (docs/user/volumes.md), this covers a
// Volume made by other code.
//
// Occupancy.  The renderer maps value v to u = clamp((v - low) / (high - low),
// 0, 1) and reads the 256-entry table linearly at u * 255, i.e. entries
// floor(u * 255) and the next one.  A cell is empty when every table entry its
// range [min, max] can reach has opacity exactly 0: then each sample in it
// classifies to alpha 0 (a mix of zeros; 1 - pow(1, s) = 0) and contributes
// nothing, so leaving it out changes no pixel.  The entry range is widened by
// one on both sides against float rounding of u.  The largest opacity over an
// entry range is a lookup in a sparse table (range-maximum in O(1)).
//
// Distance map.  Per cell its Chebyshev distance in cells to the nearest
// non-empty cell (0 for a non-empty cell, capped at kSkipDistanceCap): every cell of the
// cube of half-width d - 1 around a cell with distance d is empty, so a ray
// inside it may leap to where it leaves that cube.  Computed with three 1-D
// passes (the L-infinity distance transform is separable).
#pragma once

#include <cstdint>
#include <vector>

#include <glm/vec3.hpp>

#include "render/io/transfer_function.h"
#include "render/io/volume.h"

namespace balance {

constexpr int kSkipCellVoxels = 8;    // B: macro cell edge in voxels, for volumes over kSkipFineCells cells of 4
constexpr int kSkipDistanceCap = 32;  // distance map entries are at most this
constexpr size_t kSkipFineCells = size_t(1) << 18;

// The cell edge for a volume: 4 voxels while that makes at most 2^18 cells
// (up to 256^3 voxels), else kSkipCellVoxels.  Finer cells leave fewer
// transparent samples in occupied cells (a quarter fewer samples than cells of
// 8 on the heads in docs/design/rendering.md, and faster); the cap keeps the
// distance map's rebuild on a transfer function or window change short.
int skip_cell_voxels_for(glm::ivec3 dims);

struct MinMaxGrid {
  int cell_voxels = kSkipCellVoxels;  // B
  glm::ivec3 cells{0};                // ceil(n / B) per axis
  std::vector<float> lo, hi;          // per cell, x fastest
  size_t cell_count() const { return lo.size(); }
};

// Built once per volume (and time step): one pass over (B + 1)^3 voxels per cell.
MinMaxGrid build_min_max_grid(const Volume &volume, int cell_voxels = kSkipCellVoxels);

// The largest opacity of any table entry in [i0, i1] (clamped to 0..255).
class OpacityRangeMax {
 public:
  explicit OpacityRangeMax(const TransferFunction &tf);
  float max(int i0, int i1) const;

 private:
  std::vector<float> levels_;  // levels_[k * 256 + i]: max over [i, i + 2^k)
};

// Per cell 1 when some sample in it can be visible under `tf` and the window.
std::vector<uint8_t> cell_occupancy(const MinMaxGrid &grid, const TransferFunction &tf, float window_low,
                                    float window_high);

// Per cell the Chebyshev distance in cells to the nearest occupied cell, 0 for
// an occupied one, at most kSkipDistanceCap (also where no cell is occupied).
std::vector<uint8_t> cell_distance_map(const std::vector<uint8_t> &occupied, glm::ivec3 cells);

// The cells [lo, hi) per axis that hold every occupied cell, the smallest such
// box; lo >= hi on every axis when no cell is occupied.  A ray enters the
// volume's occupied part no earlier than where it enters this box and leaves it
// no later (skip_cells.glsl's skip_first).
struct CellBox {
  glm::ivec3 lo{0}, hi{0};
  bool empty() const { return hi.x <= lo.x; }
};
CellBox occupied_cell_box(const std::vector<uint8_t> &occupied, glm::ivec3 cells);

}  // namespace balance
