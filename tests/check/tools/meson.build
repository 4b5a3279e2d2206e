# SPDX-License-Identifier: LGPL-2.1-or-later
# The tools from the command line (check_tool_cli.py): --help everywhere, the
# build's plugin found without GST_PLUGIN_PATH, volray-server's mount checks,
# rtp-client's defaults against pipelines/server-udp.sh.
tool_cli_check = files('check_tool_cli.py')
cli_tools = [eval_bench_exe, rtp_client_exe, rtp_server_exe, level_patterns_exe, train_model_exe, scale_bench_exe,
             soak_exe, state_cycles_exe]
if gstcheck_dep.found()
  cli_tools += [codec_bench_exe]
endif
if rtspserver_dep.found()
  cli_tools += [volray_server_exe, rtsp_bench_exe, rtsp_trace_exe]
endif
tool_cli_env = base_test_env + {'GST_REGISTRY' : meson.current_build_dir() / 'tool_cli.registry'}
test('tool_help', python, args : [tool_cli_check, 'help'] + cli_tools, env : tool_cli_env,
  depends : cli_tools, suite : 'check', timeout : test_timeout)
test('tool_finds_plugin', python, args : [tool_cli_check, 'plugin', state_cycles_exe],
  env : tool_cli_env + {'GST_PLUGIN_SYSTEM_PATH_1_0' : gst_pluginsdir,
                        'GST_REGISTRY' : meson.current_build_dir() / 'tool_plugin.registry'},
  depends : [gstbalance, state_cycles_exe], suite : 'check', timeout : test_timeout)
if rtspserver_dep.found()
  test('volray_server_mounts', python, args : [tool_cli_check, 'mounts', volray_server_exe], env : tool_cli_env,
    depends : [gstbalance, volray_server_exe], suite : 'check', timeout : test_timeout)
endif
test('rtp_client_defaults', python,
  args : [tool_cli_check, 'rtp', meson.project_source_root(), meson.project_build_root(), rtp_client_exe],
  env : tool_cli_env + {'GST_REGISTRY' : meson.current_build_dir() / 'rtp_defaults.registry'},
  depends : [gstbalance, rtp_client_exe, rtp_server_exe], suite : 'check', timeout : test_timeout,
  is_parallel : false)
# rtp-client's TWCC arrival times from the kernel (tools/common/kernel_receive_time.h):
# a datagram held in the socket keeps the time it arrived.
test('kernel_receive_time',
  executable('test_kernel_receive_time', 'test_kernel_receive_time.cpp',
    dependencies : [gstcheck_dep, kernel_receive_time_dep], include_directories : top_inc),
  env : base_test_env + {'GST_REGISTRY' : meson.current_build_dir() / 'kernel_receive_time.registry'},
  suite : 'check', timeout : test_timeout)
