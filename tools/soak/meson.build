# SPDX-License-Identifier: LGPL-2.1-or-later
# The soak (docs/dev/testing.md, "Soak"): a 10-minute
# loopback session with 2 % loss and a moving camera (soak), and the
# NULL -> PLAYING -> NULL cycles of every element for a leak checker
# (state-cycles).  Suites `soak` and `leak`; the default test setup leaves
# them out (meson.build at the top): `meson test -C build --suite soak`.
gio_soak_dep = dependency('gio-2.0')
gstapp_soak_dep = dependency('gstreamer-app-1.0')
soak_exe = executable('soak', 'soak.cpp',
  dependencies : [rtp_glue_dep, gstapp_soak_dep, gstvideo_dep, gio_soak_dep], include_directories : top_inc)
state_cycles_exe = executable('state-cycles', 'state_cycles.cpp', dependencies : [gst_dep, plugin_find_dep])

if get_option('tests').allowed()
  soak_env = {
    'GST_PLUGIN_SYSTEM_PATH_1_0' : '',
    'GST_PLUGIN_PATH_1_0' : plugin_build_dir + ':' + gst_dep.get_variable(pkgconfig : 'pluginsdir'),
    'GST_REGISTRY' : meson.current_build_dir() / 'soak.registry',
    'GST_DEBUG' : '*:1',
  }
  test('soak', soak_exe,
    args : ['--duration', '600', '--warmup', '60', '--sample', '5', '--stall', '2',
            '--json', meson.current_build_dir() / 'soak.json'],
    env : soak_env, depends : [gstbalance], suite : 'soak', timeout : 900, is_parallel : false)
  # In an ASan build (meson setup build-asan -Db_sanitize=address) the leak
  # checker runs at exit with tools/soak/lsan.supp; GST_REGISTRY_FORK=no keeps
  # the plugin scan in this process, and the plugin path holds only the two
  # system plugins the chains use (every system plugin loaded under ASan costs
  # minutes and brings its own one-time allocations).  The slow unwinder
  # (fast_unwind_on_malloc=0) deadlocks in libgcc's unwinder inside llvmpipe's
  # threads: the default fast one is used.
  leak_plugins = custom_target('leak-plugins', output : 'leak-plugins', build_by_default : false,
    command : ['sh', '-c', 'mkdir -p "$1" && ln -sf "$2/libgstcoreelements.so" "$2/libgstvideotestsrc.so" "$1/"',
               'sh', '@OUTPUT@', gst_dep.get_variable(pkgconfig : 'pluginsdir')])
  test('state_cycles', state_cycles_exe,
    args : ['--cycles', '100'],
    env : soak_env + {
      'GST_PLUGIN_PATH_1_0' : plugin_build_dir + ':' + leak_plugins.full_path(),
      'GST_REGISTRY' : meson.current_build_dir() / 'state-cycles.registry',
      'GST_REGISTRY_FORK' : 'no',
      'ASAN_OPTIONS' : 'detect_leaks=1:malloc_context_size=30',
      'LSAN_OPTIONS' : 'suppressions=' + meson.current_source_dir() / 'lsan.supp' + ':print_suppressions=1',
    },
    depends : [gstbalance, state_cycles_exe, leak_plugins], suite : 'leak', timeout : 1800, is_parallel : false)
endif
