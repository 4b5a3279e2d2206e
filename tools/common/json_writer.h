// SPDX-License-Identifier: LGPL-2.1-or-later
// A small streaming JSON writer for the tools' result files (eval-bench's
// results.json, scale-bench, train-model).  Every string (keys included) goes
// through json_quote(), so an error message from
// GStreamer or a file name cannot break the document; numbers that are not
// finite are written as null (JSON has no NaN or Infinity).
//
//   JsonWriter w(out);
//   w.begin_object().field("name", "x264@low").field("ms_ssim", 0.99, 4);
//   w.key("frames").begin_array().value(1).value(2).end_array();
//   w.end_object();
//
// Commas are placed by the writer.  Containers opened at a depth below
// `pretty_depth` put their members on their own indented lines, unless opened
// with one_line = true (a short list of numbers); deeper ones stay on one line
// (a frame record is one line in results.json).
#pragma once

#include <cstdint>
#include <ostream>
#include <string>
#include <string_view>
#include <vector>

namespace balance {

// `s` as a JSON string literal, quotes included: '"' and '\' escaped, control
// characters as \n, \t, ... or \u00XX, bytes that are not valid UTF-8 as
// \ufffd (the replacement character), everything else as it is.
std::string json_quote(std::string_view s);

// `v` as a JSON number with `decimals` digits after the point (fixed
// notation), or when decimals < 0 a whole number as an integer and any other
// in the shortest form that reads back to `v`; "null" when `v` is NaN or
// infinite.
std::string json_number(double v, int decimals = -1);

class JsonWriter {
 public:
  explicit JsonWriter(std::ostream &out, int pretty_depth = 2) : out_(out), pretty_depth_(pretty_depth) {}

  JsonWriter &begin_object(bool one_line = false);
  JsonWriter &end_object();
  JsonWriter &begin_array(bool one_line = false);
  JsonWriter &end_array();
  // The next value belongs to this key (inside an object only).
  JsonWriter &key(std::string_view k);

  JsonWriter &value(std::string_view s);
  JsonWriter &value(const char *s) { return value(std::string_view(s)); }
  JsonWriter &value(const std::string &s) { return value(std::string_view(s)); }
  JsonWriter &value(double v, int decimals = -1);
  JsonWriter &value(int v) { return integer(v); }
  JsonWriter &value(long v) { return integer(v); }
  JsonWriter &value(long long v) { return integer(v); }
  JsonWriter &value(unsigned v) { return unsigned_integer(v); }
  JsonWriter &value(unsigned long v) { return unsigned_integer(v); }
  JsonWriter &value(unsigned long long v) { return unsigned_integer(v); }
  JsonWriter &value(bool b);
  JsonWriter &null();

  // key(k).value(v)
  template <class T>
  JsonWriter &field(std::string_view k, const T &v) {
    return key(k).value(v);
  }
  JsonWriter &field(std::string_view k, double v, int decimals) { return key(k).value(v, decimals); }

  // True once every container opened has been closed again.
  bool complete() const { return stack_.empty() && wrote_root_; }

 private:
  struct Level {
    bool object, pretty, empty = true, have_key = false;
  };
  JsonWriter &integer(long long v);
  JsonWriter &unsigned_integer(unsigned long long v);
  void before_value();  // the comma, newline and indent before a value (or a key)
  JsonWriter &raw(const std::string &text);
  JsonWriter &open(bool object, char bracket, bool one_line);
  JsonWriter &close(bool object, char bracket);
  void newline(size_t depth);

  std::ostream &out_;
  int pretty_depth_;
  std::vector<Level> stack_;
  bool wrote_root_ = false;
};

// Writes `text` to `path`; throws std::runtime_error naming the file when it
// cannot be written.
void write_text_file(const std::string &path, const std::string &text);

}  // namespace balance
