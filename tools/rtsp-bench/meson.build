# SPDX-License-Identifier: LGPL-2.1-or-later
# rtsp-bench: 1..N viewers of a volray-server child process (docs/results/evaluation.md,
# "Many viewers").  A bench, not a test.
if rtspserver_dep.found()
  rtsp_bench_exe = executable('rtsp-bench', 'rtsp_bench.cpp',
    dependencies : [gst_dep, dependency('gstreamer-app-1.0'), metrics_dep, plugin_find_dep], include_directories : top_inc)
endif
# rtsp-trace: a request's frame timed stage by stage, server and client in one
# process (docs/results/evaluation.md, "Many viewers").  A bench, not a test.
if rtspserver_dep.found()
  rtsp_trace_exe = executable('rtsp-trace', 'rtsp_trace.cpp',
    dependencies : [volray_server_dep, plugin_find_dep, frame_request_dep, gstbalance_common_dep, gstrtp_dep],
    include_directories : top_inc)
endif
