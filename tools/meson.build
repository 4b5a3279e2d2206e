# SPDX-License-Identifier: LGPL-2.1-or-later
# Command-line programs.  Each tool lives in its own subdirectory.
png_write_lib = static_library('pngwrite', 'common/png_write.cpp',
  include_directories : top_inc, dependencies : [png_dep])
png_write_dep = declare_dependency(link_with : png_write_lib, include_directories : top_inc,
  dependencies : [png_dep])
# The tools' JSON (escaped strings, null for non-finite numbers).
json_writer_lib = static_library('jsonwriter', 'common/json_writer.cpp', include_directories : top_inc)
json_writer_dep = declare_dependency(link_with : json_writer_lib, include_directories : top_inc)

# Finding this project's plugin from the build tree without GST_PLUGIN_PATH.
plugin_find_lib = static_library('pluginfind', 'common/plugin_find.cpp', include_directories : top_inc,
  cpp_args : ['-DBALANCE_PLUGIN_BUILD_DIR="' + plugin_build_dir + '"'], dependencies : [gst_dep])
plugin_find_dep = declare_dependency(link_with : plugin_find_lib, include_directories : top_inc)

# The RTP glue of rtp-client and rtp-server in one library: what both ends of
# an rtpbin session need (common/rtp_session.h), the live run of a tool
# (common/live_run.h), the receiver and the sender (also run by tools/soak and
# tests/check/codec/test_balance_rtx.cpp).
# A udpsrc's arrival times from the kernel (common/kernel_receive_time.h), for
# the clients whose TWCC feedback steers the sender: rtp-client and eval-bench's.
kernel_receive_time_lib = static_library('kernelreceivetime', 'common/kernel_receive_time.cpp',
  include_directories : top_inc, dependencies : [gst_dep, gio_dep])
kernel_receive_time_dep = declare_dependency(link_with : kernel_receive_time_lib, include_directories : top_inc,
  dependencies : [gst_dep, gio_dep])

rtp_glue_lib = static_library('rtpglue', 'common/rtp_session.cpp', 'common/live_run.cpp',
  'rtp-client/rtx_receive.cpp', 'rtp-client/receiver_pipeline.cpp',
  'rtp-server/rtx_send.cpp', 'rtp-server/sender_pipeline.cpp',
  include_directories : top_inc, dependencies : [gst_dep, kernel_receive_time_dep, plugin_find_dep])
rtp_glue_dep = declare_dependency(link_with : rtp_glue_lib, include_directories : top_inc,
  dependencies : [gst_dep, kernel_receive_time_dep, plugin_find_dep])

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
