// SPDX-License-Identifier: LGPL-2.1-or-later
// stage: output_image -- a cast of every pass of its pixels (raycast_all_passes.glsl)
// stores the four passes and also the pixel's level-7 value in the RGBA8 image,
// so that a full render needs no resolve dispatch (Raycaster::resolve reads the
// image back when every pixel was cast so).  The mean of the passes with the
// same operations in the same order as resolve.comp.glsl, so the same bytes.
layout(std430, binding = 6) writeonly buffer Accum { vec4 accum[]; };
layout(std430, binding = 4) writeonly buffer Image { uint image_rgba[]; };  // row-major, width x height
uniform vec3 u_background;

void emit_pixel(uvec2 pixel, vec4 acc[4]) {
  for (uint p = 0u; p < 4u; ++p) accum[accum_index(pixel, p)] = acc[p];
  uvec2 size = uvec2(u_image_size);
  if (pixel.x >= size.x || pixel.y >= size.y) return;  // the padding to whole blocks
  vec4 c = acc[0];
  c += acc[2];
  c += acc[1] + acc[3];
  c *= 0.25;
  vec3 rgb = clamp(c.rgb + (1.0 - clamp(c.a, 0.0, 1.0)) * u_background, 0.0, 1.0);
  image_rgba[pixel.y * size.x + pixel.x] = packUnorm4x8(vec4(rgb, 1.0));
}
