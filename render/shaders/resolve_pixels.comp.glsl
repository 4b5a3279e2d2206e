// SPDX-License-Identifier: LGPL-2.1-or-later
// stage: resolve_pixels -- the displayed value of listed pixels only, one
// invocation each, for a consumer that reads only the samples of sparse
// blocks (the codec; gst/steering.h "samples-only").  A pixel of a block at
// level 0..5 shows its pass-0 sample (levels 0..4 are sparse: only their
// sample pixels are listed), at levels 6 and 7 the mean of its passes.  An
// iteration lists just the pixels it changed: the new samples of blocks that
// stayed at or below level 5, all 64 pixels of a block that reached 6 or 7.
// Pixels the list leaves out keep what the image had (the background, set
// once per frame), so a level-0 frame costs one invocation per block, not 64.
layout(local_size_x = 64) in;
layout(std430, binding = 6) readonly buffer Accum { vec4 accum[]; };   // common.glsl's layout
layout(std430, binding = 2) readonly buffer Levels { uint levels[]; };  // per block, 255 = empty
layout(std430, binding = 5) readonly buffer Pixels { uint pixels[]; };  // x | y << 15
layout(std430, binding = 4) writeonly buffer Out { uint out_rgba[]; };
uniform ivec2 u_blocks;
uniform vec3 u_background;
uniform uint u_first, u_count;  // this dispatch's range of the list

void main() {
  uint i = u_first + gl_GlobalInvocationID.x;
  if (i >= u_count) return;
  uvec2 p = uvec2(pixels[i] & 0x7fffu, (pixels[i] >> 15) & 0x7fffu);
  uint block = (p.y >> 3) * uint(u_blocks.x) + (p.x >> 3);
  uint base = block * 256u + (p.y & 7u) * 8u + (p.x & 7u);  // pass 0 of the pixel
  uint level = levels[block];
  vec4 c = vec4(0.0);
  if (level <= 5u) {
    c = accum[base];
  } else if (level <= 7u) {
    c = accum[base] + accum[base + 128u];
    if (level == 7u) c += accum[base + 64u] + accum[base + 192u];
    c *= level == 7u ? 0.25 : 0.5;
  }
  vec3 rgb = clamp(c.rgb + (1.0 - clamp(c.a, 0.0, 1.0)) * u_background, 0.0, 1.0);
  out_rgba[i] = packUnorm4x8(vec4(rgb, 1.0));
}
