# SPDX-License-Identifier: LGPL-2.1-or-later
# codec-bench: balance codec vs jpegenc/jpegdec timings (docs/design/codec.md).  Needs
# the GstCheck library for GstHarness; not built without it.
if gstcheck_dep.found()
  codec_bench_exe = executable('codec-bench', 'codec_bench.cpp',
    dependencies : [codec_dep, gst_dep, gstcheck_dep, lz4_dep, plugin_find_dep],
    include_directories : top_inc)
endif
