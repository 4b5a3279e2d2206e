// SPDX-License-Identifier: LGPL-2.1-or-later
// Transfer functions: piecewise-linear tables from control points, presets,
// and the control-point text format (see docs/user/volumes.md).
//
// Preset opacities are per unit voxel distance and kept low (<= 0.8, most
// below 0.3): through 100 voxels of material alpha = 0.05 already accumulates
// to 1 - 0.95^100 = 0.994, so larger values would show only the outer surface.
#include "render/io/transfer_function.h"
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

void check_point(const TfControlPoint &p, const std::string &where) {
  const float c[5] = {p.value, p.rgba.r, p.rgba.g, p.rgba.b, p.rgba.a};
  static const char *names[5] = {"value", "red", "green", "blue", "alpha"};
  for (int i = 0; i < 5; ++i) {
    if (!std::isfinite(c[i])) throw TransferFunctionError(where + ": " + names[i] + " is not a finite number");
    if (c[i] < 0.0f || c[i] > 1.0f) {
      std::ostringstream msg;
      msg << where << ": " << names[i] << " " << c[i] << " is outside [0, 1]";
      if (i == 0)
        msg << " (values are fractions of the value window)";
      else if (c[i] > 1.0f)
        msg << " (components are fractions; divide 0..255 colours by 255)";
      throw TransferFunctionError(msg.str());
    }
  }
}

struct Preset {
  const char *name;
  std::vector<TfControlPoint> points;
};

const std::vector<Preset> &presets() {
  static const std::vector<Preset> list = {
      {"grayscale", {{0.0f, {0, 0, 0, 0}}, {1.0f, {1, 1, 1, 0.2f}}}},
      {"bone",
       {{0.0f, {0, 0, 0, 0}},
        {0.3f, {0.55f, 0.25f, 0.15f, 0}},
        {0.5f, {0.85f, 0.6f, 0.45f, 0.05f}},
        {0.75f, {0.95f, 0.9f, 0.8f, 0.4f}},
        {1.0f, {1, 1, 0.95f, 0.8f}}}},
      {"fire",
       {{0.0f, {0, 0, 0, 0}},
        {0.25f, {0.5f, 0, 0, 0.02f}},
        {0.5f, {0.9f, 0.3f, 0, 0.08f}},
        {0.75f, {1, 0.75f, 0.1f, 0.2f}},
        {1.0f, {1, 1, 0.9f, 0.4f}}}},
      // Moreland's diverging cool-warm map (2009) with an opacity ramp.
      {"cool-warm",
       {{0.0f, {0.230f, 0.299f, 0.754f, 0}},
        {0.25f, {0.552f, 0.690f, 0.996f, 0.05f}},
        {0.5f, {0.865f, 0.865f, 0.865f, 0.1f}},
        {0.75f, {0.956f, 0.604f, 0.486f, 0.2f}},
        {1.0f, {0.706f, 0.016f, 0.150f, 0.35f}}}},
      {"supernova",
       {{0.0f, {0, 0, 0, 0}},
        {0.08f, {0.1f, 0.2f, 0.6f, 0}},
        {0.25f, {0.2f, 0.4f, 1.0f, 0.03f}},
        {0.5f, {0.9f, 0.5f, 0.2f, 0.1f}},
        {0.8f, {1, 0.85f, 0.4f, 0.3f}},
        {1.0f, {1, 1, 1, 0.6f}}}},
      // Soft tissue as a faint band, bone opaque above it.
      // A thin shell around the middle value: an isosurface look (Marschner-Lobb).
      {"iso",
       {{0.0f, {0.2f, 0.4f, 0.9f, 0}},
        {0.44f, {0.2f, 0.5f, 0.9f, 0}},
        {0.5f, {0.95f, 0.8f, 0.5f, 0.85f}},
        {0.56f, {0.9f, 0.4f, 0.2f, 0}},
        {1.0f, {0.9f, 0.3f, 0.1f, 0}}}},
      // Pure phases transparent, the mixed layer between them visible (Rayleigh-Taylor).
      {"interface",
       {{0.0f, {0.23f, 0.3f, 0.75f, 0}},
        {0.15f, {0.23f, 0.3f, 0.75f, 0}},
        {0.35f, {0.55f, 0.69f, 1.0f, 0.2f}},
        {0.5f, {0.87f, 0.87f, 0.87f, 0.5f}},
        {0.65f, {0.96f, 0.6f, 0.49f, 0.2f}},
        {0.85f, {0.71f, 0.02f, 0.15f, 0}},
        {1.0f, {0.71f, 0.02f, 0.15f, 0}}}},
      {"ct-soft",
       {{0.0f, {0, 0, 0, 0}},
        {0.2f, {0, 0, 0, 0}},
        {0.3f, {0.75f, 0.4f, 0.3f, 0.02f}},
        {0.45f, {0.9f, 0.55f, 0.45f, 0.04f}},
        {0.55f, {0.9f, 0.6f, 0.5f, 0.01f}},
        {0.7f, {0.95f, 0.9f, 0.8f, 0.3f}},
        {1.0f, {1, 1, 1, 0.6f}}}},
  };
  return list;
}

