// SPDX-License-Identifier: LGPL-2.1-or-later
// A property table: one row per GObject property (id, name, blurb, type,
// range, default, whether it may change while PLAYING, where it lives in the
// element's settings struct) drives g_object_class_install_property,
// set_property and get_property.  The element keeps one settings struct under
// its lock and copies it once per frame (jpegenc's way, in one place).
//
// A row stores its value in a field of the settings (`field` returns its
// address, of the C++ type its kind names below) or, where the property's
// type is not the field's (an enum naming a string, a GstVolrayVector filling a
// vector), through `set` / `get` conversions of its own.
#pragma once

#include <gst/gst.h>

#include "gst/volray_vector.h"

#include <string>

namespace balance {

enum class PropKind {
  Boolean,  // bool
  Int,      // int
  UInt,     // guint
  UInt64,   // guint64
  Double,   // double
  String,   // std::string; a NULL value sets the default ("" when it is NULL, and reads back as NULL)
  Enum,     // int, of enum_type
  Array,    // GstVolrayVector of doubles (volray_vector.h): set / get only
};

template <class S>
struct PropRow {
  guint id;
  const char *name, *nick, *blurb;
  PropKind kind;
  bool live;       // GST_PARAM_MUTABLE_PLAYING, else GST_PARAM_MUTABLE_READY
  bool new_frame;  // a change asks for a new frame
  gint64 imin = 0;
  guint64 imax = 0;
  double dmin = 0, dmax = 0, def = 0;  // def: the default of every numeric kind
  const char *def_string = nullptr;
  GType (*enum_type)() = nullptr;
  void *(*field)(S &) = nullptr;
  // Conversions of a row whose field is not of the property's type; set
  // returns false to refuse the value (the setting stays).
  bool (*set)(S &, const GValue *) = nullptr;
  void (*get)(const S &, GValue *) = nullptr;

  // The rest of a row, read left to right: PropRow<S>{...}.ints(0, 10, 5).at(...).
  PropRow ints(gint64 min, guint64 max, double dflt) const {
    PropRow r = *this;
    r.imin = min;
    r.imax = max;
    r.def = dflt;
    return r;
  }
  PropRow doubles(double min, double max, double dflt) const {
    PropRow r = *this;
    r.dmin = min;
    r.dmax = max;
    r.def = dflt;
    return r;
  }
  PropRow boolean(bool dflt) const { return ints(0, 1, dflt ? 1 : 0); }
  PropRow string(const char *dflt) const {
    PropRow r = *this;
    r.def_string = dflt;
    return r;
  }
  PropRow enumerated(GType (*type)(), int dflt) const {
    PropRow r = *this;
    r.enum_type = type;
    r.def = dflt;
    return r;
  }
  PropRow at(void *(*f)(S &)) const {
    PropRow r = *this;
    r.field = f;
    return r;
  }
  PropRow convert(bool (*setter)(S &, const GValue *), void (*getter)(const S &, GValue *)) const {
    PropRow r = *this;
    r.set = setter;
    r.get = getter;
    return r;
  }
};

// The address of settings member `member` (of C++ type `type`), as a row's field.
#define VOLRAY_PROP_FIELD(S, type, member) \
  [](S &s) -> void * {                     \
    type *p = &s.member;                   \
    return p;                              \
  }

template <class S>
GParamSpec *prop_spec(const PropRow<S> &r) {
  const auto flags = static_cast<GParamFlags>(G_PARAM_READWRITE | G_PARAM_STATIC_STRINGS |
                                              (r.live ? GST_PARAM_MUTABLE_PLAYING : GST_PARAM_MUTABLE_READY));
  switch (r.kind) {
    case PropKind::Boolean:
      return g_param_spec_boolean(r.name, r.nick, r.blurb, r.def != 0, flags);
    case PropKind::Int:
      return g_param_spec_int(r.name, r.nick, r.blurb, gint(r.imin), gint(r.imax), gint(r.def), flags);
    case PropKind::UInt:
      return g_param_spec_uint(r.name, r.nick, r.blurb, guint(r.imin), guint(r.imax), guint(r.def), flags);
    case PropKind::UInt64:
      return g_param_spec_uint64(r.name, r.nick, r.blurb, guint64(r.imin), r.imax, guint64(r.def), flags);
    case PropKind::Double:
      return g_param_spec_double(r.name, r.nick, r.blurb, r.dmin, r.dmax, r.def, flags);
    case PropKind::String:
      return g_param_spec_string(r.name, r.nick, r.blurb, r.def_string, flags);
    case PropKind::Enum:
      return g_param_spec_enum(r.name, r.nick, r.blurb, r.enum_type(), gint(r.def), flags);
    case PropKind::Array:
      return g_param_spec_boxed(r.name, r.nick, r.blurb, GST_TYPE_VOLRAY_VECTOR, flags);
  }
  return nullptr;
}

template <class S>
void prop_install(GObjectClass *klass, const PropRow<S> *rows, size_t count) {
  for (size_t i = 0; i < count; ++i) g_object_class_install_property(klass, rows[i].id, prop_spec(rows[i]));
}

template <class S>
const PropRow<S> *prop_find(const PropRow<S> *rows, size_t count, guint id) {
  for (size_t i = 0; i < count; ++i)
    if (rows[i].id == id) return &rows[i];
  return nullptr;
}

// Sets the row's value in `s`; false when the value was refused.
template <class S>
bool prop_set(const PropRow<S> &r, S &s, const GValue *value) {
  if (r.set) return r.set(s, value);
  void *f = r.field(s);
  switch (r.kind) {
    case PropKind::Boolean:
      *static_cast<bool *>(f) = g_value_get_boolean(value);
      break;
    case PropKind::Int:
      *static_cast<int *>(f) = g_value_get_int(value);
      break;
    case PropKind::UInt:
      *static_cast<guint *>(f) = g_value_get_uint(value);
      break;
    case PropKind::UInt64:
      *static_cast<guint64 *>(f) = g_value_get_uint64(value);
      break;
    case PropKind::Double:
      *static_cast<double *>(f) = g_value_get_double(value);
      break;
    case PropKind::String: {
      const gchar *v = g_value_get_string(value);
      *static_cast<std::string *>(f) = v ? v : (r.def_string ? r.def_string : "");
      break;
    }
    case PropKind::Enum:
      *static_cast<int *>(f) = g_value_get_enum(value);
      break;
    case PropKind::Array:
      return false;  // needs set / get
  }
  return true;
}

template <class S>
void prop_get(const PropRow<S> &r, const S &s, GValue *value) {
  if (r.get) return r.get(s, value);
  const void *f = r.field(const_cast<S &>(s));
  switch (r.kind) {
    case PropKind::Boolean:
      g_value_set_boolean(value, *static_cast<const bool *>(f));
      break;
    case PropKind::Int:
      g_value_set_int(value, *static_cast<const int *>(f));
      break;
    case PropKind::UInt:
      g_value_set_uint(value, *static_cast<const guint *>(f));
      break;
    case PropKind::UInt64:
      g_value_set_uint64(value, *static_cast<const guint64 *>(f));
      break;
    case PropKind::Double:
      g_value_set_double(value, *static_cast<const double *>(f));
      break;
    case PropKind::String: {
      const auto &v = *static_cast<const std::string *>(f);
      g_value_set_string(value, v.empty() && !r.def_string ? nullptr : v.c_str());
      break;
    }
    case PropKind::Enum:
      g_value_set_enum(value, *static_cast<const int *>(f));
      break;
    case PropKind::Array:
      break;
  }
}

}  // namespace balance
