# Control: error model, training fit, sampling / compression / interrupt
# control, bandwidth estimation and the per-frame controller (docs/control.md).
# Plain C++ with Eigen; no GStreamer or GL here.
control_sources = files(
  'alpha_grid.cpp',
  'bandwidth_estimator.cpp',
  'block_deviation.cpp',
  'compression_control.cpp',
  'cubic_ridge.cpp',
  'delay_gradient.cpp',
  'error_model.cpp',
  'frame_controller.cpp',
  'frame_request.cpp',
  'interrupt_control.cpp',
  'refinement_outlook.cpp',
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
