executable('render-bench', 'render_bench.cpp', dependencies : [render_dep])
