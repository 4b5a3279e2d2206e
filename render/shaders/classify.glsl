// SPDX-License-Identifier: LGPL-2.1-or-later
// stage: classify -- value to colour and opacity through the transfer function,
// with opacity corrected for the pass step: a = 1 - (1 - a_tf)^(step / voxel).
// Built with PASS_SQUARINGS defined where the exponent is 1, 2, 4 or 8.
vec4 classify(float value) {
  float u = clamp((value - u_window.x) * u_window.y, 0.0, 1.0);
  vec4 c = texture(u_tf, (u * 255.0 + 0.5) / 256.0);
#ifdef PASS_SQUARINGS
  // The pass step is 2^PASS_SQUARINGS voxels (step 0.25, 0.5, 1 or 2): the
  // power by squaring, without pow's log2 and exp2.
  float x = clamp(1.0 - c.a, 0.0, 1.0);
  for (int i = 0; i < PASS_SQUARINGS; ++i) x *= x;
  c.a = 1.0 - x;
#else
  c.a = 1.0 - pow(clamp(1.0 - c.a, 0.0, 1.0), u_pass_voxels);
#endif
  return c;
}
