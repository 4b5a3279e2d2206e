// SPDX-License-Identifier: LGPL-2.1-or-later
// stage: ray_offset -- samples start at the box entry.
float ray_offset(uvec2 pixel) { return 0.0; }
