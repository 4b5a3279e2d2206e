// stage: common -- bindings and uniforms shared by every raycasting variant.
layout(local_size_x = 64) in;

// One task per ray pass: x (bits 0..14), y (bits 15..29), pass (bits 30..31).
layout(std430, binding = 0) readonly buffer Tasks { uint tasks[]; };
// Samples taken by this dispatch (statistics for the controller).
layout(std430, binding = 1) buffer Counters { uint sample_count; };
// Composited ray passes, premultiplied RGBA, one layer per pass.
layout(rgba32f, binding = 0) uniform writeonly image2DArray u_accum;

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
