// SPDX-License-Identifier: LGPL-2.1-or-later
// Packet parsing and frame reassembly of rtpbalancedepay (rtp_depacketizer.h).
#include "codec/rtp_depacketizer.h"

#include <lz4.h>

#include <algorithm>
#include <cstring>

#include "codec/rtp_format.h"

namespace balance {

namespace {
// Big-endian reads that fail instead of reading past the end (as
// GstByteReader's, which the element used before this file existed).
class BeReader {
 public:
  BeReader(const uint8_t *p, size_t n) : p_(p), n_(p ? n : 0) {}
  size_t remaining() const { return n_ - pos_; }
  bool u8(uint8_t &v) {
    if (remaining() < 1) return false;
    v = p_[pos_++];
    return true;
  }
  bool u16(uint16_t &v) {
    if (remaining() < 2) return false;
    v = static_cast<uint16_t>((p_[pos_] << 8) | p_[pos_ + 1]);
    pos_ += 2;
    return true;
  }
  bool u32(uint32_t &v) {
    if (remaining() < 4) return false;
    v = (static_cast<uint32_t>(p_[pos_]) << 24) | (static_cast<uint32_t>(p_[pos_ + 1]) << 16) |
        (static_cast<uint32_t>(p_[pos_ + 2]) << 8) | p_[pos_ + 3];
    pos_ += 4;
    return true;
  }
  const uint8_t *take(size_t k) {
    if (remaining() < k) return nullptr;
    const uint8_t *q = p_ + pos_;
    pos_ += k;
    return q;
  }

