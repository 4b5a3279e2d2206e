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
