# GstHarness / GstCheck tests of balanceenc and balancedec.
foreach t : ['balance_elements', 'balance_vs_jpeg', 'balance_rtp', 'balance_payloader']
  env = base_test_env + {'GST_REGISTRY' : meson.current_build_dir() / t + '.registry'}
  test(t,
    executable('test_' + t, 'test_' + t + '.cpp',
      dependencies : check_deps + [codec_dep, dependency('libjpeg')],
      include_directories : top_inc),
    env : env, suite : 'check', timeout : test_timeout)
endforeach
