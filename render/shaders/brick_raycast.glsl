// SPDX-License-Identifier: LGPL-2.1-or-later
// stage: raycast_core -- one brick's share of the ray passes (render/bricks.h).
// The samples are the one-texture render's: pass p at t0 + (offset + 4 m + p) h
// from the whole volume's (or clip box's) entry t0, the same expressions as
// raycast_core.glsl and raycast_all_passes.glsl; this brick composites those
// whose position lies in its core, onto what the bricks before it along the
// ray left in the pass (u_first_brick: nothing yet).  The march starts a pass
// step before the brick's box (with a voxel of margin) and ends after it.
// With BRICK_ALL_PASSES one invocation walks the four passes of its pixel.
// Skipping leaps over the whole volume's cells as in one texture; a sample it
// leaves out here but not there, or there but not here, has opacity 0.
uniform vec3 u_volume_voxels;         // the volume's dimensions n
uniform vec3 u_core_lo, u_core_hi;    // the core in x = tex n ([lo, hi); +-1e30 on the volume's faces)
uniform vec3 u_march_lo, u_march_hi;  // the core's box in world coordinates, one voxel wider
uniform uint u_first_brick;

bool in_core(float t, vec3 dir) {
  vec3 p = u_eye + t * dir;  // as composite_sample (ray_sample.glsl)
  vec3 x = (p / (2.0 * u_box_half) + 0.5) * u_volume_voxels;
  return all(greaterThanEqual(x, u_core_lo)) && all(lessThan(x, u_core_hi));
}

// The ray's interval in the march box.
bool march_bounds(vec3 o, vec3 d, out float tb0, out float tb1) {
  vec3 inv = 1.0 / d;
  vec3 a = (u_march_lo - o) * inv, b = (u_march_hi - o) * inv;
  vec3 lo = min(a, b), hi = max(a, b);
  tb0 = max(max(lo.x, lo.y), lo.z);
  tb1 = min(min(hi.x, hi.y), hi.z);
  return tb1 > tb0;
}

// Whether the ray's samples (in [t0, t1)) can meet the march box at all.
bool meets_brick(vec3 dir, out float t0, out float t1, out float tb0, out float tb1) {
  return ray_bounds(u_eye, dir, t0, t1) && march_bounds(u_eye, dir, tb0, tb1) && min(t1, tb1) > max(t0, tb0);
}

// The first index step m (samples at t0 + (base + 4 m) h) of the march: one
// before the first that could lie in the box.
uint march_start(float tb0, float t0, float base) {
  return uint(max(floor(((tb0 - t0) / u_step - base) * 0.25) - 1.0, 0.0));
}

#ifndef BRICK_ALL_PASSES
void main() {
  uint id = gl_GlobalInvocationID.x;
  if (id >= u_task_count) return;
  uint task = tasks[id];
  uvec2 pixel = uvec2(task & 0x7fffu, (task >> 15) & 0x7fffu);
  uint pass = task >> 30;

  vec3 dir = pixel_ray_dir(pixel);
  float t0, t1, tb0, tb1;
  if (!meets_brick(dir, t0, t1, tb0, tb1)) {  // nothing to add: the pass stays as it is
    if (u_first_brick != 0u) emit(id, pixel, pass, vec4(0.0));
    return;
  }
  vec4 acc = u_first_brick != 0u ? vec4(0.0) : accum[accum_index(pixel, pass)];
  uint samples = 0u;
  if (acc.a < u_termination) {
    float base = ray_offset(pixel) + float(pass);
    float t_end = min(t1, tb1);
    skip_begin(u_eye, dir);
    for (uint m = march_start(tb0, t0, base);; ++m) {
      float t = t0 + (base + 4.0 * float(m)) * u_step;
      if (t >= t_end) break;
      if (!in_core(t, dir)) continue;
      uint next = skip_to(m, t, t0, base, 0.25);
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
#else
void main() {
  uint id = gl_GlobalInvocationID.x;
  if (id >= u_task_count) return;
  uint task = tasks[id];
  uvec2 pixel = uvec2(task & 0x7fffu, (task >> 15) & 0x7fffu);

  vec3 dir = pixel_ray_dir(pixel);
  float t0, t1, tb0, tb1;
  if (!meets_brick(dir, t0, t1, tb0, tb1)) {
    if (u_first_brick != 0u)
      for (uint p = 0u; p < 4u; ++p) emit(id, pixel, p, vec4(0.0));
    return;
  }
  vec4 acc[4] = vec4[4](vec4(0.0), vec4(0.0), vec4(0.0), vec4(0.0));
  uint live = 15u;  // bit p: pass p has not terminated
  if (u_first_brick == 0u)
    for (uint p = 0u; p < 4u; ++p) {
      acc[p] = accum[accum_index(pixel, p)];
      if (acc[p].a >= u_termination) live &= ~(1u << p);
    }
  uint samples = 0u;
  if (live != 0u) {
    float offset = ray_offset(pixel);
    float t_end = min(t1, tb1);
    skip_begin(u_eye, dir);
    for (uint j = 4u * march_start(tb0, t0, offset); live != 0u; ++j) {
      uint pass = j & 3u;
      float t = t0 + ((offset + float(pass)) + 4.0 * float(j >> 2u)) * u_step;
      if (t >= t_end) break;
      if ((live & (1u << pass)) == 0u) continue;
      if (!in_core(t, dir)) continue;
      uint next = skip_to(j, t, t0, offset, 1.0);
      if (next != j) {
        j = next - 1u;
        continue;
      }
      composite_sample(t, dir, acc[pass]);
      ++samples;
      if (acc[pass].a >= u_termination) live &= ~(1u << pass);
    }
  }
  for (uint p = 0u; p < 4u; ++p) emit(id, pixel, p, acc[p]);
  count_samples(samples);
}
#endif
