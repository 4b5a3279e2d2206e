// stage: classify -- value to colour and opacity through the transfer function,
// with opacity corrected for the pass step: a = 1 - (1 - a_tf)^(step / voxel).
vec4 classify(float value) {
  float u = clamp((value - u_window.x) * u_window.y, 0.0, 1.0);
  vec4 c = texture(u_tf, (u * 255.0 + 0.5) / 256.0);
  c.a = 1.0 - pow(clamp(1.0 - c.a, 0.0, 1.0), u_pass_voxels);
  return c;
}
