// SPDX-License-Identifier: LGPL-2.1-or-later
// stage: ray_bounds -- variant for a clip box (in [0,1]^3 of the volume box).
uniform vec3 u_clip_lo;
uniform vec3 u_clip_hi;
bool ray_bounds(vec3 o, vec3 d, out float t0, out float t1) {
  vec3 inv = 1.0 / d;
  vec3 lo_box = mix(-u_box_half, u_box_half, u_clip_lo);
  vec3 hi_box = mix(-u_box_half, u_box_half, u_clip_hi);
  vec3 a = (lo_box - o) * inv;
  vec3 b = (hi_box - o) * inv;
  vec3 lo = min(a, b), hi = max(a, b);
  t0 = max(max(lo.x, lo.y), max(lo.z, 0.0));
  t1 = min(min(hi.x, hi.y), hi.z);
  return t1 > t0;
}
