// SPDX-License-Identifier: LGPL-2.1-or-later
// stage: raycast_core -- front-to-back compositing of one ray pass.
// Pass p visits the positions t0 + (offset + 4 m + p) h, m = 0, 1, ...
void main() {
  uint id = gl_GlobalInvocationID.x;
  if (id >= u_task_count) return;
  uint task = tasks[id];
  uvec2 pixel = uvec2(task & 0x7fffu, (task >> 15) & 0x7fffu);
  uint pass = task >> 30;

  vec3 dir = pixel_ray_dir(pixel);
  vec4 acc = vec4(0.0);
  uint samples = 0u;
  float t0, t1;
  if (ray_bounds(u_eye, dir, t0, t1)) {
    float base = ray_offset(pixel) + float(pass);
    skip_begin(u_eye, dir);
    for (uint m = skip_first(t0, t1, base, 0.25);; ++m) {
      float t = t0 + (base + 4.0 * float(m)) * u_step;
      if (t >= t1) break;
      uint next = skip_to(m, t, t0, base, 0.25);  // m, or a later sample past empty cells
      if (next != m) {
        m = next - 1u;
        continue;
      }
      composite_sample(t, dir, acc);
      ++samples;
      if (acc.a >= u_termination) break;
    }
  }
  emit(id, pixel, pass, acc);
  count_samples(samples);
}
