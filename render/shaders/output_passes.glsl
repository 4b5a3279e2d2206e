// SPDX-License-Identifier: LGPL-2.1-or-later
// stage: output_passes -- a cast that only stores its ray passes; the image
// is resolved from them afterwards (resolve.comp.glsl, resolve_pixels.comp.glsl).
layout(std430, binding = 6) writeonly buffer Accum { vec4 accum[]; };

void emit(uint id, uvec2 pixel, uint pass, vec4 acc) { accum[accum_index(pixel, pass)] = acc; }
