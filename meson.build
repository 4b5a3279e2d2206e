# SPDX-License-Identifier: LGPL-2.1-or-later
project('gst-balance', 'cpp', 'c',
  version : '0.1.0',
  license : 'LGPL-2.1-or-later',
  meson_version : '>= 1.0.0',
  default_options : ['cpp_std=c++17', 'warning_level=2', 'buildtype=debugoptimized'])

gst_req = '>= 1.22.0'
gst_dep       = dependency('gstreamer-1.0', version : gst_req)
gstbase_dep   = dependency('gstreamer-base-1.0', version : gst_req)
gstvideo_dep  = dependency('gstreamer-video-1.0', version : gst_req)
gstrtp_dep    = dependency('gstreamer-rtp-1.0', version : gst_req)
# gst-rtsp-server: tools/volray-server and its tests, built only where it is.
rtspserver_dep = dependency('gstreamer-rtsp-server-1.0', version : gst_req, required : get_option('rtsp_server'))
# libsoup 3: volray-server's browser viewer (--http), built only where it is.
soup_dep      = dependency('libsoup-3.0', required : false)
gstcheck_dep  = dependency('gstreamer-check-1.0', version : gst_req, required : get_option('tests'))
glib_dep      = dependency('glib-2.0')
egl_dep       = dependency('egl')
opengl_dep    = dependency('opengl')
eigen_dep     = dependency('eigen3')
lz4_dep       = dependency('liblz4')
glm_dep       = dependency('glm')
zlib_dep      = dependency('zlib')
png_dep       = dependency('libpng')
thread_dep    = dependency('threads')
gtest_dep     = dependency('gtest', main : true, required : get_option('tests'))

cxx = meson.get_compiler('cpp')
# nifticlib ships no pkg-config file on Debian 12; its CMake package is found too,
# but the plain libraries are what we link.
niftiio_dep = cxx.find_library('niftiio', has_headers : ['nifti/nifti1_io.h'])
znz_dep     = cxx.find_library('znz')
nifti_dep   = declare_dependency(dependencies : [niftiio_dep, znz_dep, zlib_dep],
                                 include_directories : include_directories('/usr/include/nifti'))
# GDCM reads DICOM series, and is optional: without it a DICOM location is an
# error that says so (render/io/dicom_reader.cpp).  Debian 12's libgdcm-dev
# ships a CMake package and no pkg-config file, so meson finds it through cmake.
gdcm_dep = dependency('GDCM', method : 'cmake', modules : ['gdcmMSFF'], required : false).as_system()

add_project_arguments('-DGLM_FORCE_CXX17', '-DGST_USE_UNSTABLE_API', language : 'cpp')

plugins_install_dir = join_paths(get_option('libdir'), 'gstreamer-1.0')
top_inc = include_directories('.')

subdir('codec')
subdir('render')
subdir('control')
subdir('gst')
subdir('tools')
subdir('web')
subdir('fuzz')
if get_option('tests').allowed()
  subdir('tests')
  # The default `meson test` leaves out the long runs (tools/soak): the
  # 10-minute soak and the state cycles for the leak checker.  `--suite soak`
  # or `--suite leak` runs them.
  add_test_setup('default', exclude_suites : ['soak', 'leak'], is_default : true)
endif

# `meson devenv -C build` puts the uninstalled plugins on GStreamer's path, so
# gst-inspect-1.0 and gst-launch-1.0 find volraysrc, balanceenc and balancedec.
devenv = environment()
devenv.prepend('GST_PLUGIN_PATH', meson.current_build_dir() / 'gst')
meson.add_devenv(devenv)
