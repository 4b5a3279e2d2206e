# SPDX-License-Identifier: LGPL-2.1-or-later
train_model_exe = executable('train-model', 'train_model.cpp', 'floor_report.cpp',
  cpp_args : ['-DBALANCE_SOURCE_ROOT="@0@"'.format(meson.project_source_root())],
  dependencies : [render_dep, codec_dep, control_dep, json_writer_dep])

# Smoke test: a tiny training run must produce a model file balanceenc can
# load, and balanceenc must load it (smoke_test.py).
if get_option('tests').allowed()
  test('train_model_smoke', python,
    args : [files('smoke_test.py'), train_model_exe.full_path(), find_program('gst-launch-1.0').full_path(),
            meson.current_build_dir() / 'smoke'],
    env : {'GST_PLUGIN_SYSTEM_PATH_1_0' : '',
           'GST_PLUGIN_PATH_1_0' : plugin_build_dir + ':' + gst_dep.get_variable(pkgconfig : 'pluginsdir'),
           'GST_REGISTRY' : meson.current_build_dir() / 'train-model-smoke.registry'},
    depends : [train_model_exe, gstbalance], suite : 'unit', timeout : 180)
endif
