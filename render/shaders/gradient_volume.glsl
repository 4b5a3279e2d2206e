// stage: gradient -- one read of the gradient volume (gradient.comp.glsl):
// the per-voxel central differences, trilinearly interpolated.  Central
// differencing is linear in the voxels and commutes with trilinear
// interpolation (clamped edges included), so this equals
// gradient_differences.glsl up to the gradient volume's half-float rounding.
layout(binding = 3) uniform sampler3D u_gradient;
vec3 gradient(vec3 tex) { return texture(u_gradient, tex).xyz; }
