# eval-bench: the paper's Table 5 on a shaped link, with x264 and JPEG baselines
# (docs/results.md).  The quick mode is the CI smoke test (suite 'bench').
gstapp_dep = dependency('gstreamer-app-1.0')
# Where the bench finds the plot script and the real volumes of tests/data/cache.
eval_bench_args = ['-DEVAL_BENCH_SOURCE_ROOT="' + meson.project_source_root() + '"']

# The parts without GStreamer, unit-tested in tests/check/eval.
eval_bench_util_lib = static_library('evalbenchutil', 'baseline_sweep.cpp', 'steps.cpp', include_directories : top_inc)
eval_bench_util_dep = declare_dependency(link_with : eval_bench_util_lib, include_directories : top_inc,
  dependencies : [json_writer_dep])

eval_bench_exe = executable('eval-bench',
  'main.cpp',
  'calibration.cpp', 'configurations.cpp', 'scales.cpp',        # what runs
  'pipelines.cpp', 'frame_capture.cpp', 'references.cpp', 'scoring.cpp',
  'run.cpp', 'run_inprocess.cpp', 'run_netns.cpp', 'netns_link.cpp', 'netns_roles.cpp',
  'fig1.cpp',
  'summary.cpp', 'report_table.cpp', 'report_json.cpp', 'plot_script.cpp',  # what it reports
  'estimation.cpp', 'steps_report.cpp',
  cpp_args : eval_bench_args,
  dependencies : [gstbalance_common_dep, gstapp_dep, gstrtp_dep, gstvideo_dep, codec_dep, control_dep, metrics_dep,
                  eval_bench_util_dep],
  include_directories : top_inc)

if get_option('tests').allowed()
  eval_bench_quick_dir = meson.current_build_dir() / 'quick'
  test('eval_bench_quick', find_program('check_quick.py'),
    args : [eval_bench_exe.full_path(), eval_bench_quick_dir],
    env : {'GST_PLUGIN_SYSTEM_PATH_1_0' : '',
           'GST_PLUGIN_PATH_1_0' : plugin_build_dir + ':' + gst_dep.get_variable(pkgconfig : 'pluginsdir'),
           'GST_REGISTRY' : meson.current_build_dir() / 'eval-bench.registry', 'GST_DEBUG' : '*:1'},
    depends : [eval_bench_exe, gstbalance], suite : 'bench', timeout : 300)
  # The kernel-shaped link (network namespaces, tc tbf); skipped (77) unless root.
  test('eval_bench_netns', find_program('check_netns.py'),
    args : [eval_bench_exe.full_path(), meson.current_build_dir() / 'netns'],
    env : {'GST_PLUGIN_SYSTEM_PATH_1_0' : '',
           'GST_PLUGIN_PATH_1_0' : plugin_build_dir + ':' + gst_dep.get_variable(pkgconfig : 'pluginsdir'),
           'GST_REGISTRY' : meson.current_build_dir() / 'eval-bench-netns.registry', 'GST_DEBUG' : '*:1'},
    depends : [eval_bench_exe, gstbalance], suite : 'bench', timeout : 300, is_parallel : false)
  # The same link with RTCP / TWCC back to balanceenc (--feedback) and the steps scenario.
  test('eval_bench_feedback', find_program('check_feedback.py'),
    args : [eval_bench_exe.full_path(), meson.current_build_dir() / 'feedback'],
    env : {'GST_PLUGIN_SYSTEM_PATH_1_0' : '',
           'GST_PLUGIN_PATH_1_0' : plugin_build_dir + ':' + gst_dep.get_variable(pkgconfig : 'pluginsdir'),
           'GST_REGISTRY' : meson.current_build_dir() / 'eval-bench-feedback.registry', 'GST_DEBUG' : '*:1'},
    depends : [eval_bench_exe, gstbalance], suite : 'bench', timeout : 300, is_parallel : false)
endif
