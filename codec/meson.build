# Placeholder owned by the codec work: the shared level definition only.
codec_sources = files('block_levels.cpp')
codec_lib = static_library('balancecodec', codec_sources,
  include_directories : top_inc, dependencies : [eigen_dep, lz4_dep],
  override_options : ['b_lundef=false'], pic : true)
codec_dep = declare_dependency(link_with : codec_lib, include_directories : top_inc,
  dependencies : [eigen_dep, lz4_dep])
