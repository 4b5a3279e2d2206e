// SPDX-License-Identifier: LGPL-2.1-or-later
// See bricks.h.
#include "render/bricks.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <numeric>

#include <glm/glm.hpp>

#include "render/egl_context.h"

namespace balance {

size_t brick_byte_cap() {
  if (const char *s = std::getenv("BALANCE_BRICK_BYTES")) {
    char *end = nullptr;
    const unsigned long long v = std::strtoull(s, &end, 10);
    if (end != s && *end == '\0' && v > 0) return static_cast<size_t>(v);
  }
  return kDefaultBrickByteCap;
}

size_t BrickLayout::texels() const {
  size_t n = 0;
  for (const Brick &b : bricks) n += b.texels();
  return n;
}

std::string BrickLayout::describe() const {
  if (bricks.size() <= 1) return "1";
  glm::ivec3 big(0);
  for (const Brick &b : bricks) big = glm::max(big, b.tex_dims);
  return std::to_string(grid.x) + "x" + std::to_string(grid.y) + "x" + std::to_string(grid.z) + " (" +
         std::to_string(big.x) + "x" + std::to_string(big.y) + "x" + std::to_string(big.z) + " texels)";
}

std::vector<int> BrickLayout::order(glm::vec3 eye_voxel) const {
  glm::ivec3 e;
  for (int a = 0; a < 3; ++a) {
    const double i = std::floor(double(eye_voxel[a]) / core[a]);
    e[a] = static_cast<int>(std::clamp(i, 0.0, double(grid[a] - 1)));
  }
  std::vector<int> idx(bricks.size());
  std::iota(idx.begin(), idx.end(), 0);
  auto dist = [&](int i) {
    const glm::ivec3 d = glm::abs(bricks[i].index - e);
    return d.x + d.y + d.z;
  };
  std::stable_sort(idx.begin(), idx.end(), [&](int a, int b) { return dist(a) < dist(b); });
  return idx;
}

BrickLayout plan_bricks(glm::ivec3 dims, int max_edge, size_t max_bytes, size_t texel_bytes) {
  if (dims.x < 1 || dims.y < 1 || dims.z < 1) throw GlError("bricking: volume has no voxels");
  BrickLayout l;
  l.dims = dims;
  auto tex_edge = [&](int a, int count) {
    const int core = (dims[a] + count - 1) / count;
    return count == 1 ? dims[a] : std::min(dims[a], core + 2 * kBrickOverlap);
  };
  auto fits = [&](glm::ivec3 g) {
    size_t bytes = texel_bytes;
    for (int a = 0; a < 3; ++a) {
      if (tex_edge(a, g[a]) > max_edge) return false;
      bytes *= static_cast<size_t>(tex_edge(a, g[a]));
    }
    return bytes <= max_bytes;
  };
  glm::ivec3 g(1);
  while (!fits(g)) {
    // Split the axis whose texture edge is largest, of those a split shrinks.
    int best = -1;
    for (int a = 0; a < 3; ++a)
      if (tex_edge(a, g[a] + 1) < tex_edge(a, g[a]) && (best < 0 || tex_edge(a, g[a]) > tex_edge(best, g[best])))
        best = a;
    if (best < 0 || size_t(g.x) * g.y * g.z >= kMaxBricks)
      throw GlError("volume " + std::to_string(dims.x) + "x" + std::to_string(dims.y) + "x" + std::to_string(dims.z) +
                    " cannot be held: no layout of at most " + std::to_string(kMaxBricks) +
                    " bricks has textures of at most " + std::to_string(max_edge) + " texels per axis and " +
                    std::to_string(max_bytes) + " bytes");
    ++g[best];
  }
  l.grid = g;
  for (int a = 0; a < 3; ++a) l.core[a] = (dims[a] + g[a] - 1) / g[a];
  // Rounding the core up can leave a last brick empty (e.g. 5 voxels in 4):
  // fewer bricks then cover the axis.
  for (int a = 0; a < 3; ++a) l.grid[a] = (dims[a] + l.core[a] - 1) / l.core[a];
  for (int z = 0; z < l.grid.z; ++z)
    for (int y = 0; y < l.grid.y; ++y)
      for (int x = 0; x < l.grid.x; ++x) {
        Brick b;
        b.index = glm::ivec3(x, y, z);
        b.lo = b.index * l.core;
        b.hi = glm::min(b.lo + l.core, dims);
        const int overlap = l.grid == glm::ivec3(1) ? 0 : kBrickOverlap;
        b.tex_lo = glm::max(b.lo - overlap, glm::ivec3(0));
        b.tex_dims = glm::min(b.hi + overlap, dims) - b.tex_lo;
        l.bricks.push_back(b);
      }
  return l;
}

}  // namespace balance
