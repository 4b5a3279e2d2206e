// SPDX-License-Identifier: LGPL-2.1-or-later
// The body of a SET_PARAMETER (text/parameters, RFC 2326 section 10.9) as
// volray-server reads it: lines "volray-request: <base64 of a frame request>"
// (volraynav protocol=rtsp sends them), each handed to the session's
// volraysrc, which checks and counts it as it does a request on its
// request-port.  This parser only reads: it decides what to hand over and what
// to answer, and touches nothing (unit-tested on its own).
//
//   - a body over kMaxSetParameterBody bytes is not read: its first
//     kMaxSetParameterBody bytes go to volraysrc as one message (so that it is
//     counted where every request is counted, as malformed) and the answer is 413;
//   - the body ends at its first NUL; blank lines are skipped, names are
//     matched without regard to case, blanks around names and values dropped;
//   - a value that is not base64 goes over as its raw text (volraysrc counts
//     it malformed); a base64 one decoded;
//   - at most kMaxRequestsPerBody requests: at the one after, reading stops and
//     the answer is 400;
//   - other parameters are named back in a 451's body, "NAME\r\n" each.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace balance {

constexpr size_t kMaxSetParameterBody = 1024;  // bytes
constexpr int kMaxRequestsPerBody = 8;
constexpr const char *kRequestParameter = "volray-request";

struct SetParameterBody {
  std::vector<std::string> messages;  // the bytes for volraysrc, in order
  std::string not_understood;         // "NAME\r\n" per other parameter
  bool too_many = false;              // over kMaxRequestsPerBody requests
  bool oversized = false;             // over kMaxSetParameterBody bytes
};

SetParameterBody parse_set_parameter_body(const uint8_t *data, size_t size);

// The answer (RTSP status code): 413 for an oversized body, else 451 when a
// parameter was not understood, else 400 when there were too many requests or
// volraysrc refused one (all_accepted false), else 200.
int set_parameter_status(const SetParameterBody &body, bool all_accepted);

}  // namespace balance
