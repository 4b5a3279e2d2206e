// SPDX-License-Identifier: LGPL-2.1-or-later
// stage: resolve -- one workgroup per 8x8 block turns the ray passes into the
// displayed RGBA8 image.  Levels 5..7: the mean of the block's composited passes.
// Levels 0..4: the sparse samples expanded through the level's reconstruction
// matrix R_l = IDCT * B_l^-1 (the same sparse DCT the codec applies, so the
// source shows what an unquantized transmission would show).
// Built in variants: for the whole image (one workgroup per block, written in
// place) and, with RESOLVE_BLOCK_LIST defined, for listed blocks only (workgroup i
// resolves block_list[u_list_offset + i] into 64 packed pixels at i * 64), so
// that an iteration reads back only the blocks it refined.  With
// RESOLVE_SAMPLES_ONLY, blocks at levels 0..4 show their samples only and the
// other pixels the background: the codec reads nothing else of them, and the
// reconstruction (up to 32 multiply-adds per pixel) is most of the resolve.
layout(local_size_x = 8, local_size_y = 8) in;
layout(std430, binding = 6) readonly buffer Accum { vec4 accum[]; };  // common.glsl's layout
layout(std430, binding = 2) readonly buffer Levels { uint levels[]; };  // per block, 255 = empty
// Per level l < 5: n_l pixel indices, then 64 x n_l matrix rows; offsets below.
layout(std430, binding = 3) readonly buffer Recon { float recon[]; };
layout(std430, binding = 4) writeonly buffer Out { uint out_rgba[]; };
#ifdef RESOLVE_BLOCK_LIST
layout(std430, binding = 5) readonly buffer BlockList { uint block_list[]; };
uniform uint u_list_offset;
#endif
uniform ivec2 u_blocks;
uniform ivec2 u_size;
uniform vec3 u_background;
uniform int u_recon_offset[5];
#ifdef RESOLVE_SAMPLES_ONLY
uniform int u_rank[64];  // a pixel's place in the sample order (codec/block_levels.h)
#endif
const int kCount[5] = int[5](1, 4, 8, 16, 32);
shared vec4 s_samples[32];

void main() {
#ifdef RESOLVE_BLOCK_LIST
  uint index = block_list[u_list_offset + gl_WorkGroupID.x];
  ivec2 blk = ivec2(int(index) % u_blocks.x, int(index) / u_blocks.x);
#else
  ivec2 blk = ivec2(gl_WorkGroupID.xy);
#endif
  ivec2 local = ivec2(gl_LocalInvocationID.xy);
  int li = local.y * 8 + local.x;
  ivec2 px = blk * 8 + local;
  uint block = uint(blk.y * u_blocks.x + blk.x);
  uint level = levels[block];
  uint base = block * 256u;  // the block's pass p, pixel q: base + p * 64 + q
  int n = level < 5u ? kCount[level] : 0;
#ifndef RESOLVE_SAMPLES_ONLY
  // The samples into shared memory (the barrier outside any branch).
  int off = level < 5u ? u_recon_offset[level] : 0;
  if (li < n) {
    int sp = int(recon[off + li]);
    s_samples[li] = accum[base + uint(sp)];
  }
  barrier();
#endif
  vec4 c = vec4(0.0);
  if (level < 5u) {
#ifdef RESOLVE_SAMPLES_ONLY
    if (u_rank[li] < n) c = accum[base + uint(li)];
#else
    int row = off + n + li * n;
    for (int i = 0; i < n; ++i) c += recon[row + i] * s_samples[i];
#endif
  } else if (level <= 7u) {
    c = accum[base + uint(li)];
    if (level >= 6u) c += accum[base + 128u + uint(li)];
    if (level == 7u) c += accum[base + 64u + uint(li)] + accum[base + 192u + uint(li)];
    c *= level == 7u ? 0.25 : (level == 6u ? 0.5 : 1.0);
  }
  vec3 rgb = clamp(c.rgb + (1.0 - clamp(c.a, 0.0, 1.0)) * u_background, 0.0, 1.0);
#ifdef RESOLVE_BLOCK_LIST
  out_rgba[gl_WorkGroupID.x * 64u + uint(li)] = packUnorm4x8(vec4(rgb, 1.0));
#else
  if (px.x < u_size.x && px.y < u_size.y) out_rgba[px.y * u_size.x + px.x] = packUnorm4x8(vec4(rgb, 1.0));
#endif
}
