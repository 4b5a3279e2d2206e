// SPDX-License-Identifier: LGPL-2.1-or-later
// stage: shade -- no lighting: the transfer function colour as it is.
float volume_value(vec3 tex) { return texture(u_volume, tex).r; }
vec3 shade(vec3 tex, vec3 rgb, vec3 view_dir) { return rgb; }
