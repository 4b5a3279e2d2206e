# SPDX-License-Identifier: LGPL-2.1-or-later
# The codec library (plain C++): block levels (shared), transforms, quantization,
# bitstream, encoder and decoder.
codec_sources = files(
  'block_levels.cpp',
  'coefficient_coding.cpp',
  'color.cpp',
  'decoder.cpp',
  'encoder.cpp',
  'fast_dct.cpp',
  'frame_header.cpp',
  'level_deviation.cpp',
  'lossless_residual.cpp',
  'quant_tables.cpp',
  'reconstruct.cpp',
  'rtp_depacketizer.cpp',
  'rtp_packetizer.cpp',
  'simd_dispatch.cpp',
  'sparse_dct.cpp',
)
codec_lib = static_library('balancecodec', codec_sources,
  include_directories : top_inc, dependencies : [eigen_dep, lz4_dep],
  override_options : ['b_lundef=false', 'optimization=3'], pic : true,
  # Hidden: the plugin and test programs each link a copy; hidden symbols keep
  # the copies private to each module (no ODR clash between them).
  gnu_symbol_visibility : 'hidden')
codec_dep = declare_dependency(link_with : codec_lib, include_directories : top_inc,
  dependencies : [eigen_dep, lz4_dep])
subdir('metrics')
