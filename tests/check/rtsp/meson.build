# SPDX-License-Identifier: LGPL-2.1-or-later
# tools/volray-server with rtspsrc clients in the same process (small frames):
# separate views, requests bound to their session, 401, bad requests counted,
# a client leaving, 20 connect/disconnect cycles at flat memory.  Only where
# gst-rtsp-server is installed.
if rtspserver_dep.found()
  test('rtsp_server',
    executable('test_rtsp_server', 'test_rtsp_server.cpp',
      dependencies : check_deps + [volray_server_dep, frame_request_dep,
        dependency('gstreamer-app-1.0'), dependency('gstreamer-rtsp-1.0')],
      include_directories : top_inc),
    env : base_test_env + {'GST_REGISTRY' : meson.current_build_dir() / 'rtsp_server.registry'},
    suite : 'check', timeout : 300, depends : gstbalance, is_parallel : false)
endif

# volray-server's SET_PARAMETER body parser alone: decoded requests, other
# parameters named back, truncated, NUL-cut, oversized and garbage bodies.
if rtspserver_dep.found()
  test('set_parameter_body',
    executable('test_set_parameter_body', 'test_set_parameter_body.cpp',
      dependencies : [set_parameter_body_dep, gtest_dep], include_directories : top_inc),
    suite : 'unit', timeout : test_timeout)
endif

# volray-server's browser side (--http) with libsoup clients in the same
# process: logins (401), the listing, WebSocket sessions whose frames decode,
# steering, two views, malformed messages counted, sessions ending with their
# sockets.  Only where libsoup 3 is installed.
if rtspserver_dep.found() and soup_dep.found()
  test('web_server',
    executable('test_web_server', 'test_web_server.cpp',
      dependencies : check_deps + [volray_server_dep, frame_request_dep, codec_dep, soup_dep],
      include_directories : top_inc),
    env : base_test_env + {'GST_REGISTRY' : meson.current_build_dir() / 'web_server.registry'},
    suite : ['check', 'web'], timeout : 180, is_parallel : false, depends : gstbalance)
endif

# The page from the real server in headless Chromium and Firefox
# (tests/web): frames, a drag, a pan, two tabs, a malformed message, a wrong
# password.  Exit 77 (skipped) without the browser or tests/web/node_modules.
web_node = find_program('node', required : false)
if rtspserver_dep.found() and soup_dep.found() and web_node.found() and wasm_why == ''
  foreach browser : [['web_server_browser', 'chromium'], ['web_server_browser_firefox', 'firefox']]
    test(browser[0], web_node,
      args : [meson.project_source_root() / 'tests' / 'web' / 'server_browser_test.mjs', volray_server_exe],
      env : base_test_env + {'BALANCE_BROWSER' : browser[1]}, depends : [gstbalance, wasm_decoder],
      suite : ['check', 'web'], timeout : 120, is_parallel : false)
  endforeach
endif
