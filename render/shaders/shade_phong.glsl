// stage: shade -- Blinn-Phong headlight on the central-difference gradient.
uniform vec3 u_voxel;  // one voxel in texture coordinates
vec3 shade(vec3 tex, vec3 rgb, vec3 view_dir) {
  vec3 g = vec3(
      texture(u_volume, tex + vec3(u_voxel.x, 0, 0)).r - texture(u_volume, tex - vec3(u_voxel.x, 0, 0)).r,
      texture(u_volume, tex + vec3(0, u_voxel.y, 0)).r - texture(u_volume, tex - vec3(0, u_voxel.y, 0)).r,
      texture(u_volume, tex + vec3(0, 0, u_voxel.z)).r - texture(u_volume, tex - vec3(0, 0, u_voxel.z)).r);
  g *= u_window.y;
  float len = length(g);
  if (len < 1e-4) return rgb;  // flat region: no defined normal
  vec3 n = -g / len;
  vec3 l = -view_dir;  // headlight
  float diff = abs(dot(n, l));
  float spec = pow(abs(dot(n, normalize(l - view_dir))), 32.0);
  return rgb * (0.3 + 0.7 * diff) + vec3(0.25 * spec);
}
