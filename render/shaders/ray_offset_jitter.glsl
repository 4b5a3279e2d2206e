// SPDX-License-Identifier: LGPL-2.1-or-later
// stage: ray_offset -- a deterministic per-pixel start offset in [0, 1) steps
// (hides wood-grain artifacts; the same pixel always gets the same offset).
float ray_offset(uvec2 pixel) {
  uint h = pixel.x * 1973u + pixel.y * 9277u + 26699u;
  h = (h ^ (h >> 13u)) * 0x5bd1e995u;
  h ^= h >> 15u;
  return float(h & 0xffffu) / 65536.0;
}
