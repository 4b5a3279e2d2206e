// SPDX-License-Identifier: LGPL-2.1-or-later
// stage: raycast_core -- all four ray passes of a pixel in one invocation (the
// variant for casts that ask for every pass of each of their pixels: a full
// render).  Pass p visits t0 + (offset + 4 m + p) h, exactly as in
// raycast_core.glsl (the same expression, so the same floats); here sample
// j = 4 m + p walks them in order along the ray, each composited into its
// own pass.  One ray setup and one walk over the skip cells serve four passes
// (four separate invocations repeat both), and neighbouring samples share the
// texture cache.  A pass stops taking samples at its early termination; the
// ray ends when all four have.  The scope stage as in raycast_core.glsl.
void main() {
  uint id = gl_GlobalInvocationID.x;
  if (id >= u_task_count) return;
  uint task = tasks[id];
  uvec2 pixel = uvec2(task & 0x7fffu, (task >> 15) & 0x7fffu);

  vec3 dir = pixel_ray_dir(pixel);
  vec4 acc[4] = vec4[4](vec4(0.0), vec4(0.0), vec4(0.0), vec4(0.0));
  uint samples = 0u;
  float t0, t_end;
  if (SCOPE_BEGIN(dir, t0, t_end)) {
    float offset = ray_offset(pixel);
    skip_begin(u_eye, dir);
    uint live = 15u;  // bit p: pass p has not terminated
    SCOPE_START_PIXEL(pixel, acc, live);
    for (uint j = SCOPE_FIRST(t0, t_end, offset, 1.0); live != 0u; ++j) {
      uint pass = j & 3u;
      float t = t0 + ((offset + float(pass)) + 4.0 * float(j >> 2u)) * u_step;
      if (t >= t_end) break;  // t grows with j: every later sample of every pass is out too
      if ((live & (1u << pass)) == 0u) continue;
      SCOPE_SKIP_FOREIGN(t, dir)
      uint next = skip_to(j, t, t0, offset, 1.0);  // j, or a later sample past empty cells
      if (next != j) {
        j = next - 1u;
        continue;
      }
      composite_sample(t, dir, acc[pass]);
      ++samples;
      if (acc[pass].a >= u_termination) live &= ~(1u << pass);
    }
  }
  // The passes (and, with one texture, the pixel in the image: output_image.glsl).
  SCOPE_WRITE(emit_pixel(pixel, acc));
  SCOPE_COUNT(count_samples(samples));
}
