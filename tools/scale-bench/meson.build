# SPDX-License-Identifier: LGPL-2.1-or-later
# scale-bench: refinement at several frame sizes and the per-iteration cost by
# part (docs/results/iteration-cost.md).  A benchmark, not a test.
scale_bench_exe = executable('scale-bench', 'scale_bench.cpp',
  cpp_args : ['-DBALANCE_SOURCE_ROOT="@0@"'.format(meson.project_source_root())],
  dependencies : [plugin_find_dep, gstbalance_common_dep, dependency('gstreamer-app-1.0'), gstvideo_dep, metrics_dep, json_writer_dep],
  include_directories : top_inc)
