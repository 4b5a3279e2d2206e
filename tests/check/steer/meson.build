# SPDX-License-Identifier: LGPL-2.1-or-later
# GstCheck tests of balanceenc's controller (docs/design/balanceenc.md).
foreach t : ['steer', 'twcc_loopback', 'tcp_feedback', 'refine_at_scale', 'rate_change', 'still_exact', 'still_remote']
  env = base_test_env + {
    'GST_REGISTRY' : meson.current_build_dir() / t + '.registry',
    'BALANCE_MODEL_FILE' : meson.project_source_root() / 'control' / 'models' / 'default-error-model.bin',
  }
  # rate_change times frames on a shaped loopback against T: beside the session
  # script tests on the 2 cores its TWCC estimate fell to 0.42..0.55 of the
  # rate in the last requests (alone 0.86..0.93), so it runs alone.
  test(t,
    executable('test_' + t, 'test_' + t + '.cpp', dependencies : check_deps + [frame_request_dep, gio_dep, dependency('gstreamer-app-1.0')], include_directories : top_inc),
    env : env, suite : 'check', timeout : test_timeout, depends : gstbalance, is_parallel : t != 'rate_change')
endforeach

# Not a test: the still-view measurement of docs/results/still-views.md.
executable('measure_still_exact', 'measure_still_exact.cpp', dependencies : check_deps + [gio_dep])
