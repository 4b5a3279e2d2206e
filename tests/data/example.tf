# Transfer function control points (docs/user/volumes.md): value r g b a,
# value as a fraction of the value window, alpha per unit voxel distance.
# value  r     g     b     a
0.0      0     0     0     0
0.3      0.8   0.4   0.3   0.02    # soft tissue
0.7      1     0.95  0.9   0.4
1.0      1     1     1     0.8
