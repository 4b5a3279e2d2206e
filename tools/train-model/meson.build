train_model_exe = executable('train-model', 'train_model.cpp',
  cpp_args : ['-DBALANCE_SOURCE_ROOT="@0@"'.format(meson.project_source_root())],
  dependencies : [render_dep, codec_dep, control_dep, json_writer_dep])

# Smoke test: a tiny training run must produce a model file balanceenc can load.
if get_option('tests').allowed()
  test('train_model_smoke', train_model_exe,
    args : ['--out', meson.current_build_dir() / 'smoke-model.bin', '--size', '48x32',
            '--volume-size', '16', '--poses', '2'],
    suite : 'unit', timeout : 120)
endif
