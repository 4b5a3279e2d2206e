# SPDX-License-Identifier: LGPL-2.1-or-later
# Test environment after gst-plugins-good's tests/check/meson.build: only our
# build tree and the system plugin directory, and a private registry per test.
gst_pluginsdir = gst_dep.get_variable(pkgconfig : 'pluginsdir')
tests_data_dir = meson.current_source_dir() / 'data'
# Real volumes unpacked from Debian packages by tests/data/fetch.sh (see there).
tests_cache_dir = meson.current_source_dir() / 'data' / 'cache'

test_timeout = 120

# Returns an environment for one test (call with the test's name).
base_test_env = {
  'GST_PLUGIN_SYSTEM_PATH_1_0' : '',
  'GST_PLUGIN_PATH_1_0' : plugin_build_dir + ':' + gst_pluginsdir,
  'GST_STATE_IGNORE_ELEMENTS' : '',
  'CK_DEFAULT_TIMEOUT' : '60',
  'GST_DEBUG' : '*:1',
  'LIBGL_ALWAYS_SOFTWARE' : '',
  'BALANCE_TEST_DATA' : tests_data_dir,
  'BALANCE_TEST_CACHE' : tests_cache_dir,
}

subdir('unit')
subdir('check')
subdir('docs')

# The C++ style of the tree (.clang-format), checked rather than hoped for.
test('clang_format', find_program('sh'), args : [meson.project_source_root() / 'tools' / 'check-format.sh'],
     suite : 'lint', timeout : 120)
