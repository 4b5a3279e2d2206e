// SPDX-License-Identifier: LGPL-2.1-or-later
// stage: ray_sample -- what both raycasting cores share: a pixel's ray and one
// sample composited front to back into a pass (the same expressions for
// raycast_core.glsl and raycast_all_passes.glsl, so the same floats).
vec3 pixel_ray_dir(uvec2 pixel) {
  vec2 ndc = vec2((2.0 * (float(pixel.x) + 0.5) / u_image_size.x - 1.0) * u_tan_half_fov.x,
                  (1.0 - 2.0 * (float(pixel.y) + 0.5) / u_image_size.y) * u_tan_half_fov.y);
  return normalize(u_cam_rot * vec3(ndc, -1.0));
}

// The sample at t along the ray from the eye; a transparent one leaves acc.
void composite_sample(float t, vec3 dir, inout vec4 acc) {
  vec3 p = u_eye + t * dir;
  vec3 tex = p / (2.0 * u_box_half) + 0.5;
  float v = volume_value(tex);  // the gradient stage's read
  vec4 c = classify(v);
  if (c.a > 0.0) {
    c.rgb = shade(tex, c.rgb, dir);
    acc.rgb += (1.0 - acc.a) * c.a * c.rgb;
    acc.a += (1.0 - acc.a) * c.a;
  }
}
