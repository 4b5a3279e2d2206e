# SPDX-License-Identifier: LGPL-2.1-or-later
# Volume I/O, datasets, transfer functions and camera paths (plain C++, no GL).
subdir('io')

# The GLSL stages, embedded into the library at build time.
shader_files = files(
  'shaders/common.glsl',
  'shaders/ray_bounds_box.glsl', 'shaders/ray_bounds_clip.glsl',
  'shaders/ray_offset_none.glsl', 'shaders/ray_offset_jitter.glsl',
  'shaders/skip_none.glsl', 'shaders/skip_cells.glsl',
  'shaders/classify.glsl',
  'shaders/shade_none.glsl', 'shaders/shade_phong.glsl',
  'shaders/gradient_differences.glsl', 'shaders/gradient_volume.glsl', 'shaders/gradient.comp.glsl',
  'shaders/output_passes.glsl', 'shaders/output_displayed.glsl', 'shaders/output_image.glsl',
  'shaders/ray_sample.glsl', 'shaders/ray_scope_volume.glsl', 'shaders/ray_scope_brick.glsl',
  'shaders/raycast_core.glsl', 'shaders/raycast_all_passes.glsl',
  'shaders/resolve.comp.glsl', 'shaders/resolve_pixels.comp.glsl',
  'shaders/brick_sample.glsl', 'shaders/brick_output.glsl', 'shaders/brick_emit.glsl')
python = find_program('python3')
shader_cpp = custom_target('shader_sources',
  input : ['shaders/embed_shaders.py'] + shader_files,
  output : 'shader_sources.cpp',
  command : [python, '@INPUT0@', '@OUTPUT@', shader_files])

# Progressive bookkeeping, reconstruction and the scene (volume and transfer
# function) cache need no GL: a library of their own.
render_core_lib = static_library('balancerendercore',
  files('camera_navigation.cpp', 'empty_space.cpp', 'progressive.cpp', 'reconstruction.cpp', 'scene.cpp', 'scene_cache.cpp',
        'volume_cache.cpp'),
  include_directories : top_inc, dependencies : [codec_dep, volio_dep, glm_dep, eigen_dep], pic : true)
render_core_dep = declare_dependency(link_with : render_core_lib, include_directories : top_inc,
  dependencies : [codec_dep, volio_dep, glm_dep, eigen_dep])

render_lib = static_library('balancerender',
  files('bricks.cpp', 'brick_volume.cpp', 'egl_context.cpp', 'gl_objects.cpp', 'gradient_volume.cpp', 'raycaster.cpp', 'raycaster_bricks.cpp', 'renderer.cpp', 'skip_map.cpp',
        'volume_texture_cache.cpp') + [shader_cpp],
  include_directories : top_inc,
  dependencies : [render_core_dep, volio_dep, egl_dep, opengl_dep], pic : true)
render_dep = declare_dependency(link_with : render_lib, include_directories : top_inc,
  dependencies : [render_core_dep, volio_dep, egl_dep, opengl_dep])
