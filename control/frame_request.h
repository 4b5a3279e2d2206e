// SPDX-License-Identifier: LGPL-2.1-or-later
// Frame requests: the back-channel message a remote client (volraynav) sends to
// the renderer (volraysrc) over UDP or TCP.  docs/user/remote-sessions.md describes it in prose.
//
// Wire format, version 3: exactly kFrameRequestSize (120) bytes, little endian.
//
//   offset size  field
//        0    4  magic "BLRQ"
//        4    2  version (kFrameRequestVersion)
//        6    2  message size in bytes (120 for version 3, 96 for version 2,
//                88 for version 1)
//        8    4  client id (nonzero; random per client session)
//       12    4  sequence number (nonzero; strictly increasing per client)
//       16    8  azimuth, IEEE-754 float64, degrees, |azimuth| <= kMaxAzimuth
//       24    8  elevation, float64, degrees, [-90, 90]
//       32    8  distance, float64, largest volume sides, [0.01, 100]
//       40    8  fov, float64, degrees, [1, 170]
//       48    4  time step, int32, [0, kMaxTimestep]
//       52    4  flags: bit 0 camera, bit 1 transfer function, bit 2 time step
//                (which fields the request sets), bit 3 latency report; other
//                bits must be 0
//       56    1  transfer-function preset name length (0..kMaxPresetName)
//       57   31  the name ([A-Za-z0-9._-]), then zero padding
//       88    4  latency report: the sequence number of an earlier request of
//                this client that a frame answered (nonzero with bit 3, else 0)
//       92    4  and the client's measured latency of it: request sent to the
//                answering frame decoded, microseconds (<= kMaxReportedLatencyUs
//                with bit 3, else 0)
//       96   24  focal point x, y, z, float64 each: the point the orbit camera
//                turns around, in largest volume sides from the box centre
//                (render/scene.h's world), each within +-kMaxFocalPoint; part
//                of the camera (bit 0)
//
// Versions 1 (the first 88 bytes: no latency report) and 2 (the first 96: no
// focal point) still decode, with the focal point at the box centre: a camera
// request of an older client is the orbit about the centre it always meant.
// The report closes the latency loop: the server learns what its plan of a
// frame's arrival missed end to end (the request's own trip, the client's
// decode, a queue it does not model) and keeps that much of the target in
// reserve (frame_controller.h, the delivery margin).
//
// Every field is validated even when its flag is clear (a clear field must still
// be in range), so a message either passes whole or is rejected whole.  The
// camera is absolute: a lost request changes nothing, and the next one carries
// the whole camera again.  The size in the prefix makes TCP framing simple: a
// reader checks the 8-byte prefix (frame_request_message_size) and reads the rest.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <list>
#include <stdexcept>
#include <string>
#include <unordered_map>

namespace balance {

constexpr uint16_t kFrameRequestVersion = 3;
constexpr size_t kFrameRequestSize = 120;   // what encode_frame_request writes (version 3)
constexpr size_t kFrameRequestV2Size = 96;  // version 2, still accepted
constexpr size_t kFrameRequestV1Size = 88;  // version 1, still accepted
constexpr size_t kFrameRequestMaxSize = kFrameRequestSize;
constexpr size_t kFrameRequestPrefix = 8;  // magic, version, size
constexpr size_t kMaxPresetName = 31;
constexpr double kMaxAzimuth = 1.0e6;
constexpr int32_t kMaxTimestep = 1 << 24;
constexpr double kMaxFocalPoint = 10.0;  // largest volume sides, per component

constexpr uint32_t kRequestCamera = 1u << 0;
constexpr uint32_t kRequestTransferFunction = 1u << 1;
constexpr uint32_t kRequestTimestep = 1u << 2;
constexpr uint32_t kRequestLatencyReport = 1u << 3;
constexpr uint32_t kRequestFlagsMask =
    kRequestCamera | kRequestTransferFunction | kRequestTimestep | kRequestLatencyReport;
constexpr uint32_t kMaxReportedLatencyUs = 600u * 1000u * 1000u;  // 10 minutes

struct FrameRequest {
  uint32_t client_id = 0;
  uint32_t sequence = 0;
  uint32_t flags = 0;
  // The defaults are volraysrc's.
  double azimuth = 30.0, elevation = 20.0, distance = 2.2, fov = 35.0;
  int32_t timestep = 0;
  std::string transfer_function;  // a preset name, or empty
  // With kRequestLatencyReport: an earlier request of this client that a frame
  // answered, and the latency the client measured for it.
  uint32_t answered_sequence = 0;
  uint32_t answered_latency_us = 0;
  // With kRequestCamera: the orbit's focal point (x, y, z); the box centre.
  std::array<double, 3> focal{0.0, 0.0, 0.0};

  bool operator==(const FrameRequest &o) const;
};

// Why a message was not accepted.
enum class RequestReject { Size, Magic, Version, Range, Name, Flags, Replay };
const char *request_reject_name(RequestReject r);

class RequestError : public std::runtime_error {
 public:
  RequestError(RequestReject reason, const std::string &what) : std::runtime_error(what), reason_(reason) {}
  RequestReject reason() const { return reason_; }

 private:
  RequestReject reason_;
};

// Checks a request (the same rules the decoder applies); throws RequestError.
void validate_frame_request(const FrameRequest &r);

// Encodes a valid request; throws RequestError for an invalid one.
std::array<uint8_t, kFrameRequestSize> encode_frame_request(const FrameRequest &r);

// Decodes and validates `size` bytes (which must be one whole message).
FrameRequest decode_frame_request(const uint8_t *data, size_t size);

// For stream framing: the size of the message whose first kFrameRequestPrefix
// bytes are at `data` (magic, then version 1 with 88, 2 with 96 or 3 with 120), or
// 0 for a bad prefix: the stream has lost its framing and should be closed.
size_t frame_request_message_size(const uint8_t *data, size_t size);
inline bool frame_request_prefix_ok(const uint8_t *data, size_t size) {
  return frame_request_message_size(data, size) != 0;
}

// The 64-bit tag of a request (client id high, sequence low): what volraysrc
// puts into GstVolrayMeta.client_request, 0 meaning "none".
inline uint64_t request_tag(uint32_t client_id, uint32_t sequence) {
  return (static_cast<uint64_t>(client_id) << 32) | sequence;
}

// The 32-bit echo of a tag for the codec's frame header: the sequence mixed
// with a multiplicative hash of the client id (Knuth's 2^32 / phi), so that two
// clients with the same sequence number get different echoes.  Nonzero for a
// nonzero tag; 0 for 0.  A client compares it with the echo of its own tags.
uint32_t request_echo(uint64_t tag);

// Replay and reordering protection: accepts a sequence number only if it is
// greater than the last one accepted from the same client.  Remembers at most
// `capacity` clients (least recently accepted forgotten first), so a flood of
// made-up client ids costs bounded memory.
class SequenceFilter {
 public:
  explicit SequenceFilter(size_t capacity = 64);
  bool accept(uint32_t client_id, uint32_t sequence);
  size_t clients() const { return last_.size(); }

 private:
  struct Entry {
    uint32_t sequence;
    std::list<uint32_t>::iterator order;
  };
  size_t capacity_;
  std::list<uint32_t> order_;  // most recently accepted first
  std::unordered_map<uint32_t, Entry> last_;
};

}  // namespace balance
