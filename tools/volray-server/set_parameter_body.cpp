// SPDX-License-Identifier: LGPL-2.1-or-later
// volray-server's SET_PARAMETER body parser (set_parameter_body.h).
#include "tools/volray-server/set_parameter_body.h"

#include <glib.h>

#include <algorithm>
#include <cctype>
#include <sstream>

#include "tools/common/cli.h"

namespace balance {

namespace {

// Only base64's alphabet, and no longer than a body's worth of bytes encoded.
bool looks_base64(const std::string &v) {
  return !v.empty() && v.size() <= 4 * kMaxSetParameterBody / 3 && std::all_of(v.begin(), v.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '+' || c == '/' || c == '=';
  });
}

}  // namespace

SetParameterBody parse_set_parameter_body(const uint8_t *data, size_t size) {
  SetParameterBody out;
  if (data == nullptr) size = 0;
  if (size > kMaxSetParameterBody) {
    out.oversized = true;
    out.messages.emplace_back(reinterpret_cast<const char *>(data), kMaxSetParameterBody);
    return out;
  }
  std::string body = size ? std::string(reinterpret_cast<const char *>(data), size) : std::string();
  body = body.substr(0, body.find('\0'));
  std::istringstream in(body);
  std::string line;
  int requests = 0;
  while (std::getline(in, line)) {
    line = trim(line);
    if (line.empty()) continue;
    const size_t colon = line.find(':');
    const std::string name = trim(line.substr(0, colon));
    if (colon == std::string::npos || g_ascii_strcasecmp(name.c_str(), kRequestParameter) != 0) {
      out.not_understood += name + "\r\n";
      continue;
    }
    if (++requests > kMaxRequestsPerBody) {
      out.too_many = true;
      break;
    }
    const std::string value = trim(line.substr(colon + 1));
    if (!looks_base64(value)) {
      out.messages.push_back(value);
      continue;
    }
    gsize n = 0;
    guchar *bytes = g_base64_decode(value.c_str(), &n);
    out.messages.emplace_back(reinterpret_cast<const char *>(bytes), n);
    g_free(bytes);
  }
  return out;
}

int set_parameter_status(const SetParameterBody &body, bool all_accepted) {
  if (body.oversized) return 413;
  if (!body.not_understood.empty()) return 451;
  if (body.too_many || !all_accepted) return 400;
  return 200;
}

}  // namespace balance
