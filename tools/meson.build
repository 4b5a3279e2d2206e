# Command-line programs.  Each tool lives in its own subdirectory.
png_write_lib = static_library('pngwrite', 'common/png_write.cpp',
  include_directories : top_inc, dependencies : [png_dep])
png_write_dep = declare_dependency(link_with : png_write_lib, include_directories : top_inc,
  dependencies : [png_dep])
# The tools' JSON (escaped strings, null for non-finite numbers).
json_writer_lib = static_library('jsonwriter', 'common/json_writer.cpp', include_directories : top_inc)
json_writer_dep = declare_dependency(link_with : json_writer_lib, include_directories : top_inc)

subdir('level-patterns')
subdir('render-bench')
subdir('train-model')
subdir('codec-bench')
subdir('eval-bench')
subdir('scale-bench')
subdir('rtp-client')
subdir('rtp-server')
subdir('soak')
subdir('volray-server')
subdir('rtsp-bench')
