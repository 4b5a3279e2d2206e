# SPDX-License-Identifier: LGPL-2.1-or-later
# GstHarness / GstCheck tests of balanceenc and balancedec.
foreach t : ['balance_elements', 'balance_vs_jpeg', 'balance_rtp', 'balance_payloader']
  env = base_test_env + {'GST_REGISTRY' : meson.current_build_dir() / t + '.registry'}
  test(t,
    executable('test_' + t, 'test_' + t + '.cpp',
      dependencies : check_deps + [codec_dep, dependency('libjpeg')],
      include_directories : top_inc),
    env : env, suite : 'check', timeout : test_timeout)
endforeach

# Retransmission over loopback UDP, receiver from tools/rtp-client.
test('balance_rtx',
  executable('test_balance_rtx', 'test_balance_rtx.cpp',
    dependencies : check_deps + [rtp_glue_dep], include_directories : top_inc),
  env : base_test_env + {'GST_REGISTRY' : meson.current_build_dir() / 'balance_rtx.registry'},
  suite : 'check', timeout : test_timeout)
