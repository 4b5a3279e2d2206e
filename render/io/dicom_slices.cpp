// SPDX-License-Identifier: LGPL-2.1-or-later
// Slice order and spacing of a DICOM series (see dicom_slices.h).
//
// Geometry (DICOM PS3.3 C.7.6.2.1.1): ImageOrientationPatient holds the unit
// direction of a row r (along the columns' index, x) and of a column c (along
// the rows' index, y); ImagePositionPatient p is the centre of the first pixel,
// in mm.  The slice normal is n = r x c, and a slice's place in the stack is
// d = p . n.  Sorting by d ascending makes (r, c, n) a right-handed frame, so
// the volume is not mirrored.  File names and InstanceNumber are not used:
// neither is guaranteed to follow the anatomy.
//
// A regular stack, as the renderer needs, is checked with tolerances that
// accept the decimal rounding of the positions scanners write (DS strings of at
// most 16 characters, often 0.1 mm steps) and reject real defects:
//   - orientations equal to within 1e-3 per direction cosine, unit length and
//     orthogonal to within 1e-2;
//   - neighbouring slices at least 1e-3 mm apart (else: two acquisitions);
//   - every gap within max(20 %, 0.05 mm) of the median gap (else: a missing
//     slice, or sections of different spacing), and every slice within a
//     quarter spacing of the regular grid from the first to the last slice;
//   - the in-plane part of p (p - d n) the same in all slices to within
//     max(half the pixel spacing, 0.05 mm) (else: gantry tilt, a sheared stack).
// The spacing is the mean, (d_last - d_first) / (N - 1).
#include "render/io/dicom_slices.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <sstream>

#include "render/io/volume.h"

namespace balance::io_detail {
namespace {

struct Vec3 {
  double x, y, z;
};
Vec3 operator-(Vec3 a, Vec3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
Vec3 operator*(double s, Vec3 a) { return {s * a.x, s * a.y, s * a.z}; }
double dot(Vec3 a, Vec3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
double length(Vec3 a) { return std::sqrt(dot(a, a)); }
Vec3 cross(Vec3 a, Vec3 b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }

std::string mm(double v) {
  std::ostringstream s;
  s.precision(4);
  s << v << " mm";
  return s.str();
}

const char *kRegularHint =
    "; the renderer needs evenly spaced parallel slices: restore the missing files, or resample the series "
    "onto a regular grid and load the result (e.g. as NIfTI)";

}  // namespace

SliceStack order_slices(const std::vector<DicomSlice> &slices, double pixel_spacing, double single_spacing,
                        const std::string &what) {
  SliceStack stack;
  const size_t n = slices.size();
  if (n == 0) throw VolumeError(what + ": no slices");
  if (n == 1) {
    stack.order = {0};
    stack.spacing = single_spacing;
    return stack;
  }
  const std::string count = std::to_string(n) + " slices";
  for (const DicomSlice &s : slices) {
    if (s.position.size() != 3)
      throw VolumeError(s.file + ": no ImagePositionPatient (0020,0032) with 3 numbers; the " + count + " of " + what +
                        " cannot be ordered in space without it");
    if (s.orientation.size() != 6)
      throw VolumeError(s.file + ": no ImageOrientationPatient (0020,0037) with 6 numbers; the " + count + " of " +
                        what + " cannot be ordered in space without it");
  }
  const std::vector<double> &o = slices[0].orientation;
  const Vec3 row{o[0], o[1], o[2]}, col{o[3], o[4], o[5]};
  if (std::fabs(length(row) - 1) > 1e-2 || std::fabs(length(col) - 1) > 1e-2 || std::fabs(dot(row, col)) > 1e-2)
    throw VolumeError(slices[0].file +
                      ": ImageOrientationPatient is not two orthogonal unit vectors (corrupt header?)");
  for (const DicomSlice &s : slices)
    for (int i = 0; i < 6; ++i)
      if (std::fabs(s.orientation[size_t(i)] - o[size_t(i)]) > 1e-3)
        throw VolumeError(what + ": slices of different orientation (" + slices[0].file + " and " + s.file +
                          "); a series with several stacks (a localizer?) is not one volume");
  Vec3 normal = cross(row, col);
  normal = (1.0 / length(normal)) * normal;

  std::vector<double> d(n);
  std::vector<Vec3> p(n);
  for (size_t i = 0; i < n; ++i) {
    p[i] = {slices[i].position[0], slices[i].position[1], slices[i].position[2]};
    d[i] = dot(p[i], normal);
  }
  stack.order.resize(n);
  std::iota(stack.order.begin(), stack.order.end(), size_t(0));
  std::stable_sort(stack.order.begin(), stack.order.end(), [&](size_t a, size_t b) { return d[a] < d[b]; });
  const auto file = [&](size_t k) -> const std::string & { return slices[stack.order[k]].file; };
  const auto at = [&](size_t k) { return d[stack.order[k]]; };

  std::vector<double> gaps(n - 1);
  for (size_t k = 0; k + 1 < n; ++k) {
    gaps[k] = at(k + 1) - at(k);
    if (gaps[k] < 1e-3)
      throw VolumeError(what + ": " + file(k) + " and " + file(k + 1) + " are at the same position (" + mm(at(k)) +
                        " along the slice normal): the series holds several acquisitions or time points; "
                        "put one of them in a directory of its own");
  }
  std::vector<double> sorted = gaps;
  std::nth_element(sorted.begin(), sorted.begin() + long(sorted.size() / 2), sorted.end());
  const double median = sorted[sorted.size() / 2];
  for (size_t k = 0; k + 1 < n; ++k) {
    if (std::fabs(gaps[k] - median) <= std::max(0.2 * median, 0.05)) continue;
    if (gaps[k] > 1.5 * median) {
      const long missing = std::lround(gaps[k] / median) - 1;
      throw VolumeError(what + ": a gap of " + mm(gaps[k]) + " between " + file(k) + " and " + file(k + 1) +
                        " where the other slices are " + mm(median) + " apart (" +
                        (missing >= 1 ? "about " + std::to_string(missing) + " slice(s) missing" : "uneven spacing") +
                        ")" + kRegularHint);
    }
    throw VolumeError(what + ": uneven slice spacing: " + mm(gaps[k]) + " between " + file(k) + " and " + file(k + 1) +
                      ", median " + mm(median) + kRegularHint);
  }
  stack.spacing = (at(n - 1) - at(0)) / double(n - 1);
  for (size_t k = 0; k < n; ++k)
    if (std::fabs(at(k) - (at(0) + double(k) * stack.spacing)) > 0.25 * stack.spacing)
      throw VolumeError(what + ": uneven slice spacing: " + file(k) + " lies " +
                        mm(at(k) - (at(0) + double(k) * stack.spacing)) + " off the regular grid of " +
                        mm(stack.spacing) + kRegularHint);

  const Vec3 base = p[stack.order[0]] - at(0) * normal;
  const double shift_tolerance = std::max(0.5 * pixel_spacing, 0.05);
  for (size_t k = 1; k < n; ++k) {
    const double shift = length((p[stack.order[k]] - at(k) * normal) - base);
    if (shift > shift_tolerance)
      throw VolumeError(what + ": " + file(k) + " is shifted in its plane by " + mm(shift) + " against " + file(0) +
                        " (gantry tilt, or a sheared stack); resample the series onto an orthogonal grid and "
                        "load the result (e.g. as NIfTI)");
  }
  return stack;
}

}  // namespace balance::io_detail
