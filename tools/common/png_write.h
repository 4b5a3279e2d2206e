// SPDX-License-Identifier: LGPL-2.1-or-later
// Writes 8-bit RGBA or RGB images as PNG through libpng (tools only).
#pragma once

#include <cstdint>
#include <string>

namespace balance {

// Throws std::runtime_error naming the file on failure.  channels: 3 or 4.
void write_png(const std::string &path, const uint8_t *pixels, int width, int height, int channels);

}  // namespace balance
