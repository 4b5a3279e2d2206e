# SPDX-License-Identifier: LGPL-2.1-or-later
level_patterns_exe = executable('level-patterns', 'level_patterns.cpp', dependencies : [codec_dep, png_write_dep])
