// SPDX-License-Identifier: LGPL-2.1-or-later
// GstVolrayVector: a short vector of doubles as a property value (volraysrc's
// clip-box and raw-spacing).  A boxed type with a GstValue table, so that
// gst-launch and gst_util_set_object_arg parse it from text in both spellings
// the properties have had: "<0, 0, 0, 1, 1, 0.5>" (GstValueArray's) and the
// bare "0,0,0,1,1,0.5"; it serializes as the first.  "<>" or "" is empty.
#pragma once

#include <gst/gst.h>

#include <vector>

G_BEGIN_DECLS
#define GST_TYPE_VOLRAY_VECTOR (gst_volray_vector_get_type())
GType gst_volray_vector_get_type(void);
G_END_DECLS

namespace balance {

// At most this many components (clip-box has six).
constexpr size_t kVolrayVectorMax = 16;

struct VolrayVector {
  std::vector<double> values;
};

// The components of `v` (a GST_TYPE_VOLRAY_VECTOR value; none when unset).
std::vector<double> volray_vector_values(const GValue *v);
// Sets `v` (initialized to GST_TYPE_VOLRAY_VECTOR) to `values`.
void volray_vector_set(GValue *v, const std::vector<double> &values);
// Parses either spelling; false (and `out` untouched) on anything else: a
// non-number, a non-finite number, unbalanced brackets, too many components.
bool volray_vector_parse(const char *text, std::vector<double> &out);

}  // namespace balance
