// SPDX-License-Identifier: LGPL-2.1-or-later
// stage: brick_output -- a brick's march continues the passes the bricks
// before it composited (render/shaders/brick_raycast.glsl reads them back;
// float in, the same float out, so the compositing is the one-texture
// render's, sample after sample).
layout(std430, binding = 6) buffer Accum { vec4 accum[]; };

void emit(uint id, uvec2 pixel, uint pass, vec4 acc) { accum[accum_index(pixel, pass)] = acc; }
