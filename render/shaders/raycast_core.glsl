// SPDX-License-Identifier: LGPL-2.1-or-later
// stage: raycast_core -- front-to-back compositing of one ray pass.
// Pass p visits the positions t0 + (offset + 4 m + p) h, m = 0, 1, ...
void main() {
  uint id = gl_GlobalInvocationID.x;
  if (id >= u_task_count) return;
  uint task = tasks[id];
  uvec2 pixel = uvec2(task & 0x7fffu, (task >> 15) & 0x7fffu);
  uint pass = task >> 30;

  vec2 ndc = vec2((2.0 * (float(pixel.x) + 0.5) / u_image_size.x - 1.0) * u_tan_half_fov.x,
                  (1.0 - 2.0 * (float(pixel.y) + 0.5) / u_image_size.y) * u_tan_half_fov.y);
  vec3 dir = normalize(u_cam_rot * vec3(ndc, -1.0));
  vec4 acc = vec4(0.0);
  uint samples = 0u;
  float t0, t1;
  if (ray_bounds(u_eye, dir, t0, t1)) {
    float base = ray_offset(pixel) + float(pass);
    skip_begin(u_eye, dir);
    for (uint m = 0u;; ++m) {
      float t = t0 + (base + 4.0 * float(m)) * u_step;
      if (t >= t1) break;
      uint next = skip_to(m, t, t0, base, 0.25);  // m, or a later sample past empty cells
      if (next != m) {
        m = next - 1u;
        continue;
      }
      vec3 p = u_eye + t * dir;
      vec3 tex = p / (2.0 * u_box_half) + 0.5;
      float v = volume_value(tex);  // the gradient stage's read
      vec4 c = classify(v);
      ++samples;
      if (c.a > 0.0) {
        c.rgb = shade(tex, c.rgb, dir);
        acc.rgb += (1.0 - acc.a) * c.a * c.rgb;
        acc.a += (1.0 - acc.a) * c.a;
        if (acc.a >= u_termination) break;
      }
    }
  }
  emit(id, pixel, pass, acc);
  atomicAdd(sample_count, samples);
}
