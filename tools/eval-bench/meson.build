# SPDX-License-Identifier: LGPL-2.1-or-later
# eval-bench: the paper's Table 5 on a shaped link, with x264 and JPEG baselines
# (docs/results/evaluation.md).  The quick mode is the CI smoke test (suite 'bench').
gstapp_dep = dependency('gstreamer-app-1.0')
# Where the bench finds the plot script and the real volumes of tests/data/cache.
eval_bench_args = ['-DEVAL_BENCH_SOURCE_ROOT="' + meson.project_source_root() + '"']

# The parts without GStreamer, unit-tested in tests/check/eval.
eval_bench_util_lib = static_library('evalbenchutil', 'baseline_sweep.cpp', 'steps.cpp', include_directories : top_inc)
eval_bench_util_dep = declare_dependency(link_with : eval_bench_util_lib, include_directories : top_inc,
  dependencies : [json_writer_dep])

eval_bench_exe = executable('eval-bench',
  'main.cpp', 'options.cpp',
  'calibration.cpp', 'configurations.cpp', 'scales.cpp',        # what runs
  'pipelines.cpp', 'frame_capture.cpp', 'references.cpp', 'scoring.cpp',
  'run.cpp', 'run_inprocess.cpp', 'run_netns.cpp', 'netns_link.cpp', 'netns_roles.cpp', 'cpu_hogs.cpp',
  'fig1.cpp',
  'summary.cpp', 'report_table.cpp', 'report_json.cpp', 'plot_script.cpp',  # what it reports
  'estimation.cpp', 'steps_report.cpp',
  cpp_args : eval_bench_args,
  dependencies : [plugin_find_dep, kernel_receive_time_dep, gstbalance_common_dep, gstapp_dep, gstrtp_dep, gstvideo_dep, codec_dep, control_dep, metrics_dep,
                  eval_bench_util_dep],
  include_directories : top_inc)
# Its smoke tests (quick, netns, feedback): tests/check/eval/meson.build.
