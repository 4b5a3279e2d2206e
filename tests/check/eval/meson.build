# The evaluation's link shaper (balanceshaper).
test('balanceshaper',
  executable('check_balanceshaper', 'test_shaper.cpp', dependencies : check_deps),
  env : base_test_env + {'GST_REGISTRY' : meson.current_build_dir() / 'balanceshaper.registry'},
  suite : 'check', timeout : test_timeout, depends : gstbalance)
