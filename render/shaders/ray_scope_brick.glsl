// SPDX-License-Identifier: LGPL-2.1-or-later
// stage: ray_scope -- one brick's share of the ray passes (render/bricks.h).
// The samples are the one-texture render's: pass p at t0 + (offset + 4 m + p) h
// from the whole volume's (or clip box's) entry t0, the same expressions as
// ray_scope_volume.glsl's march; this brick composites those whose position
// lies in its core, onto what the bricks before it along the ray left in the
// pass (u_first_brick: nothing yet).  The march starts a pass step before the
// brick's box (with a voxel of margin) and ends after it.  Skipping leaps over
// the whole volume's cells as in one texture; a sample it leaves out here but
// not there, or there but not here, has opacity 0.
uniform vec3 u_volume_voxels;         // the volume's dimensions n
uniform vec3 u_core_lo, u_core_hi;    // the core in x = tex n ([lo, hi); +-1e30 on the volume's faces)
uniform vec3 u_march_lo, u_march_hi;  // the core's box in world coordinates, one voxel wider
uniform uint u_first_brick;

float g_march_t0;  // the ray's entry into the march box (scope_begin)
bool g_meets;      // whether the ray meets the brick at all (scope_begin)

// The ray's interval in the march box.
bool march_bounds(vec3 o, vec3 d, out float tb0, out float tb1) {
  vec3 inv = 1.0 / d;
  vec3 a = (u_march_lo - o) * inv, b = (u_march_hi - o) * inv;
  vec3 lo = min(a, b), hi = max(a, b);
  tb0 = max(max(lo.x, lo.y), lo.z);
  tb1 = min(min(hi.x, hi.y), hi.z);
  return tb1 > tb0;
}

// Whether the ray's samples (in [t0, t1)) can meet the march box at all; the
// march ends at the earlier of the two exits.
bool brick_begin(vec3 dir, out float t0, out float t_end) {
  float t1, tb0, tb1;
  bool meets = ray_bounds(u_eye, dir, t0, t1) && march_bounds(u_eye, dir, tb0, tb1) && min(t1, tb1) > max(t0, tb0);
  g_march_t0 = tb0;
  g_meets = meets;
  t_end = min(t1, tb1);
  return meets;
}

// The first index of the march: one step m (samples at t0 + (base + 4 m) h)
// before the first that could lie in the box; as a sample index j = 4 m where
// per_index is 1 (all four passes).
uint brick_first(float t0, float t_end, float base, float per_index) {
  uint m = uint(max(floor(((g_march_t0 - t0) / u_step - base) * 0.25) - 1.0, 0.0));
  return per_index < 0.5 ? m : 4u * m;
}

bool brick_holds(float t, vec3 dir) {
  vec3 p = u_eye + t * dir;  // as composite_sample (ray_sample.glsl)
  vec3 x = (p / (2.0 * u_box_half) + 0.5) * u_volume_voxels;
  return all(greaterThanEqual(x, u_core_lo)) && all(lessThan(x, u_core_hi));
}

// A pass continues what the bricks before it left (the first brick starts it
// empty), and takes no samples once that is opaque.
vec4 brick_start(uvec2 pixel, uint pass) { return u_first_brick != 0u ? vec4(0.0) : accum[accum_index(pixel, pass)]; }
void brick_start_pixel(uvec2 pixel, inout vec4 acc[4], inout uint live) {
  for (uint p = 0u; p < 4u; ++p) {
    acc[p] = brick_start(pixel, p);
    if (acc[p].a >= u_termination) live &= ~(1u << p);
  }
}

// A ray that misses the brick adds nothing: the first brick starts its passes
// empty, a later one leaves them as they are; it counts no samples.
#define SCOPE_WRITE(write) \
  if (g_meets || u_first_brick != 0u) write
#define SCOPE_COUNT(count) \
  if (g_meets) count

#define SCOPE_SKIP_FOREIGN(t, dir) \
  if (!brick_holds(t, dir)) continue;
#define SCOPE_START(pixel, pass, acc) \
  acc = brick_start(pixel, pass);     \
  if (acc.a < u_termination)
#define SCOPE_START_PIXEL(pixel, acc, live) brick_start_pixel(pixel, acc, live)
#define SCOPE_BEGIN(dir, t0, t_end) brick_begin(dir, t0, t_end)
#define SCOPE_FIRST(t0, t_end, base, per_index) brick_first(t0, t_end, base, per_index)
