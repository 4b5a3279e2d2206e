// SPDX-License-Identifier: LGPL-2.1-or-later
// stage: raycast_core -- all four ray passes of a pixel in one invocation (the
// variant for casts that ask for every pass of each of their pixels: a full
// render).  Pass p visits t0 + (offset + 4 m + p) h, exactly as in
// raycast_core.glsl (the same expression, so the same floats); here sample
// j = 4 m + p walks them in order along the ray, each composited into its
// own pass.  One ray setup and one walk over the skip cells serve four passes
// (four separate invocations repeat both), and neighbouring samples share the
// texture cache.  A pass stops taking samples at its early termination; the
// ray ends when all four have.
void main() {
  uint id = gl_GlobalInvocationID.x;
  if (id >= u_task_count) return;
  uint task = tasks[id];
  uvec2 pixel = uvec2(task & 0x7fffu, (task >> 15) & 0x7fffu);

  vec2 ndc = vec2((2.0 * (float(pixel.x) + 0.5) / u_image_size.x - 1.0) * u_tan_half_fov.x,
                  (1.0 - 2.0 * (float(pixel.y) + 0.5) / u_image_size.y) * u_tan_half_fov.y);
  vec3 dir = normalize(u_cam_rot * vec3(ndc, -1.0));
  vec4 acc[4] = vec4[4](vec4(0.0), vec4(0.0), vec4(0.0), vec4(0.0));
  uint samples = 0u;
  float t0, t1;
  if (ray_bounds(u_eye, dir, t0, t1)) {
    float offset = ray_offset(pixel);
    skip_begin(u_eye, dir);
    uint live = 15u;  // bit p: pass p has not terminated
    for (uint j = 0u; live != 0u; ++j) {
      uint pass = j & 3u;
      float t = t0 + ((offset + float(pass)) + 4.0 * float(j >> 2u)) * u_step;
      if (t >= t1) break;  // t grows with j: every later sample of every pass is out too
      if ((live & (1u << pass)) == 0u) continue;
      uint next = skip_to(j, t, t0, offset, 1.0);  // j, or a later sample past empty cells
      if (next != j) {
        j = next - 1u;
        continue;
      }
      vec3 p = u_eye + t * dir;
      vec3 tex = p / (2.0 * u_box_half) + 0.5;
      float v = volume_value(tex);  // the gradient stage's read
      vec4 c = classify(v);
      ++samples;
      if (c.a > 0.0) {
        c.rgb = shade(tex, c.rgb, dir);
        vec4 a = acc[pass];
        a.rgb += (1.0 - a.a) * c.a * c.rgb;
        a.a += (1.0 - a.a) * c.a;
        acc[pass] = a;
        if (a.a >= u_termination) live &= ~(1u << pass);
      }
    }
  }
  for (uint p = 0u; p < 4u; ++p) emit(id, pixel, p, acc[p]);
  atomicAdd(sample_count, samples);
}
