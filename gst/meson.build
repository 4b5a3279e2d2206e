# The plugin: element glue only.  The algorithms live in render/, codec/, control/.
gio_dep = dependency('gio-2.0')
gst_plugin_deps = [gst_dep, gstbase_dep, gstvideo_dep, gstrtp_dep, glib_dep]

# The meta and the steering protocol are shared by the elements and by tests.
gstbalance_common = static_library('gstbalancecommon',
  files('gstvolraymeta.cpp', 'steering.cpp'),
  include_directories : top_inc, dependencies : gst_plugin_deps, pic : true)
gstbalance_common_dep = declare_dependency(link_with : gstbalance_common,
  include_directories : top_inc, dependencies : gst_plugin_deps)

plugin_sources = files('plugin.cpp')
plugin_args = []
# volraysrc (render work):
plugin_sources += files('gstvolraysrc.cpp', 'volraysrc_settings.cpp', 'volraysrc_stream.cpp', 'volraysrc_remote.cpp',
  'volray_frame_scheduler.cpp')
# balanceenc / balancedec (codec work):
plugin_sources += files('gstbalanceenc.cpp', 'gstbalancedec.cpp')
# Their RTP payloader and depayloader (slices, codec/rtp_format.h):
plugin_sources += files('gstrtpbalancepay.cpp', 'gstrtpbalancedepay.cpp')

# Remote sessions: volraysrc's request receiver and the client-side volraynav
# element (the back-channel message is control/frame_request).
plugin_sources += files('volray_request_receiver.cpp', 'gstvolraynav.cpp', 'volraynav_sender.cpp',
  'volraynav_socket.cpp', 'volraynav_rtsp.cpp', 'volray_camera_props.cpp')

# Evaluation (eval work): the bottleneck-link shaper.
plugin_sources += files('gstbalanceshaper.cpp')

# Control (steer work): balanceenc's controller glue, its link feedback and the shipped error model,
# read from the source tree when the plugin runs from this build tree and from
# the installed data directory otherwise.
plugin_sources += files('balance_controller_glue.cpp', 'balance_link_feedback.cpp', 'balance_tcp_feedback.cpp')
balance_model_file = 'default-error-model.bin'
balance_model_install_dir = get_option('datadir') / 'gst-balance'
install_data('../control/models' / balance_model_file, install_dir : balance_model_install_dir)
plugin_args += [
  '-DBALANCE_BUILD_ROOT="@0@"'.format(meson.project_build_root()),
  '-DBALANCE_MODEL_SOURCE_PATH="@0@"'.format(meson.project_source_root() / 'control' / 'models' / balance_model_file),
  '-DBALANCE_MODEL_INSTALLED_PATH="@0@"'.format(get_option('prefix') / balance_model_install_dir / balance_model_file),
]

gstbalance = library('gstbalance', plugin_sources,
  cpp_args : plugin_args + ['-DPACKAGE="gst-balance"', '-DVERSION="@0@"'.format(meson.project_version())],
  include_directories : top_inc,
  dependencies : [gstbalance_common_dep, render_dep, codec_dep, control_dep, gio_dep],
  install : true, install_dir : plugins_install_dir)
plugin_build_dir = meson.current_build_dir()
