// SPDX-License-Identifier: LGPL-2.1-or-later
// Bricking: a volume larger than one 3D texture may hold (more voxels along an
// axis than GL_MAX_3D_TEXTURE_SIZE, or more bytes than the per-texture cap) is
// cut into bricks, each a texture of its own (render/brick_volume.h), and
// every cast marches the bricks one after another in visibility order
// (render/shaders/ray_scope_brick.glsl).
//
// Geometry, in the voxel coordinate x = tex * n of the whole volume (voxel i
// spans [i, i + 1)): brick b owns the samples whose x lies in its core
// [lo, hi) per axis (the bricks on the volume's faces also those beyond the
// face, which the sampler clamps).  A sample there reads, trilinearly, voxels
// floor(x - 0.5) and the next; a central difference one voxel either side
// reads floor(x - 1.5) .. floor(x + 1.5), and the gradient volume's texels
// there are differences of their neighbours: voxels lo - 2 .. hi + 1.  So each
// brick's texture holds its core and kBrickOverlap = 2 voxels more on each
// side, clamped to the volume: where the volume ends the brick ends too, and
// the sampler's clamp to the brick's edge is the clamp to the volume's.  A
// sample's value and gradient are then the same interpolation of the same
// voxels as in one texture; only the brick's texture coordinate, one
// multiply-add away from the whole volume's, rounds differently (a few ulp of
// the position).
//
// Order: along a ray every axis' brick index moves monotonically away from
// the eye's (clamped) brick, so the Manhattan distance of the bricks a ray
// visits grows strictly; marching the bricks by increasing distance composites
// every ray's bricks front to back, on the same global sample grid.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

namespace balance {

constexpr int kBrickOverlap = 2;
// What one texture may hold by default.  GL has no query for it; Mesa's
// llvmpipe (GL_MAX_3D_TEXTURE_SIZE 2048) refuses a 3D texture of 2 GiB or more
// with its rows padded to 64 bytes (measured: R32F 800^3, 1953 MiB, is made,
// 812^3, 2042 MiB, is not; docs/results/render.md), so half of that leaves room
// for padding and for the rest of the process.
constexpr size_t kDefaultBrickByteCap = size_t(1) << 30;
constexpr size_t kMaxBricks = 4096;

// The per-texture byte cap: BALANCE_BRICK_BYTES from the environment (bytes,
// a number > 0; for tests and machines with other limits) or
// kDefaultBrickByteCap.
size_t brick_byte_cap();

struct Brick {
  glm::ivec3 index{0};      // position in the brick grid
  glm::ivec3 lo{0}, hi{0};  // core voxels [lo, hi)
  glm::ivec3 tex_lo{0};     // the texture's first voxel: lo - kBrickOverlap, clamped
  glm::ivec3 tex_dims{0};   // its texels per axis
  size_t texels() const { return size_t(tex_dims.x) * tex_dims.y * tex_dims.z; }
};

struct BrickLayout {
  glm::ivec3 dims{0};         // the volume's
  glm::ivec3 grid{1};         // bricks per axis
  glm::ivec3 core{0};         // core edge (the last brick of an axis may be shorter)
  std::vector<Brick> bricks;  // x fastest
  size_t count() const { return bricks.size(); }
  size_t texels() const;  // over every brick, overlaps included
  // "1" for one texture, else "2x2x2 (516x516x516 texels)" (the largest brick).
  std::string describe() const;
  // The bricks in front-to-back order for an eye at `eye_voxel` (voxel
  // coordinates x = tex * n; anywhere, inside the volume or not).
  std::vector<int> order(glm::vec3 eye_voxel) const;
};

// The fewest bricks (splitting the axis of the largest texture edge first)
// whose textures have at most `max_edge` texels per axis and at most
// `max_bytes` bytes at `texel_bytes` per texel; one brick, the whole volume
// without overlap, where it fits.  Throws GlError when no layout of at most
// kMaxBricks bricks fits (a volume that cannot be held).
BrickLayout plan_bricks(glm::ivec3 dims, int max_edge, size_t max_bytes, size_t texel_bytes = 4);

}  // namespace balance
