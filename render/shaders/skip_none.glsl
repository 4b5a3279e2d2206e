// SPDX-License-Identifier: LGPL-2.1-or-later
// stage: skip -- no empty-space skipping: every sample is taken.
void skip_begin(vec3 o, vec3 d) {}
uint skip_to(uint m, float t, float t0, float base, float per_step) { return m; }
uint skip_first(float t0, inout float t1, float base, float per_step) { return 0u; }
