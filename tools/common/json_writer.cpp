// SPDX-License-Identifier: LGPL-2.1-or-later
// See json_writer.h.
#include "tools/common/json_writer.h"

#include <fstream>
#include <stdexcept>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>

namespace balance {
namespace {

// Length of the valid UTF-8 sequence starting at s[i], or 0 if there is none
// (stray continuation byte, truncated sequence, overlong form, surrogate, or
// beyond U+10FFFF).
size_t utf8_sequence(std::string_view s, size_t i) {
  const auto b = [&](size_t k) { return static_cast<unsigned char>(s[k]); };
  const unsigned char c = b(i);
  size_t n;
  unsigned cp;
  if (c < 0x80) return 1;
  if (c >= 0xc2 && c <= 0xdf)
    n = 2, cp = c & 0x1f;
  else if (c >= 0xe0 && c <= 0xef)
    n = 3, cp = c & 0x0f;
  else if (c >= 0xf0 && c <= 0xf4)
    n = 4, cp = c & 0x07;
  else
    return 0;
  if (i + n > s.size()) return 0;
  for (size_t k = 1; k < n; ++k) {
    if ((b(i + k) & 0xc0) != 0x80) return 0;
    cp = (cp << 6) | (b(i + k) & 0x3f);
  }
  if ((n == 3 && (cp < 0x800 || (cp >= 0xd800 && cp <= 0xdfff))) || (n == 4 && (cp < 0x10000 || cp > 0x10ffff)))
    return 0;
  return n;
}

}  // namespace

std::string json_quote(std::string_view s) {
  std::string o;
  o.reserve(s.size() + 2);
  o += '"';
  for (size_t i = 0; i < s.size();) {
    const unsigned char c = static_cast<unsigned char>(s[i]);
    switch (c) {
      case '"':
        o += "\\\"";
        break;
      case '\\':
        o += "\\\\";
        break;
      case '\b':
        o += "\\b";
        break;
      case '\f':
        o += "\\f";
        break;
      case '\n':
        o += "\\n";
        break;
      case '\r':
        o += "\\r";
        break;
      case '\t':
        o += "\\t";
        break;
      default:
        if (c < 0x20) {
          char u[8];
          std::snprintf(u, sizeof u, "\\u%04x", c);
          o += u;
        } else if (c >= 0x80) {
          const size_t n = utf8_sequence(s, i);
          if (n == 0) {
            o += "\\ufffd";  // one replacement per invalid byte
            ++i;
            continue;
          }
          o.append(s.substr(i, n));
          i += n;
          continue;
        } else {
          o += static_cast<char>(c);
        }
    }
    ++i;
  }
  o += '"';
  return o;
}

std::string json_number(double v, int decimals) {
  if (!std::isfinite(v)) return "null";
  char b[64];
  if (decimals >= 0) {
    std::snprintf(b, sizeof b, "%.*f", decimals, v);
    return b;
  }
  // Whole numbers as integers (%g would write 2e+06), others in the shortest
  // %g form that reads back to the same double.
  if (v == std::floor(v) && std::fabs(v) < 1e15) {
    std::snprintf(b, sizeof b, "%.0f", v);
    return b;
  }
  for (int p = 1; p <= 17; ++p) {
    std::snprintf(b, sizeof b, "%.*g", p, v);
    if (std::strtod(b, nullptr) == v) break;
  }
  return b;
}

void JsonWriter::newline(size_t depth) {
  out_ << '\n';
  for (size_t i = 0; i < depth; ++i) out_ << "  ";
}

void JsonWriter::before_value() {
  if (stack_.empty()) {
    if (wrote_root_) throw std::logic_error("JsonWriter: a second top-level value");
    return;
  }
  Level &l = stack_.back();
  if (l.object) {
    if (!l.have_key) throw std::logic_error("JsonWriter: a value in an object without a key");
    l.have_key = false;
    return;  // the comma went before the key
  }
  if (!l.empty) out_ << (l.pretty ? "," : ", ");
  if (l.pretty) newline(stack_.size());
  l.empty = false;
}

JsonWriter &JsonWriter::key(std::string_view k) {
  if (stack_.empty() || !stack_.back().object) throw std::logic_error("JsonWriter: a key outside an object");
  Level &l = stack_.back();
  if (l.have_key) throw std::logic_error("JsonWriter: two keys in a row");
  if (!l.empty) out_ << (l.pretty ? "," : ", ");
  if (l.pretty) newline(stack_.size());
  out_ << json_quote(k) << ": ";
  l.empty = false, l.have_key = true;
  return *this;
}

JsonWriter &JsonWriter::raw(const std::string &text) {
  before_value();
  out_ << text;
  if (stack_.empty()) wrote_root_ = true;
  return *this;
}

JsonWriter &JsonWriter::open(bool object, char bracket, bool one_line) {
  before_value();
  out_ << bracket;
  stack_.push_back({object, !one_line && static_cast<int>(stack_.size()) < pretty_depth_});
  return *this;
}

JsonWriter &JsonWriter::close(bool object, char bracket) {
  if (stack_.empty() || stack_.back().object != object)
    throw std::logic_error(std::string("JsonWriter: unmatched '") + bracket + "'");
  const Level l = stack_.back();
  if (l.have_key) throw std::logic_error("JsonWriter: a key without a value");
  stack_.pop_back();
  if (l.pretty && !l.empty) newline(stack_.size());
  out_ << bracket;
  if (stack_.empty()) {
    wrote_root_ = true;
    out_ << '\n';
  }
  return *this;
}

JsonWriter &JsonWriter::begin_object(bool one_line) { return open(true, '{', one_line); }
JsonWriter &JsonWriter::end_object() { return close(true, '}'); }
JsonWriter &JsonWriter::begin_array(bool one_line) { return open(false, '[', one_line); }
JsonWriter &JsonWriter::end_array() { return close(false, ']'); }
JsonWriter &JsonWriter::value(std::string_view s) { return raw(json_quote(s)); }
JsonWriter &JsonWriter::value(double v, int decimals) { return raw(json_number(v, decimals)); }
JsonWriter &JsonWriter::value(bool b) { return raw(b ? "true" : "false"); }
JsonWriter &JsonWriter::null() { return raw("null"); }
JsonWriter &JsonWriter::integer(long long v) { return raw(std::to_string(v)); }
JsonWriter &JsonWriter::unsigned_integer(unsigned long long v) { return raw(std::to_string(v)); }

void write_text_file(const std::string &path, const std::string &text) {
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  if (!f) throw std::runtime_error("cannot write " + path);
  f << text << '\n';
  f.close();
  if (!f) throw std::runtime_error("writing " + path + " failed");
}

}  // namespace balance
