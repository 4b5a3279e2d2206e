# SPDX-License-Identifier: LGPL-2.1-or-later
# Unit tests of render/io (volume loaders, datasets, transfer functions, camera
# paths).  The real-volume tests read BALANCE_TEST_CACHE (tests/data/fetch.sh)
# and skip with a message when the files are absent.
io_tests = {
  'io_real_volumes' : 'test_real_volumes.cpp',
  'io_nifti' : 'test_nifti.cpp',
  'io_nrrd' : 'test_nrrd.cpp',
  'io_raw_and_series' : 'test_raw_and_series.cpp',
  'io_volume_stats' : 'test_volume_stats.cpp',
  'io_datasets' : 'test_datasets.cpp',
  'io_transfer_function' : 'test_transfer_function.cpp',
  'io_camera_path' : 'test_camera_path.cpp',
  'io_corrupt_inputs' : 'test_corrupt_inputs.cpp',
}
# The DICOM reader's tests write their series with GDCM.
if gdcm_dep.found()
  io_tests += {'io_dicom' : 'test_dicom.cpp'}
endif
foreach name, src : io_tests
  test(name,
    executable('test_' + name, src, dependencies : [volio_dep, zlib_dep, gtest_dep]),
    env : base_test_env + {'GST_REGISTRY' : meson.current_build_dir() / name + '.registry'},
    suite : 'unit', timeout : test_timeout)
endforeach
