# GstCheck / GstHarness tests of the elements.
check_deps = [gstcheck_dep, gstbalance_common_dep, gstvideo_dep, gstrtp_dep]

test('volraysrc',
  executable('check_volraysrc', 'volraysrc.cpp', dependencies : check_deps),
  env : base_test_env + {'GST_REGISTRY' : meson.current_build_dir() / 'volraysrc.registry'},
  suite : 'check', timeout : test_timeout, depends : gstbalance)

subdir('codec')

subdir('remote')
subdir('eval')

subdir('steer')
