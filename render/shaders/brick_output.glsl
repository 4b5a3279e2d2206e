// SPDX-License-Identifier: LGPL-2.1-or-later
// stage: brick_output -- a brick's march continues the passes the bricks
// before it composited (ray_scope_brick.glsl reads them back;
// float in, the same float out, so the compositing is the one-texture
// render's, sample after sample).
layout(std430, binding = 6) buffer Accum { vec4 accum[]; };

void emit(uint id, uvec2 pixel, uint pass, vec4 acc) { accum[accum_index(pixel, pass)] = acc; }
// The four passes of a pixel (raycast_all_passes.glsl); the image is resolved
// after the last brick.
void emit_pixel(uvec2 pixel, vec4 acc[4]) {
  for (uint p = 0u; p < 4u; ++p) accum[accum_index(pixel, p)] = acc[p];
}
