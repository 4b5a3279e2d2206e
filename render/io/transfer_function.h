// SPDX-License-Identifier: LGPL-2.1-or-later
// 1-D transfer functions: 256 RGBA entries over the value window.
//
// Entry i is the colour and opacity of normalised value i / 255, where the
// value window [window_low, window_high] maps to [0, 1].  Colours are
// straight (not premultiplied) in [0, 1].  Alpha is the opacity of one unit
// voxel distance of material; the renderer corrects it for its step h (in
// voxels): alpha_h = 1 - (1 - alpha)^h.  docs/user/volumes.md gives the file format.
#pragma once

#include <array>
#include <stdexcept>
#include <string>
#include <vector>

#include <glm/vec4.hpp>

namespace balance {

class TransferFunctionError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

constexpr int kTransferFunctionSize = 256;

struct TransferFunction {
  std::array<glm::vec4, kTransferFunctionSize> table{};
  std::string name;
};

// A control point: normalised value in [0, 1] and RGBA in [0, 1].
struct TfControlPoint {
  float value;
  glm::vec4 rgba;
};

// Piecewise-linear table through the points (sorted here, stable for equal
// values so that two points at one value make a step), constant beyond the
// first and last point.  Throws TransferFunctionError for fewer than 2 points
// or components outside [0, 1] / non-finite.
TransferFunction tf_from_points(std::vector<TfControlPoint> points, const std::string &name);

// Built-in presets, in a stable order.
std::vector<std::string> tf_preset_names();
// Throws TransferFunctionError listing the names for an unknown one.
TransferFunction tf_preset(const std::string &name);

// Reads a control-point file: lines "value r g b a", '#' starts a comment.
// Errors name the file and line.
TransferFunction tf_load(const std::string &path);
// The same from text; `name` is used in messages and as the TF's name.
TransferFunction tf_parse(const std::string &text, const std::string &name);

}  // namespace balance
