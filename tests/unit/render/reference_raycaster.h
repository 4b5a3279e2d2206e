// An independent CPU raycaster for tests: the same conventions as the GLSL
// renderer (docs/rendering.md) written plainly in double precision, so the GPU
// result can be checked pixel by pixel.
#pragma once

#include <cstdint>
#include <vector>

#include "render/io/transfer_function.h"
#include "render/io/volume.h"
#include "render/scene.h"

namespace balance::testing {

// Renders the level-7 image (the mean of the four interleaved ray passes) as
// RGBA8, width x height, row 0 at the top.
std::vector<uint8_t> reference_render(const Volume &vol, const TransferFunction &tf,
                                      const Scene &scene, int width, int height);

// PSNR in dB over the RGB channels of two RGBA8 images (inf when identical).
double psnr_rgb(const std::vector<uint8_t> &a, const std::vector<uint8_t> &b);

}  // namespace balance::testing
