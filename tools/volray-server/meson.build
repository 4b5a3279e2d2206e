# SPDX-License-Identifier: LGPL-2.1-or-later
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
  volray_server_sources = ['server_config.cpp', 'session_registry.cpp', 'rtsp_client.cpp', 'rtsp_thread_pool.cpp',
    'media_factory.cpp', 'volray_server.cpp']
  volray_server_args = []
  # The browser viewer (--http; web_server.h): with libsoup 3 only.  The
  # page's files are found in the source tree (the wasm in the build tree)
  # when the program runs from the build tree, in the data directory
  # otherwise (web/meson.build installs them there).
  if soup_dep.found()
    volray_server_deps += [soup_dep, dependency('gstreamer-app-1.0'), gstvideo_dep]
    volray_server_sources += ['web_server.cpp', 'web_session.cpp', 'web_socket_tap.cpp']
    volray_server_args += ['-DVOLRAY_HAVE_WEB=1',
      '-DVOLRAY_BUILD_ROOT="@0@"'.format(meson.project_build_root()),
      '-DVOLRAY_WEB_SOURCE_DIR="@0@"'.format(meson.project_source_root() / 'web'),
      '-DVOLRAY_WEB_BUILD_DIR="@0@"'.format(meson.project_build_root() / 'web'),
      '-DVOLRAY_WEB_INSTALLED_DIR="@0@"'.format(get_option('prefix') / get_option('datadir') / 'gst-balance' / 'web')]
  else
    message('volray-server: libsoup-3.0 not found: no browser viewer (--http)')
  endif
  volray_server_lib = static_library('volrayserver', volray_server_sources, cpp_args : volray_server_args,
    include_directories : top_inc, dependencies : volray_server_deps + [set_parameter_body_dep])
  volray_server_dep = declare_dependency(link_with : volray_server_lib, include_directories : top_inc,
    dependencies : volray_server_deps + [set_parameter_body_dep])
  volray_server_exe = executable('volray-server', 'volray_server_main.cpp', cpp_args : volray_server_args,
    dependencies : [volray_server_dep], install : true)
endif
