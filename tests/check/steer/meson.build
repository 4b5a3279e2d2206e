# GstCheck tests of balanceenc's controller (docs/balanceenc-control.md).
foreach t : ['steer', 'twcc_loopback', 'tcp_feedback', 'refine_at_scale', 'rate_change']
  env = base_test_env + {
    'GST_REGISTRY' : meson.current_build_dir() / t + '.registry',
    'BALANCE_MODEL_FILE' : meson.project_source_root() / 'control' / 'models' / 'default-error-model.bin',
  }
  test(t,
    executable('test_' + t, 'test_' + t + '.cpp', dependencies : check_deps + [gio_dep, dependency('gstreamer-app-1.0')], include_directories : top_inc),
    env : env, suite : 'check', timeout : test_timeout, depends : gstbalance)
endforeach
