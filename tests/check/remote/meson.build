# Remote sessions (docs/usage.md): frame requests at volraysrc and volraynav, and
# whole sessions between pipelines on loopback.
remote_check_deps = check_deps + [frame_request_dep, gio_dep,
  dependency('gstreamer-app-1.0')]
foreach t : ['requests', 'session']
  test('remote_' + t,
    executable('test_remote_' + t, 'test_' + t + '.cpp', dependencies : remote_check_deps,
      include_directories : top_inc),
    env : base_test_env + {'GST_REGISTRY' : meson.current_build_dir() / 'remote_' + t + '.registry'},
    suite : 'check', timeout : test_timeout, depends : gstbalance, is_parallel : false)
endforeach
