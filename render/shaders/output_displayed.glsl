// SPDX-License-Identifier: LGPL-2.1-or-later
// stage: output_displayed -- a cast that also writes, per task, the value its
// pixel now shows to a consumer that reads only the samples (gst/steering.h
// "samples-only"), so that no resolve pass follows (docs/results/iteration-cost.md):
// the same values as resolve_pixels.comp.glsl, the same operations in the same
// order.  A block advances one level per cast, so at its new level:
//   0..5  the task is the pixel's pass-0 sample: shown as it is;
//   6     the task is pass 2; pass 0 was cast before: their mean;
//   7     passes 1 and 3 are both cast now, by two invocations that may run
//         in any order: each stores its pass, then counts itself in the
//         pixel's `pending` (memoryBarrierBuffer first, so that the store is
//         visible before the count); the second one reads all four passes and
//         writes the mean, resetting the count to 0, the first writes 0.
// A 0 in `shown` (alpha 0: every shown value has alpha 255) means "nothing to
// show for this task".  Every pending count is 0 again when a cast finishes,
// since both passes of a pixel are always in the same cast.
layout(std430, binding = 6) coherent buffer Accum { vec4 accum[]; };
layout(std430, binding = 2) readonly buffer Levels { uint levels[]; };      // per block, after this cast
layout(std430, binding = 4) writeonly buffer Shown { uint shown[]; };       // per task, packed RGBA8
layout(std430, binding = 7) coherent buffer Pending { uint pending[]; };    // per pixel (block * 64 + q)
uniform vec3 u_background;

uint displayed(vec4 c) {
  vec3 rgb = clamp(c.rgb + (1.0 - clamp(c.a, 0.0, 1.0)) * u_background, 0.0, 1.0);
  return packUnorm4x8(vec4(rgb, 1.0));
}

void emit(uint id, uvec2 pixel, uint pass, vec4 acc) {
  uint i = accum_index(pixel, pass);
  accum[i] = acc;
  uint base = i - pass * 64u;  // the pixel's pass 0
  uint level = levels[i >> 8];
  if (level <= 5u) {
    shown[id] = displayed(acc);
  } else if (level == 6u) {
    shown[id] = displayed((accum[base] + acc) * 0.5);
  } else {
    memoryBarrierBuffer();
    uint pix = (i >> 8) * 64u + (i & 63u);
    if (atomicAdd(pending[pix], 1u) == 0u) {
      shown[id] = 0u;
    } else {
      atomicExchange(pending[pix], 0u);
      vec4 c = accum[base] + accum[base + 128u];
      c += accum[base + 64u] + accum[base + 192u];
      shown[id] = displayed(c * 0.25);
    }
  }
}
