// A small streaming JSON writer for the tools' result files: commas placed by
// nesting state, every string escaped (quotes, backslashes, control
// characters as \uXXXX), non-finite numbers written as null.
//
//   JsonOut j;
//   j.begin_object().key("rows").begin_array().num(1.5).str("a\"b").end_array().end_object();
//   j.write_file("out.json");
#pragma once

#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <vector>

namespace balance {

class JsonOut {
 public:
  JsonOut &begin_object() { return open('{'); }
  JsonOut &end_object() { return close('}'); }
  JsonOut &begin_array() { return open('['); }
  JsonOut &end_array() { return close(']'); }
  JsonOut &key(const std::string &k) {
    separate();
    quote(k);
    text_ += ": ";
    after_key_ = true;
    return *this;
  }
  JsonOut &str(const std::string &v) {
    separate();
    quote(v);
    return *this;
  }
  JsonOut &num(double v) {
    separate();
    if (!std::isfinite(v)) {
      text_ += "null";
    } else {
      char buf[32];
      std::snprintf(buf, sizeof buf, "%.10g", v);
      text_ += buf;
    }
    return *this;
  }
  JsonOut &boolean(bool v) {
    separate();
    text_ += v ? "true" : "false";
    return *this;
  }
  const std::string &text() const { return text_; }
  // Throws std::runtime_error when the file cannot be written.
  void write_file(const std::string &path) const {
    FILE *f = std::fopen(path.c_str(), "w");
    if (!f) throw std::runtime_error("cannot write " + path);
    const bool ok = std::fwrite(text_.data(), 1, text_.size(), f) == text_.size() && std::fputc('\n', f) != EOF;
    if (std::fclose(f) != 0 || !ok) throw std::runtime_error("writing " + path + " failed");
  }

  static std::string escape(const std::string &s) {
    std::string out;
    for (unsigned char c : s) {
      switch (c) {
        case '"': out += "\\\""; break;
        case '\\': out += "\\\\"; break;
        case '\n': out += "\\n"; break;
        case '\r': out += "\\r"; break;
        case '\t': out += "\\t"; break;
        default:
          if (c < 0x20) {
            char buf[8];
            std::snprintf(buf, sizeof buf, "\\u%04x", c);
            out += buf;
          } else {
            out += static_cast<char>(c);
          }
      }
    }
    return out;
  }

 private:
  JsonOut &open(char c) {
    separate();
    text_ += c;
    first_.push_back(true);
    return *this;
  }
  JsonOut &close(char c) {
    if (!first_.empty()) first_.pop_back();
    text_ += c;
    return *this;
  }
  // A comma before every value of a container but the first (not after a key).
  void separate() {
    if (after_key_) {
      after_key_ = false;
      return;
    }
    if (!first_.empty()) {
      if (!first_.back()) text_ += ", ";
      first_.back() = false;
    }
  }
  void quote(const std::string &s) {
    text_ += '"';
    text_ += escape(s);
    text_ += '"';
  }

  std::string text_;
  std::vector<bool> first_;
  bool after_key_ = false;
};

}  // namespace balance