 private:
  const uint8_t *p_;
  size_t n_;
  size_t pos_ = 0;
};
}  // namespace

bool RtpDepacketizer::Slice::complete() const {
  uint32_t end = 0;
  for (const auto &[off, bytes] : fragments) {
    if (off > end) return false;
    end = std::max<uint32_t>(end, off + static_cast<uint32_t>(bytes.size()));
  }
  return end == entry.packed_size;
}

bool RtpDepacketizer::add_packet(const uint8_t *payload, size_t size, uint32_t rtptime, uint64_t pts,
                                 const std::function<void()> &end_open) {
  BeReader r(payload, size);
  uint8_t version = 0, flags = 0;
  uint16_t width = 0, height = 0, reserved = 0;
  uint32_t number = 0, alpha_bits = 0, echo = 0, hash = 0;
  if (!r.u8(version) || !r.u8(flags) || !r.u16(width) || !r.u16(height) || !r.u16(reserved) || !r.u32(number) ||
      !r.u32(alpha_bits) || !r.u32(echo) || !r.u32(hash))
    return false;
  constexpr uint8_t kKnown = kPacketFlagKey | kPacketFlagLossless | kPacketFlagExact;
  if (version != kStreamVersion || (flags & ~kKnown) || reserved || width == 0 || height == 0 ||
      width > kMaxDimension || height > kMaxDimension)
    return false;
  // Late or repeated packets of a frame already pushed.
  if (have_pushed_ && static_cast<int32_t>(number - last_pushed_) <= 0 &&
      static_cast<int32_t>(rtptime - last_pushed_rtptime_) <= 0)
    return true;

  const bool key = (flags & kPacketFlagKey) != 0;
  const bool other = open_ && (number != frame_.header.frame_number || rtptime != frame_.rtptime);
  // A packet of an earlier frame than the open one (reordered behind its
  // packets; its own frame was never pushed) is as late: taking it would push
  // the open frame unfinished, then the older frame after it.
  if (other && static_cast<int32_t>(number - frame_.header.frame_number) <= 0 &&
      static_cast<int32_t>(rtptime - frame_.rtptime) <= 0)
    return true;
  if (other) {
    end_open();  // a later frame: the marker of the open one was lost
    if (open_) drop();
  }
  if (!open_) {
    open_ = true;
    frame_ = Frame();
    frame_.header.width = width;
    frame_.header.height = height;
    frame_.header.frame_number = number;
    frame_.header.key = key;
    frame_.header.lossless = (flags & kPacketFlagLossless) != 0;
    frame_.header.exact = (flags & kPacketFlagExact) != 0;
    frame_.header.exact_hash = hash;
    std::memcpy(&frame_.header.alpha, &alpha_bits, 4);
    frame_.header.request_echo = echo;
    frame_.pts = pts;
    frame_.rtptime = rtptime;
  } else if (width != frame_.header.width || height != frame_.header.height || key != frame_.header.key ||
             ((flags & kPacketFlagLossless) != 0) != frame_.header.lossless ||
             ((flags & kPacketFlagExact) != 0) != frame_.header.exact || hash != frame_.header.exact_hash) {
    return false;  // disagrees with the frame's other packets
  }
  return add_chunks(payload + kPacketHeaderSize, size - kPacketHeaderSize);
}

bool RtpDepacketizer::add_chunks(const uint8_t *p, size_t size) {
  Frame &f = frame_;
  const int rows_total = f.header.blocks_y();
  const size_t row_blocks = static_cast<size_t>(f.header.blocks_x());
  BeReader r(p, size);
  while (r.remaining() > 0) {
    uint16_t first = 0, rows = 0;
    uint32_t raw = 0, packed = 0, offset = 0;
    if (!r.u16(first) || !r.u16(rows) || !r.u32(raw) || !r.u32(packed) || !r.u32(offset)) return false;
    const size_t max_raw = std::min<size_t>(max_raw_size(rows * row_blocks), LZ4_MAX_INPUT_SIZE);
    if (rows == 0 || first + rows > rows_total || packed == 0 || offset >= packed || raw == 0 || raw > max_raw ||
        packed > static_cast<uint32_t>(LZ4_compressBound(static_cast<int>(raw))))
      return false;
    const uint32_t len = static_cast<uint32_t>(std::min<size_t>(packed - offset, r.remaining()));
    const uint8_t *data = len > 0 ? r.take(len) : nullptr;
    if (data == nullptr) return false;
    if (f.bytes + len > kMaxFrameBytes) return false;
    Slice &s = f.slices[first];
    if (s.fragments.empty()) {
      s.entry.first_row = first;
      s.entry.rows = rows;
      s.entry.raw_size = raw;
      s.entry.packed_size = packed;
    } else if (s.entry.rows != rows || s.entry.raw_size != raw || s.entry.packed_size != packed) {
      return false;
    }
    std::vector<uint8_t> &frag = s.fragments[offset];
    f.bytes += len - std::min<size_t>(frag.size(), len);
    frag.assign(data, data + len);  // a duplicate replaces its first copy
  }
  return true;
}

DepacketizedFrame RtpDepacketizer::finish() {
  Frame &f = frame_;
  DepacketizedFrame out;
  FrameHeader &h = out.header;
  h = f.header;
  h.slices.clear();
  const int rows = h.blocks_y();
  int cursor = 0;
  std::vector<const Slice *> used;
  for (const auto &[first, s] : f.slices) {
    if (!s.complete() || first < cursor) continue;  // incomplete, or overlaps one taken (inconsistent sender)
    if (first > cursor) {
      SliceEntry gap;
      gap.first_row = static_cast<uint16_t>(cursor);
      gap.rows = static_cast<uint16_t>(first - cursor);
      h.slices.push_back(gap);
    }
    h.slices.push_back(s.entry);
    used.push_back(&s);
    cursor = first + s.entry.rows;
  }
  if (cursor < rows) {
    SliceEntry gap;
    gap.first_row = static_cast<uint16_t>(cursor);
    gap.rows = static_cast<uint16_t>(rows - cursor);
    h.slices.push_back(gap);
  }
  out.bytes.resize(h.header_size() + h.payload_size());
  write_header(h, out.bytes.data());
  uint8_t *p = out.bytes.data() + h.header_size();
  for (const Slice *s : used) {
    for (const auto &[off, bytes] : s->fragments) std::memcpy(p + off, bytes.data(), bytes.size());
    p += s->entry.packed_size;
  }
  out.pts = f.pts;
  have_pushed_ = true;
  last_pushed_ = h.frame_number;
  last_pushed_rtptime_ = f.rtptime;
  drop();
  return out;
}

void RtpDepacketizer::drop() {
  open_ = false;
  frame_.slices.clear();
  frame_.bytes = 0;
}

void RtpDepacketizer::reset() {
  drop();
  frame_ = Frame();
  have_pushed_ = false;
}

}  // namespace balance
