// SPDX-License-Identifier: LGPL-2.1-or-later
// stage: ray_scope -- a march over the whole volume in one texture: the ray's
// samples from its entry t0 into the volume's (or clip box's) box to its exit,
// each composited from nothing.  The other scope is one brick's share of them
// (ray_scope_brick.glsl); raycast_core.glsl and raycast_all_passes.glsl march
// either.  The hooks are macros: here each expands to nothing, to its argument
// or to the call the one-texture march always made, so the march is the plain
// one.  As GLSL functions (out parameters, constants returned) the same march
// took 4-6 % longer on llvmpipe (render-bench, supernova at 1024x600).
#define SCOPE_BEGIN(dir, t0, t_end) ray_bounds(u_eye, dir, t0, t_end)

// The first sample index of a march: skip_first's (skip_cells.glsl), in the
// units of per_index (0.25: step m of one pass, 1: sample j of all four).
#define SCOPE_FIRST(t0, t_end, base, per_index) skip_first(t0, t_end, base, per_index)

// Whether a sample of the march is the scope's own: every one is.
#define SCOPE_SKIP_FOREIGN(t, dir)

// What a pass holds before the march: nothing, all four passes live.
#define SCOPE_START(pixel, pass, acc)
#define SCOPE_START_PIXEL(pixel, acc, live)

// Every ray writes its passes (empty where it misses the box) and counts its
// samples.
#define SCOPE_WRITE(write) write
#define SCOPE_COUNT(count) count
