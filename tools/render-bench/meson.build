# SPDX-License-Identifier: LGPL-2.1-or-later
# render-bench: the renderer's costs; `render-bench peer` against VTK's mappers
# (vtk_peer.py, run from the source tree); `render-bench scale` as the volume grows;
# `render-bench frame` the phases of a full render.
render_bench = executable('render-bench', 'render_bench.cpp', 'peer_bench.cpp', 'scale_bench.cpp', 'frame_bench.cpp',
  cpp_args : ['-DRENDER_BENCH_PEER_SCRIPT="' + meson.current_source_dir() / 'vtk_peer.py' + '"'],
  dependencies : [render_dep, png_write_dep, json_writer_dep])
# render-sample-cost: what one sample costs, per shader variant (docs/design/rendering.md).
executable('render-sample-cost', 'sample_cost.cpp', dependencies : [render_dep])
