// SPDX-License-Identifier: LGPL-2.1-or-later
// Camera key-frame paths.
//
// Interpolation: piecewise cubic Hermite through the keys with the tangents of
// Fritsch & Carlson's monotone scheme ("Monotone piecewise cubic
// interpolation", SIAM J. Numer. Anal. 17, 1980) in the weighted-harmonic-mean
// form of Matlab's pchip: with h_k = t_{k+1} - t_k and secants
// d_k = (p_{k+1} - p_k) / h_k, an interior tangent is 0 where d_{k-1}, d_k
// differ in sign (or one is 0), else
//   m_k = (w1 + w2) / (w1 / d_{k-1} + w2 / d_k),  w1 = 2 h_k + h_{k-1},
//                                                 w2 = h_k + 2 h_{k-1};
// end tangents are the end secants.  The curve is C1, passes through each key
// and never leaves the range of its two neighbouring keys, so distances stay
// positive and elevations within [-90, 90]; at() clamps each component to its
// segment's two keys, which only rounding could leave.  Equal secants give a
// constant rate (a steady orbit stays steady).  m_k <= 3 min(d) keeps
// the Fritsch-Carlson condition alpha, beta <= 3 at the ends too.
#include "render/io/camera_path.h"
#include "render/io/io_internal.h"

#include <sys/stat.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>

