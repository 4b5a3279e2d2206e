# SPDX-License-Identifier: LGPL-2.1-or-later
# Plain unit tests of the libraries (no GStreamer types).
subdir('codec')
subdir('control')
subdir('io')

test('block_levels',
  executable('test_block_levels', 'test_block_levels.cpp', dependencies : [codec_dep, gtest_dep]),
  suite : 'unit', timeout : test_timeout)
subdir('render')
subdir('metrics')
