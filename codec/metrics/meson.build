# SPDX-License-Identifier: LGPL-2.1-or-later
# Image quality metrics (PSNR, SSIM, MS-SSIM) for the evaluation; plain C++.
metrics_lib = static_library('balancemetrics', files('image_metrics.cpp'),
  include_directories : top_inc, override_options : ['optimization=3'], pic : true)
metrics_dep = declare_dependency(link_with : metrics_lib, include_directories : top_inc)
