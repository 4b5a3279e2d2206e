# Volume I/O, datasets, transfer functions and camera paths (plain C++, no GL).
subdir('io')

# The GL raycaster (render work) will add its library here.
render_dep = declare_dependency(dependencies : [volio_dep])
