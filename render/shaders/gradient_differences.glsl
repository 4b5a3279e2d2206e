// SPDX-License-Identifier: LGPL-2.1-or-later
// stage: gradient -- central differences one voxel apart, fetched per sample
// (six texture reads; for volumes whose gradient volume does not fit).
uniform vec3 u_voxel;  // one voxel in texture coordinates
float volume_value(vec3 tex) { return texture(u_volume, tex).r; }
vec3 gradient(vec3 tex) {
  return vec3(
      texture(u_volume, tex + vec3(u_voxel.x, 0, 0)).r - texture(u_volume, tex - vec3(u_voxel.x, 0, 0)).r,
      texture(u_volume, tex + vec3(0, u_voxel.y, 0)).r - texture(u_volume, tex - vec3(0, u_voxel.y, 0)).r,
      texture(u_volume, tex + vec3(0, 0, u_voxel.z)).r - texture(u_volume, tex - vec3(0, 0, u_voxel.z)).r);
}
