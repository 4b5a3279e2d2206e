// SPDX-License-Identifier: LGPL-2.1-or-later
// The GPU half of empty-space skipping: the distance map of a volume's macro
// cells (render/empty_space.h) as an R8UI 3D texture for skip_cells.glsl,
// kept current for the transfer function and window of each cast.  The
// min/max grid is built once per volume (set_volume); the occupancy and the
// distance map again only when the transfer function or the window changes.
// Every method needs the owning context current.
#pragma once

#include <cstddef>
#include <glm/vec3.hpp>

#include "render/empty_space.h"
#include "render/gl_objects.h"

namespace balance {

class SkipMap {
 public:
  void set_volume(const Volume &volume, int cell_voxels = kSkipCellVoxels);
  void set_transfer_function(const TransferFunction &tf);
  // Brings the distance map up to date for the window; false when no cell is
  // empty (then skipping cannot help and the cast uses the variant without it).
  bool update(float window_low, float window_high);

  GLuint texture() const { return tex_.get(); }
  glm::ivec3 cells() const { return grid_.cells; }
  int cell_voxels() const { return grid_.cell_voxels; }
  size_t empty_cells() const { return empty_; }
  // The box of the occupied cells (render/empty_space.h), current after update().
  const CellBox &occupied_box() const { return box_; }
  size_t rebuilds() const { return rebuilds_; }  // distance maps computed so far (tests)

 private:
  MinMaxGrid grid_;
  TransferFunction tf_;
  bool have_tf_ = false, current_ = false;
  float low_ = 0.0f, high_ = 0.0f;
  size_t empty_ = 0, rebuilds_ = 0;
  CellBox box_;
  GlTexture tex_;
};

}  // namespace balance
