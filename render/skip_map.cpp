// SPDX-License-Identifier: LGPL-2.1-or-later
// See skip_map.h.
#include "render/skip_map.h"

#include <algorithm>

namespace balance {

void SkipMap::set_volume(const Volume &volume, int cell_voxels) {
  grid_ = build_min_max_grid(volume, cell_voxels);
  tex_ = make_texture(GL_TEXTURE_3D);
  glTextureStorage3D(tex_.get(), 1, GL_R8UI, grid_.cells.x, grid_.cells.y, grid_.cells.z);
  glTextureParameteri(tex_.get(), GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  glTextureParameteri(tex_.get(), GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  current_ = false;
}

void SkipMap::set_transfer_function(const TransferFunction &tf) {
  tf_ = tf;
  have_tf_ = true;
  current_ = false;
}

bool SkipMap::update(float low, float high) {
  if (!tex_ || !have_tf_) return false;
  if (current_ && low == low_ && high == high_) return empty_ > 0;
  const std::vector<uint8_t> occ = cell_occupancy(grid_, tf_, low, high);
  empty_ = static_cast<size_t>(std::count(occ.begin(), occ.end(), uint8_t{0}));
  box_ = occupied_cell_box(occ, grid_.cells);
  const std::vector<uint8_t> dist = cell_distance_map(occ, grid_.cells);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  glTextureSubImage3D(tex_.get(), 0, 0, 0, 0, grid_.cells.x, grid_.cells.y, grid_.cells.z, GL_RED_INTEGER,
                      GL_UNSIGNED_BYTE, dist.data());
  glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
  low_ = low;
  high_ = high;
  current_ = true;
  ++rebuilds_;
  return empty_ > 0;
}

}  // namespace balance
