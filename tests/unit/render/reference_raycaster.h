// SPDX-License-Identifier: LGPL-2.1-or-later
// An independent CPU raycaster for tests: the same conventions as the GLSL
// renderer (docs/design/rendering.md) written plainly in double precision, so the GPU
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
std::vector<uint8_t> reference_render(const Volume &vol, const TransferFunction &tf, const Scene &scene, int width,
                                      int height);

// The four ray passes of every pixel before compositing over the background:
// premultiplied RGBA in double precision, passes[(y * width + x) * 4 + p].
// reference_render() is the mean of the four, composited; levels 5 and 6 show
// the mean of passes {0} and {0, 2}; levels 0..4 reconstruct from pass 0.
std::vector<glm::dvec4> reference_passes(const Volume &vol, const TransferFunction &tf, const Scene &scene, int width,
                                         int height);

// Composites premultiplied `c` over the scene's background as the renderer's
// resolve does (docs/design/rendering.md), rounded to RGBA8.
void composite_rgba8(const glm::dvec4 &c, const Scene &scene, uint8_t *out);

// The mean of the passes in `pass_mask` (bit p = pass p), composited.
std::vector<uint8_t> reference_render_passes(const Volume &vol, const TransferFunction &tf, const Scene &scene,
                                             int width, int height, unsigned pass_mask);

// PSNR in dB over the RGB channels of two RGBA8 images (inf when identical).
double psnr_rgb(const std::vector<uint8_t> &a, const std::vector<uint8_t> &b);

}  // namespace balance::testing
