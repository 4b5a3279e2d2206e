# SPDX-License-Identifier: LGPL-2.1-or-later
# Metrics against their definitions and against ffmpeg's psnr / ssim filters.
test('metrics',
  executable('test_metrics', 'test_metrics.cpp', dependencies : [metrics_dep, gtest_dep]),
  suite : 'unit', timeout : test_timeout)
