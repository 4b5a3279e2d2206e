// SPDX-License-Identifier: LGPL-2.1-or-later
// stage: skip -- leaps over macro cells that no visible sample can lie in
// (render/empty_space.h: cells of B voxels, their distance map for this
// transfer function and window).  Exact: samples stay at t0 + (base + 4 m) h
// for whole m; only samples inside an empty cube of cells are left out, and
// those classify to opacity 0.
layout(binding = 2) uniform usampler3D u_cell_distance;  // Chebyshev distance to the nearest occupied cell
uniform vec3 u_voxels;  // volume dimensions
uniform ivec3 u_cells;  // cells per axis
// The box of the occupied cells in voxel coordinates, reaching past the volume
// (x < -0.5, x > n - 0.5) where it holds a face's cells, since those hold the
// samples beyond the outer voxel centres too; outside the volume where no cell
// is occupied.
uniform vec3 u_occupied_lo, u_occupied_hi;
// kCellVoxels (render/empty_space.h's kSkipCellVoxels) is defined before this stage.

vec3 g_x0, g_dx;       // the ray in voxel coordinates (x = tex n - 0.5): x(t) = g_x0 + t g_dx
float g_next_check;    // no cell lookup before this t: the samples there lie in an occupied cell

void skip_begin(vec3 o, vec3 d) {
  vec3 s = u_voxels / (2.0 * u_box_half);
  g_x0 = (o / (2.0 * u_box_half) + 0.5) * u_voxels - 0.5;
  g_dx = d * s;
  // An axis the ray runs parallel to: 1/0 and 0 * inf would make the exit NaN.
  g_dx = mix(g_dx, vec3(1e-20), lessThan(abs(g_dx), vec3(1e-20)));
  g_next_check = -3.0e38;
}

// The index of the next sample to take, for samples at t0 + (base + m / per_step) h
// (per_step 1/4 for one pass, 1 for all four in order): m itself when the
// sample at t (index m) may be visible, else the first whole step the empty cube around it does
// not surely hold.  The samples left out, m + 1 .. next - 1, lie at least one
// index step (4 h or h) before the cube's exit, far more than rounding moves them;
// sample m itself lies in the empty cell its position names (a sample on a
// cell face by a rounding hair: the one-voxel overlap of the cells' ranges
// and the one-entry widening of their opacity lookup cover it).
uint skip_to(uint m, float t, float t0, float base, float per_step) {
  if (t < g_next_check) return m;
  vec3 x = g_x0 + t * g_dx;
  ivec3 cell = clamp(ivec3(floor(x / kCellVoxels)), ivec3(0), u_cells - 1);
  uint dist = texelFetch(u_cell_distance, cell, 0).r;
  float k = float(max(dist, 1u) - 1u);  // half-width of the empty cube, in cells
  vec3 lo = (vec3(cell) - k) * kCellVoxels, hi = (vec3(cell) + k + 1.0) * kCellVoxels;
  vec3 ta = (lo - g_x0) / g_dx, tb = (hi - g_x0) / g_dx;
  vec3 tmax = max(ta, tb);
  float t_exit = min(min(tmax.x, tmax.y), tmax.z);
  if (dist == 0u) {
    g_next_check = t_exit;
    return m;
  }
  float mf = ((t_exit - t0) / u_step - base) * per_step;
  uint next = uint(clamp(floor(mf), 0.0, 16777216.0));
  return max(m + 1u, next);
}

// The index of the first sample that may lie in an occupied cell, for samples
// at t0 + (base + m / per_step) h, and t1 lowered to h past the ray's exit
// from the occupied box.  Exact: the samples before it lie at least h before
// the box, those from t1 on at least h after it (far more than rounding moves
// them), all in empty cells; a ray that misses the box takes none.
uint skip_first(float t0, inout float t1, float base, float per_step) {
  vec3 ta = (u_occupied_lo - g_x0) / g_dx, tb = (u_occupied_hi - g_x0) / g_dx;
  vec3 lo = min(ta, tb), hi = max(ta, tb);
  float enter = max(max(lo.x, lo.y), lo.z), leave = min(min(hi.x, hi.y), hi.z);
  if (!(leave > enter)) {
    t1 = t0;
    return 0u;
  }
  t1 = min(t1, leave + u_step);
  float mf = ((enter - t0) / u_step - base) * per_step - 1.0;
  return uint(clamp(floor(mf), 0.0, 16777216.0));
}
