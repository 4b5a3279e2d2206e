// SPDX-License-Identifier: LGPL-2.1-or-later
// stage: ray_bounds -- the ray's parameter interval inside the volume box.
bool ray_bounds(vec3 o, vec3 d, out float t0, out float t1) {
  vec3 inv = 1.0 / d;
  vec3 a = (-u_box_half - o) * inv;
  vec3 b = (u_box_half - o) * inv;
  vec3 lo = min(a, b), hi = max(a, b);
  t0 = max(max(lo.x, lo.y), max(lo.z, 0.0));
  t1 = min(min(hi.x, hi.y), hi.z);
  return t1 > t0;
}
