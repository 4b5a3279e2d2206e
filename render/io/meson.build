# SPDX-License-Identifier: LGPL-2.1-or-later
# Volume I/O, procedural datasets, transfer functions and camera paths:
# plain C++ (no GStreamer, no GL), used by volraysrc and the tools.
# The parsers of files (volume headers and data, transfer functions, camera
# paths) with what they need, by themselves for the fuzz targets (fuzz/meson.build).
volio_parser_sources = files(
  'camera_path.cpp',
  'dicom_preflight.cpp',
  'dicom_reader.cpp',
  'dicom_slices.cpp',
  'file_io.cpp',
  'nifti_reader.cpp',
  'nrrd_reader.cpp',
  'transfer_function.cpp',
  'volume_finalize.cpp',
  'voxel_types.cpp',
)
volio_sources = volio_parser_sources + files(
  'datasets.cpp',
  'raw_reader.cpp',
  'volume_load.cpp',
)
# dicom_reader.cpp is built either way: without GDCM it reports that DICOM is
# not supported.
volio_cpp_args = ['-DBALANCE_HAVE_GDCM=' + (gdcm_dep.found() ? '1' : '0')]
volio_deps = [glm_dep, nifti_dep, zlib_dep]
if gdcm_dep.found()
  volio_deps += gdcm_dep
endif
volio_lib = static_library('balancevolio', volio_sources,
  include_directories : top_inc,
  dependencies : volio_deps,
  cpp_args : volio_cpp_args,
  pic : true)
volio_dep = declare_dependency(link_with : volio_lib, include_directories : top_inc,
  dependencies : volio_deps)
