# SPDX-License-Identifier: LGPL-2.1-or-later
# Remote sessions (docs/user/remote-sessions.md): frame requests at volraysrc and volraynav, and
# whole sessions between pipelines on loopback.
remote_check_deps = check_deps + [frame_request_dep, gio_dep,
  dependency('gstreamer-app-1.0')]
foreach t : ['requests', 'session', 'rtsp_source']
  test('remote_' + t,
    executable('test_remote_' + t, 'test_' + t + '.cpp', dependencies : remote_check_deps,
      include_directories : top_inc),
    env : base_test_env + {'GST_REGISTRY' : meson.current_build_dir() / 'remote_' + t + '.registry'},
    suite : 'check', timeout : test_timeout, depends : gstbalance, is_parallel : false)
endforeach

# The session scripts themselves (pipelines/server-*.sh, client-*.sh) as
# subprocesses: UDP on loopback, TCP through a tc-shaped veth pair between two
# network namespaces (skipped, 77, where they cannot be made).
session_scripts_test = files('test_session_scripts.py')
foreach t : ['udp', 'tcp']
  test('session_scripts_' + t, python, args : [session_scripts_test, t],
    env : base_test_env + {
      'GST_REGISTRY' : meson.current_build_dir() / 'session_scripts_' + t + '.registry',
      'BALANCE_SOURCE_ROOT' : meson.project_source_root(),
      'BALANCE_BUILD_ROOT' : meson.project_build_root(),
    },
    suite : 'check', timeout : 240, depends : [gstbalance, rtp_server_exe, rtp_client_exe], is_parallel : false)
endforeach
