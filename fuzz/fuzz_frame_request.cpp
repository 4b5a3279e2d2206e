// SPDX-License-Identifier: LGPL-2.1-or-later
// libFuzzer target for the frame-request message (control/frame_request.h):
// decode_frame_request and frame_request_prefix_ok on the input as one message.
// A RequestError is the right answer for bad bytes.  A message that decodes must
// have a good prefix, pass validate_frame_request and encode back to the same
// 120 bytes (the format has one encoding per request, so the check is exact);
// a version-1 (88 bytes) or version-2 (96 bytes) message to the same first 88
// or 96 bytes, but for the version and size fields (the encoder writes version
// 3), with no latency report (version 1) and the focal point at the centre.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "control/frame_request.h"

namespace {
[[noreturn]] void finding(const char *what) {
  std::fprintf(stderr, "fuzz_frame_request: %s\n", what);
  std::abort();
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  const bool prefix = balance::frame_request_prefix_ok(data, size);
  balance::FrameRequest r;
  try {
    r = balance::decode_frame_request(data, size);
  } catch (const balance::RequestError &e) {
    if (balance::request_reject_name(e.reason())[0] == '\0') finding("reject without a name");
    return 0;
  }
  if (!prefix) finding("decoded a message whose prefix is rejected");
  try {
    balance::validate_frame_request(r);
  } catch (const balance::RequestError &) {
    finding("decoded a request that does not validate");
  }
  const auto bytes = balance::encode_frame_request(r);
  if (size == balance::kFrameRequestSize) {
    if (std::memcmp(bytes.data(), data, size) != 0) finding("decoded request does not encode to the same bytes");
  } else if (size == balance::kFrameRequestV1Size || size == balance::kFrameRequestV2Size) {
    if (std::memcmp(bytes.data(), data, 4) != 0 || std::memcmp(bytes.data() + 8, data + 8, size - 8) != 0)
      finding("decoded older request does not encode to the same fields");
    for (size_t i = size; i < balance::kFrameRequestSize; ++i)
      if (bytes[i] != 0) finding("an older request encodes with a field it cannot carry");
  } else {
    finding("decoded a message of neither size");
  }
  if (balance::request_echo(balance::request_tag(r.client_id, r.sequence)) == 0) finding("zero echo for a request");
  return 0;
}
