# SPDX-License-Identifier: LGPL-2.1-or-later
# Unit tests of control/ (docs/design/control.md).
control_tests = {
  'control_error_model' : 'test_error_model.cpp',
  'control_block_sigmas' : 'test_block_sigmas.cpp',
  'control_sampling' : 'test_sampling_control.cpp',
  'control_compression' : 'test_compression_control.cpp',
  'control_bandwidth' : 'test_bandwidth_estimator.cpp',
  'control_bandwidth_jitter' : 'test_bandwidth_under_jitter.cpp',
  'control_delay_gradient' : 'test_delay_gradient.cpp',
  'control_frame_controller' : 'test_frame_controller.cpp',
  'control_delivery_tracker' : 'test_delivery_tracker.cpp',
  'control_encode_cost' : 'test_encode_cost.cpp',
  'control_quantization_error' : 'test_quantization_error.cpp',
  'control_rate_sample_pool' : 'test_rate_sample_pool.cpp',
  'control_request_latency' : 'test_request_latency.cpp',
  'control_quantile' : 'test_quantile.cpp',
  'control_floor_calibration' : 'test_floor_calibration.cpp',
  'control_pacer' : 'test_pacer.cpp',
  'control_busy_delivery' : 'test_busy_delivery.cpp',
  'control_bandwidth_paced' : 'test_bandwidth_paced.cpp',
  'control_packet_groups' : 'test_packet_groups.cpp',
}
foreach name, src : control_tests
  test(name,
    executable('test_' + name, src, dependencies : [control_dep, gtest_dep]),
    suite : 'unit', timeout : test_timeout,
    env : base_test_env + {'GST_REGISTRY' : meson.current_build_dir() / name + '.registry',
      'BALANCE_MODEL_FILE' : meson.project_source_root() / 'control' / 'models' / 'default-error-model.bin'})
endforeach

# The remote-session back channel message (remote work; library in gst/meson.build).
test('control_frame_request',
  executable('test_control_frame_request', 'test_frame_request.cpp',
    dependencies : [frame_request_dep, gtest_dep]),
  suite : 'unit', timeout : test_timeout)
