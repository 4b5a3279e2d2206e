// SPDX-License-Identifier: LGPL-2.1-or-later
// stage: raycast_core -- after a bricked cast for a samples-only consumer,
// the values its tasks now show: each task's pass as the bricks composited
// it, through output_displayed.glsl's emit (what a one-texture cast_shown
// writes at the end of its march).
void main() {
  uint id = gl_GlobalInvocationID.x;
  if (id >= u_task_count) return;
  uint task = tasks[id];
  uvec2 pixel = uvec2(task & 0x7fffu, (task >> 15) & 0x7fffu);
  uint pass = task >> 30;
  emit(id, pixel, pass, accum[accum_index(pixel, pass)]);
}
