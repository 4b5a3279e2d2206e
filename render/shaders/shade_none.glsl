// stage: shade -- no lighting: the transfer function colour as it is.
vec3 shade(vec3 tex, vec3 rgb, vec3 view_dir) { return rgb; }
