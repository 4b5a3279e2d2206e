# SPDX-License-Identifier: LGPL-2.1-or-later
# GstCheck / GstHarness tests of the elements.
check_deps = [gstcheck_dep, gstbalance_common_dep, gstvideo_dep, gstrtp_dep]

test('volraysrc',
  executable('check_volraysrc', 'volraysrc.cpp', dependencies : check_deps),
  env : base_test_env + {'GST_REGISTRY' : meson.current_build_dir() / 'volraysrc.registry'},
  suite : 'check', timeout : test_timeout, depends : gstbalance)

# volraysrc's typed properties (enums, GstValueArray vectors, the shared camera).
test('volraysrc_properties',
  executable('check_volraysrc_properties', 'volraysrc_properties.cpp', dependencies : check_deps),
  env : base_test_env + {'GST_REGISTRY' : meson.current_build_dir() / 'volraysrc_properties.registry'},
  suite : 'check', timeout : test_timeout, depends : gstbalance)

# volraysrc's frame schedule alone (its repeat wait on a test clock).
test('frame_scheduler',
  executable('check_frame_scheduler', 'frame_scheduler.cpp',
    meson.project_source_root() / 'gst' / 'volray_frame_scheduler.cpp', dependencies : check_deps),
  env : base_test_env + {'GST_REGISTRY' : meson.current_build_dir() / 'frame_scheduler.registry'},
  suite : 'check', timeout : test_timeout)

# On the real MRI head of tests/data/fetch.sh; exits 77 (skipped) without it.
test('volraysrc_real_volume',
  executable('check_volraysrc_real_volume', 'volraysrc_real_volume.cpp', dependencies : check_deps),
  env : base_test_env + {'GST_REGISTRY' : meson.current_build_dir() / 'volraysrc_real_volume.registry'},
  suite : 'check', timeout : test_timeout, depends : gstbalance)

# docs/user/elements.md's property tables against gst-inspect-1.0 of the built plugin
# (tools/gen-property-docs.py); `ninja -C build property-docs` rewrites them.
gen_property_docs = meson.project_source_root() / 'tools' / 'gen-property-docs.py'
usage_md = meson.project_source_root() / 'docs' / 'user' / 'elements.md'
gst_inspect = find_program('gst-inspect-1.0')
property_docs_env = base_test_env + {'GST_REGISTRY' : meson.current_build_dir() / 'property_docs.registry'}
test('property_docs', python,
  args : [gen_property_docs, '--gst-inspect', gst_inspect.full_path(), '--check', usage_md],
  env : property_docs_env, suite : 'check', timeout : test_timeout, depends : gstbalance)
run_target('property-docs',
  command : [python, gen_property_docs, '--gst-inspect', gst_inspect.full_path(), '--update', usage_md],
  env : property_docs_env, depends : gstbalance)

subdir('codec')

subdir('remote')
subdir('eval')

subdir('steer')

subdir('rtsp')

# render-bench peer (tools/render-bench/vtk_peer.py) on a tiny volume: images
# produced, at the right sizes, alike to volraysrc's; skipped (77) without
# python3-vtk9 or xvfb-run.
test('render_peer', find_program('check_render_peer.py'),
  args : [render_bench.full_path(), meson.current_build_dir() / 'render_peer'],
  suite : ['check', 'bench'], timeout : test_timeout, depends : render_bench)
subdir('tools')
