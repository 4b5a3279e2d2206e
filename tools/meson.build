# Command-line programs.  Each tool lives in its own subdirectory.
png_write_lib = static_library('pngwrite', 'common/png_write.cpp',
  include_directories : top_inc, dependencies : [png_dep])
png_write_dep = declare_dependency(link_with : png_write_lib, include_directories : top_inc,
  dependencies : [png_dep])

subdir('level-patterns')
subdir('render-bench')
subdir('train-model')
subdir('codec-bench')
subdir('eval-bench')
subdir('scale-bench')
subdir('rtp-client')