bool parse_number(const std::string &tok, float &out) {
  double v = 0.0;
  if (!io_detail::parse_number(tok, v)) return false;
  out = float(v);
  return true;
}

}  // namespace

TransferFunction tf_from_points(std::vector<TfControlPoint> points, const std::string &name) {
  if (points.size() < 2)
    throw TransferFunctionError(name + ": a transfer function needs at least 2 control points, found " +
                                std::to_string(points.size()));
  for (size_t i = 0; i < points.size(); ++i) check_point(points[i], name + ": point " + std::to_string(i + 1));
  std::stable_sort(points.begin(), points.end(),
                   [](const TfControlPoint &a, const TfControlPoint &b) { return a.value < b.value; });
  TransferFunction tf;
  tf.name = name;
  for (int i = 0; i < kTransferFunctionSize; ++i) {
    const float x = float(i) / float(kTransferFunctionSize - 1);
    if (x <= points.front().value) {
      tf.table[i] = points.front().rgba;
      continue;
    }
    if (x >= points.back().value) {
      tf.table[i] = points.back().rgba;
      continue;
    }
    // Last point at or below x: at equal values the later one (right side of a step).
    auto hi =
        std::upper_bound(points.begin(), points.end(), x, [](float v, const TfControlPoint &p) { return v < p.value; });
    const TfControlPoint &b = *hi;
    const TfControlPoint &a = *(hi - 1);
    const float t = (x - a.value) / (b.value - a.value);  // b.value > x >= a.value
    tf.table[i] = a.rgba + (b.rgba - a.rgba) * t;
  }
  return tf;
}

std::vector<std::string> tf_preset_names() {
  std::vector<std::string> names;
  for (const Preset &p : presets()) names.push_back(p.name);
  return names;
}

TransferFunction tf_preset(const std::string &name) {
  for (const Preset &p : presets())
    if (name == p.name) return tf_from_points(p.points, p.name);
  std::string list;
  for (const Preset &p : presets()) list += std::string(list.empty() ? "" : ", ") + p.name;
  throw TransferFunctionError("unknown transfer function preset '" + name + "'; expected one of " + list);
}

TransferFunction tf_parse(const std::string &text, const std::string &name) {
  std::vector<TfControlPoint> points;
  for (const io_detail::FieldLine &fl : io_detail::split_field_lines(text, name)) {
    const std::string &where = fl.where;
    const std::vector<std::string> &toks = fl.tokens;
    if (toks.size() != 5)
      throw TransferFunctionError(where + ": expected 5 numbers 'value r g b a', found " + std::to_string(toks.size()) +
                                  " fields");
    float v[5];
    for (int i = 0; i < 5; ++i)
      if (!parse_number(toks[size_t(i)], v[i]))
        throw TransferFunctionError(where + ": '" + io_detail::shown(toks[size_t(i)]) + "' is not a number");
    TfControlPoint p{v[0], {v[1], v[2], v[3], v[4]}};
    check_point(p, where);
    points.push_back(p);
  }
  if (points.size() < 2)
    throw TransferFunctionError(name + ": a transfer function needs at least 2 control points, found " +
                                std::to_string(points.size()));
  return tf_from_points(std::move(points), name);
}

TransferFunction tf_load(const std::string &path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0)
    throw TransferFunctionError(path + ": cannot open transfer function file: " + std::strerror(errno));
  if (!S_ISREG(st.st_mode)) throw TransferFunctionError(path + ": not a regular file");
  std::ifstream f(path, std::ios::binary);
  if (!f) throw TransferFunctionError(path + ": cannot open transfer function file");
  std::ostringstream buf;
  buf << f.rdbuf();
  if (f.bad()) throw TransferFunctionError(path + ": cannot read transfer function file");
  return tf_parse(buf.str(), path);
}

}  // namespace balance