namespace balance {
namespace {

std::string num(double v) {
  std::ostringstream o;
  o << v;
  return o.str();
}

double component(const CameraPose &p, int c) {
  switch (c) {
    case 0:
      return p.azimuth;
    case 1:
      return p.elevation;
    case 2:
      return p.distance;
    case 3:
      return p.fov;
    default:
      return p.focal[c - 4];
  }
}

void set_component(CameraPose &p, int c, double v) {
  switch (c) {
    case 0:
      p.azimuth = v;
      break;
    case 1:
      p.elevation = v;
      break;
    case 2:
      p.distance = v;
      break;
    case 3:
      p.fov = v;
      break;
    default:
      p.focal[c - 4] = v;
  }
}

void check_key(const CameraKey &k, const std::string &where) {
  const CameraPose &p = k.pose;
  if (!std::isfinite(k.t) || k.t < 0 || k.t > kMaxPathTime)
    throw CameraPathError(where + ": time must be a finite number of seconds in [0, " + num(kMaxPathTime) + "]");
  if (!std::isfinite(p.azimuth)) throw CameraPathError(where + ": azimuth is not a finite number");
  if (std::fabs(p.azimuth) > kMaxPathAzimuth)
    throw CameraPathError(where + ": azimuth " + num(p.azimuth) + " is outside [-" + num(kMaxPathAzimuth) + ", " +
                          num(kMaxPathAzimuth) + "] degrees");
  if (!std::isfinite(p.elevation) || p.elevation < -90.0 || p.elevation > 90.0)
    throw CameraPathError(where + ": elevation " + num(p.elevation) + " is outside [-90, 90] degrees");
  if (!std::isfinite(p.distance) || p.distance <= 0.0 || p.distance > kMaxPathDistance)
    throw CameraPathError(where + ": distance " + num(p.distance) + " must be > 0 and <= " + num(kMaxPathDistance) +
                          " (units of the volume's largest side)");
  if (!std::isfinite(p.fov) || p.fov <= 0.0 || p.fov >= 180.0)
    throw CameraPathError(where + ": field of view " + num(p.fov) + " is outside (0, 180) degrees");
  for (int a = 0; a < 3; ++a)
    if (!std::isfinite(p.focal[a]) || std::fabs(p.focal[a]) > kMaxPathFocal)
      throw CameraPathError(where + ": focal point component " + num(p.focal[a]) + " is outside [-" +
                            num(kMaxPathFocal) + ", " + num(kMaxPathFocal) + "] (units of the volume's largest side)");
}

// A key frame at time t after one at `previous` (both checked by check_key).
void check_interval(double t, double previous, const std::string &where, const std::string &shown) {
  if (!(t > previous))
    throw CameraPathError(where + ": time " + shown + " s is not after the previous key frame's " + num(previous) +
                          " s (times must increase)");
  if (t - previous < kMinKeyInterval)
    throw CameraPathError(where + ": time " + shown + " s is less than " + num(kMinKeyInterval) +
                          " s after the previous key frame's " + num(previous) + " s");
}

using io_detail::parse_number;

}  // namespace

CameraPath CameraPath::from_keys(std::vector<CameraKey> keys, const std::string &name) {
  if (keys.empty()) throw CameraPathError(name + ": no key frames");
  for (size_t i = 0; i < keys.size(); ++i) {
    const std::string where = name + ": key frame " + std::to_string(i + 1);
    check_key(keys[i], where);
    if (i > 0) check_interval(keys[i].t, keys[i - 1].t, where, num(keys[i].t));
  }
  CameraPath path;
  path.keys_ = std::move(keys);
  const size_t n = path.keys_.size();
  for (int c = 0; c < kComponents; ++c) {
    std::vector<double> &m = path.slopes_[c];
    m.assign(n, 0.0);
    if (n < 2) continue;
    std::vector<double> h(n - 1), d(n - 1);
    for (size_t k = 0; k + 1 < n; ++k) {
      h[k] = path.keys_[k + 1].t - path.keys_[k].t;
      d[k] = (component(path.keys_[k + 1].pose, c) - component(path.keys_[k].pose, c)) / h[k];
    }
    m[0] = d[0];
    m[n - 1] = d[n - 2];
    for (size_t k = 1; k + 1 < n; ++k) {
      if (d[k - 1] * d[k] <= 0.0) continue;
      const double w1 = 2.0 * h[k] + h[k - 1], w2 = h[k] + 2.0 * h[k - 1];
      m[k] = (w1 + w2) / (w1 / d[k - 1] + w2 / d[k]);
    }
  }
  return path;
}

CameraPose CameraPath::at(double t) const {
  CameraPose out;
  const size_t n = keys_.size();
  if (!(t > keys_.front().t) || n == 1) {  // also NaN -> first key
    out = keys_.front().pose;
  } else if (t >= keys_.back().t) {
    out = keys_.back().pose;
  } else {
    // Segment k: keys_[k].t <= t < keys_[k + 1].t.
    auto next =
        std::upper_bound(keys_.begin(), keys_.end(), t, [](double v, const CameraKey &key) { return v < key.t; });
    const size_t k = size_t(next - keys_.begin()) - 1;
    const double h = keys_[k + 1].t - keys_[k].t;
    const double s = (t - keys_[k].t) / h;
    const double s2 = s * s, s3 = s2 * s;
    const double h00 = 2 * s3 - 3 * s2 + 1, h10 = s3 - 2 * s2 + s;
    const double h01 = -2 * s3 + 3 * s2, h11 = s3 - s2;
    for (int c = 0; c < kComponents; ++c) {
      const double a = component(keys_[k].pose, c), b = component(keys_[k + 1].pose, c);
      const double p = h00 * a + h10 * h * slopes_[c][k] + h01 * b + h11 * h * slopes_[c][k + 1];
      // The curve stays within its two keys; rounding need not (it gave a field
      // of view of 0 between keys of 30 and 4.9e-324: fuzz_camera_path).
      set_component(out, c, std::clamp(p, std::min(a, b), std::max(a, b)));
    }
  }
  out.azimuth = std::fmod(out.azimuth, 360.0);
  if (out.azimuth < 0) out.azimuth += 360.0;
  if (out.azimuth >= 360.0) out.azimuth = 0.0;  // fmod of -tiny + 360 rounding
  return out;
}

CameraPath CameraPath::parse(const std::string &text, const std::string &name) {
  std::vector<CameraKey> keys;
  double fov = kDefaultFov, focal[3] = {0.0, 0.0, 0.0};
  for (const io_detail::FieldLine &fl : io_detail::split_field_lines(text, name)) {
    const std::string &where = fl.where;
    const std::vector<std::string> &toks = fl.tokens;
    if (toks.size() != 4 && toks.size() != 5 && toks.size() != 8)
      throw CameraPathError(where +
                            ": expected 't azimuth elevation distance [fov [focal_x focal_y focal_z]]', found " +
                            std::to_string(toks.size()) + " fields");
    double v[8];
    for (size_t i = 0; i < toks.size(); ++i)
      if (!parse_number(toks[i], v[i]))
        throw CameraPathError(where + ": '" + io_detail::shown(toks[i]) + "' is not a number");
    // An omitted field of view or focal point keeps the previous key frame's.
    if (toks.size() >= 5) fov = v[4];
    if (toks.size() == 8) std::copy(v + 5, v + 8, focal);
    CameraKey key{v[0], CameraPose{v[1], v[2], v[3], fov, {focal[0], focal[1], focal[2]}}};
    check_key(key, where);
    if (!keys.empty()) check_interval(key.t, keys.back().t, where, toks[0]);
    keys.push_back(key);
  }
  if (keys.empty())
    throw CameraPathError(name +
                          ": no key frames (lines 't azimuth elevation distance [fov [focal_x focal_y focal_z]]')");
  return from_keys(std::move(keys), name);
}

CameraPath CameraPath::load(const std::string &path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0)
    throw CameraPathError(path + ": cannot open camera path: " + std::strerror(errno));
  if (!S_ISREG(st.st_mode)) throw CameraPathError(path + ": not a regular file");
  std::ifstream f(path, std::ios::binary);
  if (!f) throw CameraPathError(path + ": cannot open camera path");
  std::ostringstream buf;
  buf << f.rdbuf();
  return parse(buf.str(), path);
}

}  // namespace balance
