level_patterns_exe = executable('level-patterns', 'level_patterns.cpp', dependencies : [codec_dep, png_write_dep])
