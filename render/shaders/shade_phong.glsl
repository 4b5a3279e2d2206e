// SPDX-License-Identifier: LGPL-2.1-or-later
// stage: shade -- Blinn-Phong headlight on the central-difference gradient
// (the gradient stage: gradient_differences.glsl or gradient_volume.glsl).
vec3 shade(vec3 tex, vec3 rgb, vec3 view_dir) {
  vec3 g = gradient(tex) * u_window.y;
  float len = length(g);
  if (len < 1e-4) return rgb;  // flat region: no defined normal
  vec3 n = -g / len;
  vec3 l = -view_dir;  // headlight
  float diff = abs(dot(n, l));
  // A headlight's half vector normalize(l - view_dir) is l itself, so the
  // specular term is diff^32: five squarings (a pow costs a log2 and an exp2).
  float s = diff * diff;
  s *= s;
  s *= s;
  s *= s;
  float spec = s * s;
  return rgb * (0.3 + 0.7 * diff) + vec3(0.25 * spec);
}
