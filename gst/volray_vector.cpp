// SPDX-License-Identifier: LGPL-2.1-or-later
#include "gst/volray_vector.h"

#include <cmath>
#include <cstring>
#include <string>

namespace balance {

bool volray_vector_parse(const char *text, std::vector<double> &out) {
  if (!text) return false;
  std::string s(text);
  auto trim = [](std::string &t) {
    const size_t a = t.find_first_not_of(" \t");
    const size_t b = t.find_last_not_of(" \t");
    t = a == std::string::npos ? std::string() : t.substr(a, b - a + 1);
  };
  trim(s);
  if (!s.empty() && s.front() == '<') {
    if (s.back() != '>') return false;
    s = s.substr(1, s.size() - 2);
    trim(s);
  } else if (s.find_first_of("<>") != std::string::npos) {
    return false;
  }
  std::vector<double> values;
  if (!s.empty()) {
    size_t start = 0;
    for (;;) {
      const size_t comma = s.find(',', start);
      std::string item = s.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
      trim(item);
      if (item.empty()) return false;
      gchar *end = nullptr;
      const double d = g_ascii_strtod(item.c_str(), &end);
      if (!end || *end != '\0' || !std::isfinite(d)) return false;
      values.push_back(d);
      if (values.size() > kVolrayVectorMax) return false;
      if (comma == std::string::npos) break;
      start = comma + 1;
    }
  }
  out = std::move(values);
  return true;
}

std::vector<double> volray_vector_values(const GValue *v) {
  const auto *vec = static_cast<const VolrayVector *>(g_value_get_boxed(v));
  return vec ? vec->values : std::vector<double>();
}

void volray_vector_set(GValue *v, const std::vector<double> &values) {
  g_value_take_boxed(v, new VolrayVector{values});
}

}  // namespace balance

namespace {

gpointer vector_copy(gpointer p) { return new balance::VolrayVector(*static_cast<balance::VolrayVector *>(p)); }
void vector_free(gpointer p) { delete static_cast<balance::VolrayVector *>(p); }

gchar *vector_serialize(const GValue *v) {
  std::string s = "<";
  const std::vector<double> values = balance::volray_vector_values(v);
  for (size_t i = 0; i < values.size(); ++i) {
    gchar buf[G_ASCII_DTOSTR_BUF_SIZE];
    if (i) s += ", ";
    s += g_ascii_dtostr(buf, sizeof buf, values[i]);
  }
  s += ">";
  return g_strdup(s.c_str());
}

gboolean vector_deserialize(GValue *dest, const gchar *s) {
  std::vector<double> values;
  if (!balance::volray_vector_parse(s, values)) return FALSE;
  balance::volray_vector_set(dest, values);
  return TRUE;
}

gint vector_compare(const GValue *a, const GValue *b) {
  return balance::volray_vector_values(a) == balance::volray_vector_values(b) ? GST_VALUE_EQUAL : GST_VALUE_UNORDERED;
}

}  // namespace

GType gst_volray_vector_get_type(void) {
  static GType type = 0;
  if (g_once_init_enter(&type)) {
    GType t = g_boxed_type_register_static("GstVolrayVector", vector_copy, vector_free);
    static GstValueTable table = {};
    table.type = t;
    table.compare = vector_compare;
    table.serialize = vector_serialize;
    table.deserialize = vector_deserialize;
    gst_value_register(&table);
    g_once_init_leave(&type, t);
  }
  return type;
}
