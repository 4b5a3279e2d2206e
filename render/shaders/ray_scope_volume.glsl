// SPDX-License-Identifier: LGPL-2.1-or-later
// stage: ray_scope -- a march over the whole volume in one texture: the ray's
// samples from its entry t0 into the volume's (or clip box's) box to its exit,
// each composited from nothing.  The other scope is one brick's share of them
// (ray_scope_brick.glsl); raycast_core.glsl and raycast_all_passes.glsl march
// either.
bool scope_begin(vec3 dir, out float t0, out float t_end) { return ray_bounds(u_eye, dir, t0, t_end); }

// The first sample index of a march: skip_first's (skip_cells.glsl), in the
// units of per_index (0.25: step m of one pass, 1: sample j of all four).
uint scope_first(float t0, float t_end, float base, float per_index) { return skip_first(t0, t_end, base, per_index); }

bool scope_holds(float t, vec3 dir) { return true; }

vec4 scope_start(uvec2 pixel, uint pass) { return vec4(0.0); }

// A ray that misses the box: its passes are empty.
#ifndef RAY_ALL_PASSES
void scope_miss(uint id, uvec2 pixel, uint pass) {
  emit(id, pixel, pass, vec4(0.0));
  count_samples(0u);
}

#else
void scope_miss_pixel(uint id, uvec2 pixel) {
  vec4 acc[4] = vec4[4](vec4(0.0), vec4(0.0), vec4(0.0), vec4(0.0));
  emit_pixel(pixel, acc);
  count_samples(0u);
}
#endif
