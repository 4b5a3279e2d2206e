// SPDX-License-Identifier: LGPL-2.1-or-later
// stage: gradient volume -- per voxel the central differences one voxel
// apart, the neighbour index clamped to the volume as the sampler's
// clamp-to-edge does: g_i = v_{min(i+1, n-1)} - v_{max(i-1, 0)} per axis, in
// value units (not normalized: its trilinear interpolation is then the
// gradient the on-the-fly variant computes; gradient_volume.glsl), and the
// voxel's value in w.
layout(local_size_x = 8, local_size_y = 8, local_size_z = 1) in;
layout(binding = 0) uniform sampler3D u_volume;
layout(GRADIENT_FORMAT, binding = 0) writeonly uniform image3D u_out;  // rgba16f (rgba32f for measurements)
uniform ivec3 u_dims;
float at(ivec3 p) { return texelFetch(u_volume, clamp(p, ivec3(0), u_dims - 1), 0).r; }
void main() {
  ivec3 p = ivec3(gl_GlobalInvocationID);
  if (any(greaterThanEqual(p, u_dims))) return;
  vec3 g = vec3(at(p + ivec3(1, 0, 0)) - at(p - ivec3(1, 0, 0)), at(p + ivec3(0, 1, 0)) - at(p - ivec3(0, 1, 0)),
                at(p + ivec3(0, 0, 1)) - at(p - ivec3(0, 0, 1)));
  imageStore(u_out, p, vec4(g, at(p)));  // w: the value (gradient_volume.glsl)
}
