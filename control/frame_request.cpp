// SPDX-License-Identifier: LGPL-2.1-or-later
// Frame request encoding, strict decoding and replay filtering (frame_request.h).
#include "control/frame_request.h"

#include <cmath>
#include <cstring>

#include "codec/byte_writer.h"

namespace balance {

namespace {

constexpr uint8_t kMagic[4] = {'B', 'L', 'R', 'Q'};

uint16_t get16(const uint8_t *p) { return static_cast<uint16_t>(p[0] | (p[1] << 8)); }
uint32_t get32(const uint8_t *p) {
  uint32_t v = 0;
  for (int i = 3; i >= 0; --i) v = (v << 8) | p[i];
  return v;
}
uint64_t get64(const uint8_t *p) {
  uint64_t v = 0;
  for (int i = 7; i >= 0; --i) v = (v << 8) | p[i];
  return v;
}
void put_double(uint8_t *p, double d) {
  uint64_t bits;
  std::memcpy(&bits, &d, sizeof bits);
  put_u64le(p, bits);
}
double get_double(const uint8_t *p) {
  const uint64_t bits = get64(p);
  double d;
  std::memcpy(&d, &bits, sizeof d);
  return d;
}

[[noreturn]] void reject(RequestReject why, const std::string &what) {
  throw RequestError(why, std::string("frame request: ") + what);
}

void check_range(const char *name, double v, double lo, double hi) {
  // !(lo <= v && v <= hi) also rejects NaN.
  if (!std::isfinite(v) || !(lo <= v && v <= hi)) reject(RequestReject::Range, std::string(name) + " out of range");
}

// The message size of a version, 0 for an unknown one.
size_t size_of_version(uint16_t version) {
  switch (version) {
    case 1:
      return kFrameRequestV1Size;
    case 2:
      return kFrameRequestV2Size;
    case 3:
      return kFrameRequestSize;
    default:
      return 0;
  }
}

bool name_char_ok(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '.' || c == '_' || c == '-';
}

}  // namespace

bool FrameRequest::operator==(const FrameRequest &o) const {
  return client_id == o.client_id && sequence == o.sequence && flags == o.flags && azimuth == o.azimuth &&
         elevation == o.elevation && distance == o.distance && fov == o.fov && timestep == o.timestep &&
         transfer_function == o.transfer_function && answered_sequence == o.answered_sequence &&
         answered_latency_us == o.answered_latency_us && focal == o.focal;
}

const char *request_reject_name(RequestReject r) {
  switch (r) {
    case RequestReject::Size:
      return "size";
    case RequestReject::Magic:
      return "magic";
    case RequestReject::Version:
      return "version";
    case RequestReject::Range:
      return "range";
    case RequestReject::Name:
      return "name";
    case RequestReject::Flags:
      return "flags";
    case RequestReject::Replay:
      return "replay";
  }
  return "unknown";
}

void validate_frame_request(const FrameRequest &r) {
  if (r.client_id == 0) reject(RequestReject::Range, "client id 0");
  if (r.sequence == 0) reject(RequestReject::Range, "sequence number 0");
  if (r.flags & ~kRequestFlagsMask) reject(RequestReject::Flags, "unknown flag bits");
  check_range("azimuth", r.azimuth, -kMaxAzimuth, kMaxAzimuth);
  check_range("elevation", r.elevation, -90.0, 90.0);
  check_range("distance", r.distance, 0.01, 100.0);
  check_range("fov", r.fov, 1.0, 170.0);
  for (double c : r.focal) check_range("focal point", c, -kMaxFocalPoint, kMaxFocalPoint);
  if (r.timestep < 0 || r.timestep > kMaxTimestep) reject(RequestReject::Range, "time step out of range");
  if (r.transfer_function.size() > kMaxPresetName) reject(RequestReject::Name, "preset name too long");
  for (char c : r.transfer_function)
    if (!name_char_ok(c)) reject(RequestReject::Name, "preset name has a character outside [A-Za-z0-9._-]");
  if ((r.flags & kRequestTransferFunction) && r.transfer_function.empty())
    reject(RequestReject::Name, "transfer function flag set without a name");
  if (r.flags & kRequestLatencyReport) {
    if (r.answered_sequence == 0 || r.answered_sequence >= r.sequence)
      reject(RequestReject::Range, "latency report for a sequence number that is not an earlier request");
    if (r.answered_latency_us > kMaxReportedLatencyUs) reject(RequestReject::Range, "reported latency out of range");
  } else if (r.answered_sequence != 0 || r.answered_latency_us != 0) {
    reject(RequestReject::Flags, "latency report fields set without the flag");
  }
}

std::array<uint8_t, kFrameRequestSize> encode_frame_request(const FrameRequest &r) {
  validate_frame_request(r);
  std::array<uint8_t, kFrameRequestSize> out{};
  std::memcpy(out.data(), kMagic, 4);
  put_u16le(out.data() + 4, kFrameRequestVersion);
  put_u16le(out.data() + 6, static_cast<uint16_t>(kFrameRequestSize));
  put_u32le(out.data() + 8, r.client_id);
  put_u32le(out.data() + 12, r.sequence);
  put_double(out.data() + 16, r.azimuth);
  put_double(out.data() + 24, r.elevation);
  put_double(out.data() + 32, r.distance);
  put_double(out.data() + 40, r.fov);
  put_u32le(out.data() + 48, static_cast<uint32_t>(r.timestep));
  put_u32le(out.data() + 52, r.flags);
  out[56] = static_cast<uint8_t>(r.transfer_function.size());
  std::memcpy(out.data() + 57, r.transfer_function.data(), r.transfer_function.size());
  put_u32le(out.data() + 88, r.answered_sequence);
  put_u32le(out.data() + 92, r.answered_latency_us);
  for (size_t i = 0; i < 3; ++i) put_double(out.data() + 96 + 8 * i, r.focal[i]);
  return out;
}

size_t frame_request_message_size(const uint8_t *data, size_t size) {
  if (!data || size < kFrameRequestPrefix || std::memcmp(data, kMagic, 4) != 0) return 0;
  const size_t expected = size_of_version(get16(data + 4));
  return expected != 0 && get16(data + 6) == expected ? expected : 0;
}

FrameRequest decode_frame_request(const uint8_t *data, size_t size) {
  if (!data || (size != kFrameRequestSize && size != kFrameRequestV2Size && size != kFrameRequestV1Size))
    reject(RequestReject::Size, std::to_string(size) + " bytes, expected " + std::to_string(kFrameRequestSize) +
                                    " (or " + std::to_string(kFrameRequestV2Size) + " for version 2, " +
                                    std::to_string(kFrameRequestV1Size) + " for version 1)");
  if (std::memcmp(data, kMagic, 4) != 0) reject(RequestReject::Magic, "bad magic");
  const uint16_t version = get16(data + 4);
  const size_t expected = size_of_version(version);
  if (expected == 0) reject(RequestReject::Version, "version " + std::to_string(version));
  if (get16(data + 6) != expected || size != expected) reject(RequestReject::Size, "size field does not match");
  FrameRequest r;
  r.client_id = get32(data + 8);
  r.sequence = get32(data + 12);
  r.azimuth = get_double(data + 16);
  r.elevation = get_double(data + 24);
  r.distance = get_double(data + 32);
  r.fov = get_double(data + 40);
  r.timestep = static_cast<int32_t>(get32(data + 48));
  r.flags = get32(data + 52);
  const size_t len = data[56];
  if (len > kMaxPresetName) reject(RequestReject::Name, "preset name length " + std::to_string(len));
  for (size_t i = 57 + len; i < kFrameRequestV1Size; ++i)
    if (data[i] != 0) reject(RequestReject::Name, "nonzero padding after the preset name");
  r.transfer_function.assign(reinterpret_cast<const char *>(data + 57), len);
  if (version >= 2) {
    r.answered_sequence = get32(data + 88);
    r.answered_latency_us = get32(data + 92);
  } else if (r.flags & kRequestLatencyReport) {
    reject(RequestReject::Flags, "latency report flag in a version-1 request");
  }
  if (version >= 3)
    for (size_t i = 0; i < 3; ++i) r.focal[i] = get_double(data + 96 + 8 * i);
  validate_frame_request(r);
  return r;
}

uint32_t request_echo(uint64_t tag) {
  if (tag == 0) return 0;
  const uint32_t client = static_cast<uint32_t>(tag >> 32), seq = static_cast<uint32_t>(tag);
  const uint32_t e = (client * 0x9E3779B1u) ^ seq;
  return e != 0 ? e : 1;
}

SequenceFilter::SequenceFilter(size_t capacity) : capacity_(capacity > 0 ? capacity : 1) {}

bool SequenceFilter::accept(uint32_t client_id, uint32_t sequence) {
  auto it = last_.find(client_id);
  if (it != last_.end()) {
    if (sequence <= it->second.sequence) return false;
    it->second.sequence = sequence;
    order_.splice(order_.begin(), order_, it->second.order);
    return true;
  }
  if (last_.size() >= capacity_) {
    last_.erase(order_.back());
    order_.pop_back();
  }
  order_.push_front(client_id);
  last_.emplace(client_id, Entry{sequence, order_.begin()});
  return true;
}

}  // namespace balance
