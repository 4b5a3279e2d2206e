# rtsp-bench: 1..N viewers of a volray-server child process (docs/results.md,
# "Many viewers").  A bench, not a test.
if rtspserver_dep.found()
  executable('rtsp-bench', 'rtsp_bench.cpp',
    dependencies : [gst_dep, dependency('gstreamer-app-1.0'), metrics_dep], include_directories : top_inc)
endif
