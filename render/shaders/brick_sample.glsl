// SPDX-License-Identifier: LGPL-2.1-or-later
// stage: brick_sample -- a bricked volume's texture reads (render/bricks.h).
// The variant's stages read the whole volume's texture coordinates; in a
// brick variant their reads of u_volume and u_gradient go through here, to
// the brick's texture, which holds the voxels such a read touches:
// tex_b = (tex n - tex_lo) / n_b = tex (n / n_b) - tex_lo / n_b.
uniform vec3 u_brick_scale;   // n / n_b
uniform vec3 u_brick_offset;  // -tex_lo / n_b
vec4 brick_texture(sampler3D s, vec3 tex) { return texture(s, tex * u_brick_scale + u_brick_offset); }
