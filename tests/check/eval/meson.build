# SPDX-License-Identifier: LGPL-2.1-or-later
# The evaluation's link shaper (balanceshaper).
test('balanceshaper',
  executable('check_balanceshaper', 'test_shaper.cpp', dependencies : check_deps),
  env : base_test_env + {'GST_REGISTRY' : meson.current_build_dir() / 'balanceshaper.registry'},
  suite : 'check', timeout : test_timeout, depends : gstbalance)

# eval-bench's parts without GStreamer (tools/eval-bench): the JSON writer of
# results.json, the choice of the baselines' best split and the steps
# scenario's per-step figures.
foreach t : ['json_writer', 'baseline_sweep', 'steps']
  test('eval_' + t,
    executable('test_eval_' + t, 'test_' + t + '.cpp', dependencies : [eval_bench_util_dep, gtest_dep]),
    suite : ['unit', 'bench'], timeout : test_timeout)
endforeach

# tools/plots/plot_results.py's four subcommands on small documents;
# skipped (77) where /usr/bin/python3 has no matplotlib.  Five matplotlib
# processes: 8 s of CPU, but 67 s alone and over 120 s beside another test
# on the 2 shared cores at load 12, hence its own timeout.
test('plot_results_script', find_program('check_plot_script.py'),
  args : [meson.project_source_root() / 'tools' / 'plots' / 'plot_results.py', meson.current_build_dir() / 'plots'],
  suite : 'bench', timeout : 300)

# eval-bench itself (tools/eval-bench), checked by the Python scripts here on
# its results.json / steps.json.  The quick mode is the CI smoke test.
eval_bench_env = {'GST_PLUGIN_SYSTEM_PATH_1_0' : '',
                  'GST_PLUGIN_PATH_1_0' : plugin_build_dir + ':' + gst_pluginsdir, 'GST_DEBUG' : '*:1'}
test('eval_bench_quick', find_program('check_quick.py'),
  args : [eval_bench_exe.full_path(), meson.current_build_dir() / 'quick'],
  env : eval_bench_env + {'GST_REGISTRY' : meson.current_build_dir() / 'eval-bench.registry'},
  depends : [eval_bench_exe, gstbalance], suite : 'bench', timeout : 300)
# The kernel-shaped link (network namespaces, tc tbf); skipped (77) unless root.
test('eval_bench_netns', find_program('check_netns.py'),
  args : [eval_bench_exe.full_path(), meson.current_build_dir() / 'netns'],
  env : eval_bench_env + {'GST_REGISTRY' : meson.current_build_dir() / 'eval-bench-netns.registry'},
  depends : [eval_bench_exe, gstbalance], suite : 'bench', timeout : 300, is_parallel : false)
# The same link with RTCP / TWCC back to balanceenc (--feedback) and the steps scenario.
test('eval_bench_feedback', find_program('check_feedback.py'),
  args : [eval_bench_exe.full_path(), meson.current_build_dir() / 'feedback'],
  env : eval_bench_env + {'GST_REGISTRY' : meson.current_build_dir() / 'eval-bench-feedback.registry'},
  depends : [eval_bench_exe, gstbalance], suite : 'bench', timeout : 300, is_parallel : false)
# The TWCC estimate's bounds over tc tbf between network namespaces (rtp-server /
# rtp-client, idle and busy receiver); skipped (77) unless root.
test('estimate_netns', find_program('check_estimate_netns.py'),
  args : [rtp_server_exe.full_path(), rtp_client_exe.full_path()],
  env : eval_bench_env + {'GST_REGISTRY' : meson.current_build_dir() / 'estimate-netns.registry'},
  depends : [rtp_server_exe, rtp_client_exe, gstbalance], suite : 'bench', timeout : 300, is_parallel : false)
