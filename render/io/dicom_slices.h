// SPDX-License-Identifier: LGPL-2.1-or-later
// The spatial order and spacing of the slices of a DICOM series, from their
// ImagePositionPatient and ImageOrientationPatient (plain geometry, no GDCM;
// dicom_slices.cpp states the rules and tolerances).
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace balance::io_detail {

struct DicomSlice {
  std::string file;
  std::vector<double> position;     // ImagePositionPatient: 3 values, or empty when absent
  std::vector<double> orientation;  // ImageOrientationPatient: 6 values, or empty when absent
};

struct SliceStack {
  std::vector<size_t> order;  // indices into the slices, in increasing position along the normal
  double spacing = 1.0;       // distance between neighbouring slices (mm)
};

// Sorts `slices` by their position along the slice normal (row x column
// direction of the orientation) and checks that they form a regular stack:
// one orientation, no two slices at one position, even spacing, no in-plane
// shift from slice to slice (gantry tilt).  `pixel_spacing` is the smaller
// in-plane spacing (the shift tolerance); `single_spacing` is the spacing of a
// one-slice series.  Throws VolumeError naming `what` (the series) and the
// files concerned.
SliceStack order_slices(const std::vector<DicomSlice> &slices, double pixel_spacing, double single_spacing,
                        const std::string &what);

}  // namespace balance::io_detail
