// SPDX-License-Identifier: LGPL-2.1-or-later
// Prints control/frame_request.cpp's encoding of a set of requests, for the
// test of the page's serializer (frame_request_test.mjs): one JSON object a
// line with the fields, then "hex" (the 120 bytes) or "reject" (the reason's
// name, for an invalid request), and "echo", request_echo() of its tag.
// Doubles are printed with 17 significant digits (NaN as null), so that JavaScript reads
// back the very same values.
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

#include "control/frame_request.h"

namespace {

// JSON has no NaN: null stands for it.
std::string num(double v) {
  if (v != v) return "null";
  char b[32];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}

void print(const balance::FrameRequest &r) {
  std::printf(
      "{\"client_id\":%u,\"sequence\":%u,\"flags\":%u,\"azimuth\":%s,\"elevation\":%s,\"distance\":%s,"
      "\"fov\":%s,\"timestep\":%d,\"transfer_function\":\"%s\",\"answered_sequence\":%u,"
      "\"answered_latency_us\":%u,\"focal\":[%s,%s,%s],\"echo\":%u,",
      r.client_id, r.sequence, r.flags, num(r.azimuth).c_str(), num(r.elevation).c_str(), num(r.distance).c_str(),
      num(r.fov).c_str(), r.timestep, r.transfer_function.c_str(), r.answered_sequence, r.answered_latency_us,
      num(r.focal[0]).c_str(), num(r.focal[1]).c_str(), num(r.focal[2]).c_str(),
      balance::request_echo(balance::request_tag(r.client_id, r.sequence)));
  try {
    const auto bytes = balance::encode_frame_request(r);
    std::string hex;
    char b[3];
    for (uint8_t v : bytes) {
      std::snprintf(b, sizeof b, "%02x", v);
      hex += b;
    }
    std::printf("\"hex\":\"%s\"}\n", hex.c_str());
  } catch (const balance::RequestError &e) {
    std::printf("\"reject\":\"%s\"}\n", balance::request_reject_name(e.reason()));
  }
}

}  // namespace

int main() {
  using balance::FrameRequest;
  std::vector<FrameRequest> cases;
  FrameRequest r;
  r.client_id = 0x9a3f0c21u;
  r.sequence = 1;
  r.flags = balance::kRequestCamera;
  cases.push_back(r);  // the defaults
  r.sequence = 2;
  r.azimuth = -123.456789012345;
  r.elevation = 89.999;
  r.distance = 0.01;
  r.fov = 170.0;
  r.focal = {0.1 + 0.2, -10.0, 10.0};  // a pan: not a short decimal, and both bounds
  cases.push_back(r);
  r.sequence = 3;
  r.flags = balance::kRequestCamera | balance::kRequestTransferFunction | balance::kRequestTimestep;
  r.transfer_function = "cool-warm_2.v1";
  r.timestep = 42;
  r.azimuth = 1.0e6;
  r.elevation = -90.0;
  cases.push_back(r);
  r.sequence = 0xfffffff0u;
  r.flags = balance::kRequestCamera | balance::kRequestLatencyReport;
  r.answered_sequence = 0xffffffefu;
  r.answered_latency_us = balance::kMaxReportedLatencyUs;
  r.transfer_function = std::string(balance::kMaxPresetName, 'Z');
  r.azimuth = 0.1 + 0.2;  // not a short decimal
  r.distance = 100.0;
  r.fov = 1.0;
  r.timestep = balance::kMaxTimestep;
  cases.push_back(r);
  r.client_id = 1;
  r.sequence = 10;
  r.flags = balance::kRequestLatencyReport;  // a report alone
  r.answered_sequence = 9;
  r.answered_latency_us = 0;
  r.transfer_function.clear();
  r.azimuth = -0.0;
  r.timestep = 0;
  cases.push_back(r);
  // Invalid ones: the page must refuse what the server would.
  FrameRequest bad = cases[0];
  bad.client_id = 0;
  cases.push_back(bad);
  bad = cases[0];
  bad.elevation = 90.5;
  cases.push_back(bad);
  bad = cases[0];
  bad.distance = std::numeric_limits<double>::quiet_NaN();
  cases.push_back(bad);
  bad = cases[0];
  bad.flags = 16;
  cases.push_back(bad);
  bad = cases[0];
  bad.transfer_function = "has space";
  cases.push_back(bad);
  bad = cases[0];
  bad.flags = balance::kRequestTransferFunction;
  cases.push_back(bad);
  bad = cases[4];
  bad.answered_sequence = 10;  // not earlier than the request
  cases.push_back(bad);
  bad = cases[4];
  bad.answered_latency_us = balance::kMaxReportedLatencyUs + 1;
  cases.push_back(bad);
  bad = cases[0];
  bad.answered_latency_us = 5;  // report fields without the flag
  cases.push_back(bad);
  bad = cases[0];
  bad.timestep = -1;
  cases.push_back(bad);
  bad = cases[0];
  bad.focal[2] = 10.5;  // past the bound
  cases.push_back(bad);
  bad = cases[0];
  bad.focal[0] = std::numeric_limits<double>::quiet_NaN();
  cases.push_back(bad);
  for (const FrameRequest &c : cases) print(c);
  return 0;
}
