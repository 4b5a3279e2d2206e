// SPDX-License-Identifier: LGPL-2.1-or-later
// The .glsl stage files of render/shaders/, embedded at build time.
#pragma once

namespace balance {
// The text of a stage file by its file name ("raycast_core.glsl"), or nullptr.
const char *shader_source(const char *name);
}  // namespace balance
