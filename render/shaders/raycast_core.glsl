// SPDX-License-Identifier: LGPL-2.1-or-later
// stage: raycast_core -- front-to-back compositing of one ray pass.
// Pass p visits the positions t0 + (offset + 4 m + p) h, m = 0, 1, ...; the
// scope stage (ray_scope_volume.glsl, ray_scope_brick.glsl) says where the
// march starts and ends, which of its samples are its own, what the pass holds
// before it and what a ray that misses it writes (macros: ray_scope_volume.glsl
// says why).  No return after the setup: one there, for a ray that misses,
// made the march 5-10 % slower on llvmpipe.
void main() {
  uint id = gl_GlobalInvocationID.x;
  if (id >= u_task_count) return;
  uint task = tasks[id];
  uvec2 pixel = uvec2(task & 0x7fffu, (task >> 15) & 0x7fffu);
  uint pass = task >> 30;

  vec3 dir = pixel_ray_dir(pixel);
  vec4 acc = vec4(0.0);
  uint samples = 0u;
  float t0, t_end;
  if (SCOPE_BEGIN(dir, t0, t_end)) {
    SCOPE_START(pixel, pass, acc) {  // the march (with bricks: unless the pass is opaque already)
      float base = ray_offset(pixel) + float(pass);
      skip_begin(u_eye, dir);
      for (uint m = SCOPE_FIRST(t0, t_end, base, 0.25);; ++m) {
        float t = t0 + (base + 4.0 * float(m)) * u_step;
        if (t >= t_end) break;
        SCOPE_SKIP_FOREIGN(t, dir)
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
  }
  SCOPE_WRITE(emit(id, pixel, pass, acc));
  SCOPE_COUNT(count_samples(samples));
}
