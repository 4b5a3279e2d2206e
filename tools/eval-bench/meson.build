# eval-bench: the paper's Table 5 on a shaped link, with x264 and JPEG baselines
# (docs/results.md).  The quick mode is the CI smoke test (suite 'bench').
gstapp_dep = dependency('gstreamer-app-1.0')

# The parts without GStreamer, unit-tested in tests/check/eval.
eval_bench_util_lib = static_library('evalbenchutil', 'json_writer.cpp', include_directories : top_inc)
eval_bench_util_dep = declare_dependency(link_with : eval_bench_util_lib, include_directories : top_inc)

eval_bench_exe = executable('eval-bench', 'eval_bench.cpp', 'fig1.cpp', 'netns_link.cpp', 'plot.cpp',
  dependencies : [gstbalance_common_dep, gstapp_dep, gstrtp_dep, gstvideo_dep, codec_dep, control_dep, metrics_dep, png_write_dep],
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
endif
