# SPDX-License-Identifier: LGPL-2.1-or-later
# Control: error model, training fit, sampling / compression / interrupt
# control, bandwidth estimation and the per-frame controller (docs/design/control.md).
# Plain C++ with Eigen; no GStreamer or GL here.
# The readers of outside bytes (the model file, the back-channel message) by
# themselves, for the fuzz targets (fuzz/meson.build).
error_model_sources = files('alpha_grid.cpp', 'cubic_ridge.cpp', 'error_model.cpp')
frame_request_sources = files('frame_request.cpp')
control_sources = error_model_sources + frame_request_sources + files(
  'bandwidth_estimator.cpp',
  'busy_delivery.cpp',
  'base_delay.cpp',
  'block_deviation.cpp',
  'capacity_sampler.cpp',
  'receive_jitter.cpp',
  'compression_control.cpp',
  'delay_gradient.cpp',
  'delivery_tracker.cpp',
  'encode_cost.cpp',
  'frame_controller.cpp',
  'frame_error.cpp',
  'group_delay.cpp',
  'interrupt_control.cpp',
  'quantization_error.cpp',
  'rate_sample_pool.cpp',
  'packet_groups.cpp',
  'pacer.cpp',
  'rate_control.cpp',
  'refinement_outlook.cpp',
  'request_latency.cpp',
  'sampling_control.cpp',
  'sigma_tracker.cpp',
  'training_set.cpp',
)
control_lib = static_library('balancecontrol', control_sources,
  include_directories : top_inc, dependencies : [eigen_dep, codec_dep], pic : true)
control_dep = declare_dependency(link_with : control_lib, include_directories : top_inc,
  dependencies : [eigen_dep, codec_dep])

# The back-channel message alone (for code that needs nothing else of control/).
frame_request_dep = control_dep
