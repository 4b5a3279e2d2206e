// SPDX-License-Identifier: LGPL-2.1-or-later
// stage: gradient -- one read of the gradient volume (gradient.comp.glsl):
// the per-voxel central differences, trilinearly interpolated.  Central
// differencing is linear in the voxels and commutes with trilinear
// interpolation (clamped edges included), so this equals
// gradient_differences.glsl up to the gradient volume's half-float rounding.
// With VALUE_IN_GRADIENT (a volume whose values the gradient volume's format
// holds exactly: its w is the voxel value) one read gives the sample's value
// and gradient: the same interpolated value as the volume texture's, one
// trilinear read per shaded sample instead of two.
layout(binding = 3) uniform sampler3D u_gradient;
#ifdef VALUE_IN_GRADIENT
vec4 g_voxel;  // the last volume_value read: gradient xyz, value w
float volume_value(vec3 tex) {
  g_voxel = texture(u_gradient, tex);
  return g_voxel.w;
}
vec3 gradient(vec3 tex) { return g_voxel.xyz; }  // at the tex of that read
#else
float volume_value(vec3 tex) { return texture(u_volume, tex).r; }
vec3 gradient(vec3 tex) { return texture(u_gradient, tex).xyz; }
#endif
