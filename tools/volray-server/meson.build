# volray-server: the RTSP server with a session (media, camera, controller)
# per client (gst-rtsp-server; optional: without libgstrtspserver-1.0-dev
# neither it nor its tests are built).
if rtspserver_dep.found()
  volray_server_lib = static_library('volrayserver', 'volray_server.cpp',
    include_directories : top_inc, dependencies : [rtspserver_dep, gstrtp_dep, gst_dep, gstbase_dep, gio_dep, dependency('gstreamer-rtsp-1.0')])
  volray_server_dep = declare_dependency(link_with : volray_server_lib, include_directories : top_inc,
    dependencies : [rtspserver_dep, gstrtp_dep, gst_dep, gstbase_dep, gio_dep, dependency('gstreamer-rtsp-1.0')])
  volray_server_exe = executable('volray-server', 'volray_server_main.cpp',
    dependencies : [volray_server_dep], install : true)
endif
