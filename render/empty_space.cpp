// SPDX-License-Identifier: LGPL-2.1-or-later
// See empty_space.h for the cell layout, the occupancy rule and the distance map.
#include "render/empty_space.h"

#include <glm/common.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

namespace balance {

int skip_cell_voxels_for(glm::ivec3 n) {
  const glm::ivec3 c = (n + 3) / 4;
  return static_cast<size_t>(c.x) * c.y * c.z <= kSkipFineCells ? 4 : kSkipCellVoxels;
}

MinMaxGrid build_min_max_grid(const Volume &v, int b) {
  MinMaxGrid g;
  g.cell_voxels = b;
  const glm::ivec3 n(v.nx, v.ny, v.nz);
  g.cells = (n + b - 1) / b;
  g.lo.assign(static_cast<size_t>(g.cells.x) * g.cells.y * g.cells.z, std::numeric_limits<float>::infinity());
  g.hi.assign(g.lo.size(), -std::numeric_limits<float>::infinity());
  if (v.data.size() != v.voxel_count() || v.data.empty()) return g;
  constexpr float kInf = std::numeric_limits<float>::infinity();
  // Per row of voxels (y, z), each x run of cell kx: voxels kx B .. kx B + B.
  // A voxel row y belongs to the cells ky with ky B <= y <= ky B + B, i.e.
  // ky = y / B and, on a cell boundary, also y / B - 1 (the same along z).
  std::vector<float> rlo(g.cells.x), rhi(g.cells.x);
  for (int z = 0; z < n.z; ++z)
    for (int y = 0; y < n.y; ++y) {
      const float *row = v.data.data() + (static_cast<size_t>(z) * n.y + y) * n.x;
      for (int kx = 0; kx < g.cells.x; ++kx) {
        float lo = kInf, hi = -kInf;
        bool nan = false;
        const int x1 = std::min(kx * b + b, n.x - 1);
        for (int x = kx * b; x <= x1; ++x) {
          const float s = row[x];
          if (std::isnan(s)) nan = true;
          lo = std::min(lo, s);
          hi = std::max(hi, s);
        }
        rlo[kx] = nan ? -kInf : lo;
        rhi[kx] = nan ? kInf : hi;
      }
      const int ky0 = y / b, kz0 = z / b;
      for (int kz = std::max(0, kz0 - (z % b == 0 ? 1 : 0)); kz <= std::min(kz0, g.cells.z - 1); ++kz)
        for (int ky = std::max(0, ky0 - (y % b == 0 ? 1 : 0)); ky <= std::min(ky0, g.cells.y - 1); ++ky) {
          const size_t base = (static_cast<size_t>(kz) * g.cells.y + ky) * g.cells.x;
          for (int kx = 0; kx < g.cells.x; ++kx) {
            g.lo[base + kx] = std::min(g.lo[base + kx], rlo[kx]);
            g.hi[base + kx] = std::max(g.hi[base + kx], rhi[kx]);
          }
        }
    }
  return g;
}

OpacityRangeMax::OpacityRangeMax(const TransferFunction &tf) {
  constexpr int n = kTransferFunctionSize;
  levels_.resize(n);
  for (int i = 0; i < n; ++i) levels_[i] = tf.table[i].a;
  for (int k = 1; (1 << k) <= n; ++k) {
    levels_.resize(static_cast<size_t>(k + 1) * n);
    for (int i = 0; i + (1 << k) <= n; ++i)
      levels_[k * n + i] = std::max(levels_[(k - 1) * n + i], levels_[(k - 1) * n + i + (1 << (k - 1))]);
  }
}

float OpacityRangeMax::max(int i0, int i1) const {
  constexpr int n = kTransferFunctionSize;
  i0 = std::clamp(i0, 0, n - 1);
  i1 = std::clamp(i1, 0, n - 1);
  if (i1 < i0) std::swap(i0, i1);
  int k = 0;
  while ((2 << k) <= i1 - i0 + 1) ++k;
  return std::max(levels_[k * n + i0], levels_[k * n + i1 - (1 << k) + 1]);
}

std::vector<uint8_t> cell_occupancy(const MinMaxGrid &g, const TransferFunction &tf, float low, float high) {
  const OpacityRangeMax range(tf);
  // The renderer's mapping (classify.glsl), in double: u_window.y is 1 / span,
  // or 1e30 for an empty window.
  const float span = high - low;
  const double scale = span > 0.0f ? 1.0 / span : 1e30;
  auto entry = [&](float v) {
    double u = (static_cast<double>(v) - low) * scale;
    u = std::isnan(u) ? 0.0 : std::clamp(u, 0.0, 1.0);
    return static_cast<int>(std::floor(u * 255.0));
  };
  std::vector<uint8_t> occ(g.cell_count());
  for (size_t i = 0; i < occ.size(); ++i) {
    if (!(g.lo[i] <= g.hi[i])) continue;  // no voxel (cannot happen for a filled grid)
    // A NaN range end (a NaN voxel) is +-inf, reaching every entry.
    occ[i] = range.max(entry(g.lo[i]) - 1, entry(g.hi[i]) + 2) > 0.0f;
  }
  return occ;
}

std::vector<uint8_t> cell_distance_map(const std::vector<uint8_t> &occupied, glm::ivec3 c) {
  // Capped at 32 cells (256 voxels): a leap that long is rare and cheap to
  // repeat, and the cap bounds the passes' work per cell.
  constexpr int kCap = kSkipDistanceCap;
  std::vector<int> d(occupied.size());
  for (size_t i = 0; i < d.size(); ++i) d[i] = occupied[i] ? 0 : kCap;
  // One 1-D pass along `axis`: d'(p) = min over q on the line of max(|p - q|, d(q)).
  // After the x, y and z passes d is the L-infinity distance to the nearest
  // occupied cell (the transform is separable for that metric).
  auto pass = [&](int axis) {
    const int len = c[axis];
    const size_t stride = axis == 0 ? 1 : (axis == 1 ? static_cast<size_t>(c.x) : static_cast<size_t>(c.x) * c.y);
    const int o1 = axis == 0 ? c.y : c.x, o2 = axis == 2 ? c.y : c.z;
    for (int a = 0; a < o1; ++a)
      for (int bb = 0; bb < o2; ++bb) {
        size_t start;
        if (axis == 0)
          start = (static_cast<size_t>(bb) * c.y + a) * c.x;
        else if (axis == 1)
          start = static_cast<size_t>(bb) * c.x * c.y + a;
        else
          start = static_cast<size_t>(bb) * c.x + a;
        std::vector<int> in(len), out(len);
        for (int i = 0; i < len; ++i) in[i] = d[start + i * stride];
        // out(p) = min_q max(|p - q|, in(q)): brute force over the capped window.
        for (int p = 0; p < len; ++p) {
          int best = in[p];
          for (int r = 1; r < best && (p - r >= 0 || p + r < len); ++r) {
            if (p - r >= 0) best = std::min(best, std::max(r, in[p - r]));
            if (p + r < len) best = std::min(best, std::max(r, in[p + r]));
          }
          out[p] = best;
        }
        for (int i = 0; i < len; ++i) d[start + i * stride] = out[i];
      }
  };
  pass(0);
  pass(1);
  pass(2);
  std::vector<uint8_t> out(d.size());
  for (size_t i = 0; i < d.size(); ++i) out[i] = static_cast<uint8_t>(std::min(d[i], kCap));
  return out;
}

}  // namespace balance

namespace balance {

CellBox occupied_cell_box(const std::vector<uint8_t> &occupied, glm::ivec3 c) {
  CellBox box{c, glm::ivec3(0)};
  for (int z = 0; z < c.z; ++z)
    for (int y = 0; y < c.y; ++y)
      for (int x = 0; x < c.x; ++x)
        if (occupied[(static_cast<size_t>(z) * c.y + y) * c.x + x]) {
          box.lo = glm::min(box.lo, glm::ivec3(x, y, z));
          box.hi = glm::max(box.hi, glm::ivec3(x + 1, y + 1, z + 1));
        }
  return box;
}

}  // namespace balance
