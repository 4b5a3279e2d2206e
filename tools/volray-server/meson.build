# volray-server: the RTSP server with a session (media, camera, controller)
# per client (gst-rtsp-server; optional: without libgstrtspserver-1.0-dev
# neither it nor its tests are built).
if rtspserver_dep.found()
  volray_server_deps = [plugin_find_dep, volio_dep, rtspserver_dep, gstrtp_dep, gst_dep, gstbase_dep, gio_dep, dependency('gstreamer-rtsp-1.0')]
  # What a SET_PARAMETER body asks for, alone (unit-tested without a server).
  set_parameter_body_lib = static_library('setparameterbody', 'set_parameter_body.cpp',
    include_directories : top_inc, dependencies : [glib_dep])
  set_parameter_body_dep = declare_dependency(link_with : set_parameter_body_lib, include_directories : top_inc,
    dependencies : [glib_dep])
  volray_server_lib = static_library('volrayserver',
    'server_config.cpp', 'session_registry.cpp', 'rtsp_client.cpp', 'media_factory.cpp', 'volray_server.cpp',
    include_directories : top_inc, dependencies : volray_server_deps + [set_parameter_body_dep])
  volray_server_dep = declare_dependency(link_with : volray_server_lib, include_directories : top_inc,
    dependencies : volray_server_deps + [set_parameter_body_dep])
  volray_server_exe = executable('volray-server', 'volray_server_main.cpp',
    dependencies : [volray_server_dep], install : true)
endif
