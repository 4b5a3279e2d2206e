# SPDX-License-Identifier: LGPL-2.1-or-later
# The plugins: element glue only.  The algorithms live in render/, codec/, control/.
# Split by what they need: "balance" (the codec and RTP elements) no EGL or GL,
# "volray" (volraysrc, volraynav) the renderer, "balanceeval" (balanceshaper, the
# test-only link model) nothing of the project and is not installed.  All are built into
# this directory, which the tests, `meson devenv` and the scripts put on
# GST_PLUGIN_PATH (plugin_build_dir).
gio_dep = dependency('gio-2.0')
gst_plugin_deps = [gst_dep, gstbase_dep, gstvideo_dep, gstrtp_dep, glib_dep]

# The meta and the steering protocol are shared by the elements and by tests.
gstbalance_common = static_library('gstbalancecommon',
  files('gstvolraymeta.cpp', 'steering.cpp'),
  include_directories : top_inc, dependencies : gst_plugin_deps, pic : true)
gstbalance_common_dep = declare_dependency(link_with : gstbalance_common,
  include_directories : top_inc, dependencies : gst_plugin_deps)

# GST_PLUGIN_DEFINE's package and origin (no URL: the project has no home page).
plugin_args = ['-DPACKAGE="gst-balance"', '-DVERSION="@0@"'.format(meson.project_version()),
  '-DGST_PACKAGE_ORIGIN="gst-balance"']

# "balance": balanceenc / balancedec (codec work) and their RTP payloader and
# depayloader (slices, codec/rtp_format.h).
balance_plugin_sources = files('plugin_balance.cpp', 'gstbalanceenc.cpp', 'gstbalancedec.cpp',
  'gstrtpbalancepay.cpp', 'gstrtpbalancedepay.cpp', 'buffer_pool_warm.cpp')
# Control (steer work): balanceenc's properties, its controller glue, its messages, its link
# feedback and the shipped error model, read from the source tree when the
# plugin runs from this build tree and from the installed data directory otherwise.
balance_plugin_sources += files('balance_enc_settings.cpp', 'balance_controller_glue.cpp', 'balance_enc_messages.cpp',
  'balance_link_feedback.cpp', 'balance_tcp_feedback.cpp')
balance_model_file = 'default-error-model.bin'
balance_model_install_dir = get_option('datadir') / 'gst-balance'
install_data('../control/models' / balance_model_file, install_dir : balance_model_install_dir)
balance_plugin_args = plugin_args + [
  '-DBALANCE_BUILD_ROOT="@0@"'.format(meson.project_build_root()),
  '-DBALANCE_MODEL_SOURCE_PATH="@0@"'.format(meson.project_source_root() / 'control' / 'models' / balance_model_file),
  '-DBALANCE_MODEL_INSTALLED_PATH="@0@"'.format(get_option('prefix') / balance_model_install_dir / balance_model_file),
]
gstbalance_plugin = library('gstbalance', balance_plugin_sources,
  cpp_args : balance_plugin_args,
  include_directories : top_inc,
  dependencies : [gstbalance_common_dep, codec_dep, control_dep, gio_dep],
  install : true, install_dir : plugins_install_dir)

# "volray": volraysrc (render work):
volray_plugin_sources = files('plugin_volray.cpp')
volray_plugin_sources += files('gstvolraysrc.cpp', 'volraysrc_settings.cpp', 'volraysrc_stream.cpp', 'volraysrc_remote.cpp',
  'volraysrc_view.cpp', 'volray_frame_scheduler.cpp')
# Remote sessions: volraysrc's request receiver and the client-side volraynav
# element (the back-channel message is control/frame_request).
volray_plugin_sources += files('volray_request_receiver.cpp', 'gstvolraynav.cpp', 'volraynav_sender.cpp',
  'volraynav_socket.cpp', 'volraynav_rtsp.cpp', 'volray_camera_props.cpp', 'volray_vector.cpp')
gstvolray_plugin = library('gstvolray', volray_plugin_sources,
  cpp_args : plugin_args,
  include_directories : top_inc,
  dependencies : [gstbalance_common_dep, render_dep, codec_dep, control_dep, gio_dep],
  install : true, install_dir : plugins_install_dir)

# "balanceeval" (eval work): balanceshaper, the bottleneck-link shaper, for tests and
# benches only.
gstbalanceeval_plugin = library('gstbalanceeval', files('plugin_balanceeval.cpp', 'gstbalanceshaper.cpp'),
  cpp_args : plugin_args,
  include_directories : top_inc,
  dependencies : gst_plugin_deps,
  install : false)

# What `depends :` of a test or tool that loads the plugins names: all of them.
gstbalance = [gstbalance_plugin, gstvolray_plugin, gstbalanceeval_plugin]
plugin_build_dir = meson.current_build_dir()
