# SPDX-License-Identifier: LGPL-2.1-or-later
# The GL renderer against an independent CPU reference (needs EGL: Mesa
# surfaceless on machines without a GPU).
test('raycaster',
  executable('test_raycaster', 'test_raycaster.cpp', 'reference_raycaster.cpp',
    dependencies : [render_dep, gtest_dep]),
  env : base_test_env, suite : 'unit', timeout : test_timeout)

test('progressive_grid',
  executable('test_progressive', 'test_progressive.cpp',
    dependencies : [render_core_dep, gtest_dep]),
  suite : 'unit', timeout : test_timeout)

# The volume and transfer function cache behind volraysrc (no GL: a recorder
# stands in for the renderer).
test('scene_cache',
  executable('test_scene_cache', 'test_scene_cache.cpp',
    dependencies : [render_core_dep, zlib_dep, gtest_dep]),
  suite : 'unit', timeout : test_timeout)

# The process-wide volume cache the scene caches share (sessions of volray-server).
test('volume_cache',
  executable('test_volume_cache', 'test_volume_cache.cpp',
    dependencies : [render_core_dep, gtest_dep]),
  suite : 'unit', timeout : test_timeout)

# Empty-space skipping and the gradient volume (the GL part needs EGL).
test('render_fast_paths',
  executable('test_fast_paths', 'test_fast_paths.cpp', 'reference_raycaster.cpp',
    dependencies : [render_dep, gtest_dep]),
  env : base_test_env, suite : 'unit', timeout : test_timeout)

# Bricking: the layout rule, and bricked renders against one texture (the GL
# part needs EGL).
test('render_bricks',
  executable('test_bricks', 'test_bricks.cpp',
    dependencies : [render_dep, gtest_dep]),
  env : base_test_env, suite : 'unit', timeout : test_timeout)

# The orbit camera's focal point and pan (the rendering part needs EGL).
test('camera_pan',
  executable('test_camera', 'test_camera.cpp', 'reference_raycaster.cpp',
    dependencies : [render_dep, gtest_dep]),
  env : base_test_env, suite : 'unit', timeout : test_timeout)
