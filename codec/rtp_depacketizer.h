// SPDX-License-Identifier: LGPL-2.1-or-later
// rtpbalancedepay's packet parsing and frame reassembly, without GStreamer
// types, so that it can be fuzzed and tested on its own (fuzz/fuzz_rtp_depay.cpp);
// the element (gst/gstrtpbalancedepay.cpp) maps the RTP buffer, passes the
// payload here and pushes what finish() builds.
//
// A packet (codec/rtp_format.h) is malformed, and add_packet() returns false,
// when its header is short, names another stream version, sets unknown flags or
// the reserved field, gives a frame size outside 1..kMaxDimension, disagrees with
// the open frame's other packets (size, key flag), or holds a chunk that is
// short, outside the frame's block rows, empty, at an offset beyond its slice,
// with a raw size implausible for its rows or a packed size LZ4 cannot produce
// from it, that would take the open frame past kMaxFrameBytes, or that
// disagrees with earlier fragments of its slice.  Chunks before the faulty one
// stay in the frame.
//
// Packets of a frame already pushed (no later frame number and no later RTP
// timestamp than the last frame finished) are ignored, and so are packets of a
// frame earlier than the open one in the same sense (fuzz_rtp_depay found that
// one reordered packet of a lost frame pushed the open frame unfinished and an
// older frame after it); a restarted encoder counts frames from 0 again, but
// its timestamps go on.  A packet of a later
// frame while one is open means the open frame's marker packet was lost: the
// caller's end_open is called first, to finish() or drop() it.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <map>
#include <vector>

#include "codec/frame_header.h"

namespace balance {

// A rebuilt version-3 frame: the complete slices in row order, the rows between
// them (slices with a fragment missing, rows no packet described) as missing
// entries of the slice table.
struct DepacketizedFrame {
  std::vector<uint8_t> bytes;
  FrameHeader header;  // what bytes start with, slice table included
  uint64_t pts = 0;    // as passed with the frame's first packet
};

class RtpDepacketizer {
 public:
  // Fragments are kept as they arrive (memory grows with the bytes received,
  // not with the sizes a packet claims), up to this many bytes per frame.
  static constexpr size_t kMaxFrameBytes = 256u << 20;

  // Reads one RTP payload of `size` bytes with the packet's RTP timestamp and
  // the pts to give its frame; false if the packet is malformed (header comment).
  bool add_packet(const uint8_t *payload, size_t size, uint32_t rtptime, uint64_t pts,
                  const std::function<void()> &end_open);

  bool open() const { return open_; }
  // The open frame's fields (size, number, key, alpha, echo; no slice table).
  const FrameHeader &open_header() const { return frame_.header; }
  uint32_t open_rtptime() const { return frame_.rtptime; }

  // Builds the open frame, closes it and remembers it as the last one pushed.
  // Only while open().
  DepacketizedFrame finish();
  // Closes the open frame without building it; the last frame pushed stays
  // what it was.
  void drop();
  // Forgets the open frame and the last frame pushed (after a flush).
  void reset();

 private:
  struct Slice {
    SliceEntry entry;
    std::map<uint32_t, std::vector<uint8_t>> fragments;  // by offset
    bool complete() const;
  };
  struct Frame {
    FrameHeader header;  // the frame fields; the slice table is made by finish()
    uint64_t pts = 0;
    uint32_t rtptime = 0;
    std::map<uint16_t, Slice> slices;  // by first row
    size_t bytes = 0;                  // received so far
  };
  bool add_chunks(const uint8_t *p, size_t size);

  bool open_ = false;
  Frame frame_;
  bool have_pushed_ = false;
  uint32_t last_pushed_ = 0;          // frame number
  uint32_t last_pushed_rtptime_ = 0;  // and RTP timestamp of the last frame pushed
};

}  // namespace balance
