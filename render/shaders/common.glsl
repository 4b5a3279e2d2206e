// SPDX-License-Identifier: LGPL-2.1-or-later
// stage: common -- bindings and uniforms shared by every raycasting variant.
// CAST_GROUP: invocations per workgroup (Raycaster::set_cast_group_size).
#ifndef CAST_GROUP
#define CAST_GROUP 64
#endif
layout(local_size_x = CAST_GROUP) in;

// One task per ray pass: x (bits 0..14), y (bits 15..29), pass (bits 30..31).
layout(std430, binding = 0) readonly buffer Tasks { uint tasks[]; };
// Samples taken by this cast (statistics for the controller), counted in 64
// bits as two words: one cast of a million rays can take more than 2^32.
layout(std430, binding = 1) buffer Counters { uint sample_lo, sample_hi; };
void count_samples(uint n) {
  uint old = atomicAdd(sample_lo, n);
  if (old + n < old) atomicAdd(sample_hi, 1u);  // the low word wrapped
}
// The composited ray passes (binding 6, premultiplied RGBA) are declared by
// the output stage (output_passes.glsl or output_displayed.glsl): per 8x8
// block its four passes of 64 pixels, block after block (a storage buffer: on
// llvmpipe an image load or store costs about twice a buffer access, and the
// resolve reads a block's passes as one run).  This is their index.
uniform int u_blocks_x;  // blocks per row

uint accum_index(uvec2 pixel, uint pass) {
  uint block = (pixel.y >> 3) * uint(u_blocks_x) + (pixel.x >> 3);
  return (block * 4u + pass) * 64u + (pixel.y & 7u) * 8u + (pixel.x & 7u);
}

layout(binding = 0) uniform sampler3D u_volume;  // raw values, trilinear
layout(binding = 1) uniform sampler1D u_tf;      // RGBA, alpha per voxel length

uniform uint u_task_count;
uniform vec3 u_eye;            // camera position (world)
uniform mat3 u_cam_rot;        // camera-to-world rotation
uniform vec2 u_tan_half_fov;   // (aspect * tan(fov/2), tan(fov/2))
uniform vec2 u_image_size;     // viewport size in pixels
uniform vec3 u_box_half;       // half extent of the volume box (world)
uniform float u_step;          // reference step h (world); a pass marches at 4 h
uniform float u_pass_voxels;   // 4 h in voxel lengths, for opacity correction
uniform vec2 u_window;         // (low, 1 / (high - low))
uniform float u_termination;   // early ray termination opacity
