executable('render-bench', 'render_bench.cpp', dependencies : [render_dep])
executable('render-sample-cost', 'sample_cost.cpp', dependencies : [render_dep])
