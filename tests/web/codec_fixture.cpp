// SPDX-License-Identifier: LGPL-2.1-or-later
// Writes a recorded stream of video/x-balance frames and balancedec's decode of
// each, for the WebAssembly decoder's test (wasm_decoder_test.mjs) and the
// browser test (browser_test.mjs).
//
//   web-codec-fixture STREAM EXPECTED
//
// STREAM: the messages as a WebSocket session would carry them, each a u32
// little-endian length and the bytes.  They cover a key frame, delta frames
// with residuals at several levels and alphas, request echoes, a frame with a
// missing slice and one after it (stale residuals), a truncated message, a
// corrupt payload, a delta frame without its reference, and a size change.
// EXPECTED: per message, what codec/'s Decoder (the one balancedec runs) made
// of it: u32 status (0 decoded, 1 MissingReference, 2 BitstreamError), then for
// a decoded frame u32 width, height, frame number, request echo, missing
// slices, invalid blocks, f32 alpha, u32 key, and width * height * 4 RGBA bytes.
//
// Each frame is decoded twice, with the AVX2 kernels where the CPU has them
// and with the baseline ones (simd_dispatch.h), and the two must agree, so the
// expected bytes are those of the plain C++ kernels the WebAssembly build runs.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <vector>

#include "codec/codec_error.h"
#include "codec/decoder.h"
#include "codec/encoder.h"
#include "codec/frame_header.h"
#include "codec/simd_dispatch.h"

namespace {

using Bytes = std::vector<uint8_t>;

// A smooth picture with a moving disc and some texture: intra and residual
// blocks, every channel.
Bytes picture(int w, int h, int t) {
  Bytes rgba(static_cast<size_t>(w) * h * 4);
  const double cx = w * (0.3 + 0.05 * t), cy = h * 0.5, r = h * 0.3;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      uint8_t *p = &rgba[(static_cast<size_t>(y) * w + x) * 4];
      const double d = std::hypot(x - cx, y - cy);
      const double tex = 20.0 * std::sin(x * 0.7 + t) * std::cos(y * 0.45);
      const bool in = d < r;
      p[0] = static_cast<uint8_t>(std::fmin(255.0, std::fmax(0.0, (in ? 220.0 : 40.0 + x) + tex)));
      p[1] = static_cast<uint8_t>(std::fmin(255.0, std::fmax(0.0, (in ? 90.0 : 30.0 + y * 2) - tex)));
      p[2] = static_cast<uint8_t>(std::fmin(255.0, std::fmax(0.0, 128.0 + 100.0 * std::sin(0.05 * (x + y) + t))));
      p[3] = 255;
    }
  return rgba;
}

// Levels per block: all 7, or a pattern that changes with t (sparse levels too).
Bytes levels(const balance::Encoder &e, int t) {
  Bytes l(e.block_count());
  for (size_t b = 0; b < l.size(); ++b)
    l[b] = static_cast<uint8_t>(t < 0 ? 7 : (b * 5 + static_cast<size_t>(t) * 3) % 8);
  return l;
}

// Marks slice `k` of a frame missing, as a depayloader does for a lost slice.
Bytes drop_slice(const Bytes &frame, size_t k) {
  balance::FrameHeader h = balance::parse_header(frame.data(), frame.size());
  if (h.slices.size() < 2 || k >= h.slices.size()) throw std::runtime_error("drop_slice: too few slices");
  Bytes out(h.header_size());
  const uint8_t *packed = frame.data() + h.header_size();
  Bytes payload;
  for (size_t i = 0; i < h.slices.size(); ++i) {
    if (i != k) payload.insert(payload.end(), packed, packed + h.slices[i].packed_size);
    packed += h.slices[i].packed_size;
  }
  h.slices[k].raw_size = 0;
  h.slices[k].packed_size = 0;
  balance::write_header(h, out.data());
  out.insert(out.end(), payload.begin(), payload.end());
  return out;
}

void put32(std::FILE *f, uint32_t v) {
  const uint8_t b[4] = {static_cast<uint8_t>(v), static_cast<uint8_t>(v >> 8), static_cast<uint8_t>(v >> 16),
                        static_cast<uint8_t>(v >> 24)};
  std::fwrite(b, 1, 4, f);
}

struct Result {
  uint32_t status = 0;
  balance::FrameHeader h;
  size_t invalid = 0;
  Bytes rgba;
  bool operator==(const Result &o) const {
    return status == o.status && rgba == o.rgba && invalid == o.invalid && h.frame_number == o.h.frame_number;
  }
};

Result decode(balance::Decoder &d, const Bytes &m) {
  Result r;
  try {
    const balance::FrameHeader hh = balance::parse_header(m.data(), m.size());
    r.rgba.assign(static_cast<size_t>(hh.width) * hh.height * 4, 0);
    r.h = d.decode(m.data(), m.size(), r.rgba.data(), static_cast<size_t>(hh.width) * 4);
    r.invalid = d.invalid_blocks();
  } catch (const balance::MissingReference &) {
    r = Result{};
    r.status = 1;
  } catch (const balance::BitstreamError &) {
    r = Result{};
    r.status = 2;
  }
  return r;
}

}  // namespace

int main(int argc, char **argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: %s STREAM EXPECTED\n", argv[0]);
    return 2;
  }
  std::vector<Bytes> stream;
  {
    const int w = 100, h = 70;  // not multiples of 8: partial blocks at the edges
    balance::Encoder e(w, h);
    e.set_slice_rows(2);
    Bytes f;
    auto frame = [&](int t, int lt, float alpha, bool key, uint32_t echo) {
      e.set_request_echo(echo);
      const Bytes px = picture(w, h, t), lv = levels(e, lt);
      e.encode(px.data(), static_cast<size_t>(w) * 4, lv.data(), alpha, key, f);
      return f;
    };
    stream.push_back(frame(0, -1, 1.0f, true, 0));          // key frame, full level
    stream.push_back(frame(0, 0, 1.0f, false, 0x1234567));  // sparse levels
    stream.push_back(frame(1, 0, 1.0f, false, 7));          // residuals at the same levels
    stream.push_back(frame(1, 1, 2.5f, false, 8));          // another alpha
    stream.push_back(frame(2, 1, 2.5f, false, 9));
    stream.push_back(drop_slice(frame(3, 1, 2.5f, false, 10), 1));  // a lost slice
    stream.push_back(frame(4, 1, 2.5f, false, 11));                 // residuals on stale blocks
    Bytes truncated = frame(5, -1, 0.4f, false, 12);
    stream.push_back(Bytes(truncated.begin(), truncated.begin() + 20));  // malformed header: the reference stays
    stream.push_back(frame(5, 2, 0.4f, false, 13));  // frame 8 after 6: a gap the decoder does not bridge
    stream.push_back(frame(6, -1, 0.4f, true, 14));  // key frame
    Bytes corrupt = frame(7, 3, 0.4f, false, 15);
    const balance::FrameHeader ch = balance::parse_header(corrupt.data(), corrupt.size());
    for (size_t i = ch.header_size(); i < corrupt.size(); i += 3) corrupt[i] ^= 0x5A;  // breaks LZ4 or the bits
    stream.push_back(corrupt);                                                         // drops the reference
    stream.push_back(frame(8, 3, 0.4f, false, 16));                                    // so this one has none
    stream.push_back(frame(8, 4, 16.0f, true, 17));                                    // coarse
  }
  {
    const int w = 72, h = 41;  // a new size
    balance::Encoder e(w, h);
    Bytes f;
    for (int t = 0; t < 4; ++t) {
      const Bytes px = picture(w, h, t), lv = levels(e, t == 0 ? -1 : t);
      e.encode(px.data(), static_cast<size_t>(w) * 4, lv.data(), t < 2 ? 0.25f : 1.3f, t == 0, f);
      stream.push_back(f);
    }
  }

  std::FILE *fs = std::fopen(argv[1], "wb"), *fe = std::fopen(argv[2], "wb");
  if (!fs || !fe) {
    std::perror("web-codec-fixture");
    return 1;
  }
  balance::Decoder fast, baseline;
  for (size_t i = 0; i < stream.size(); ++i) {
    const Bytes &m = stream[i];
    balance::simd_allow_avx2(true);
    const Result r = decode(fast, m);
    balance::simd_allow_avx2(false);
    const Result rb = decode(baseline, m);
    balance::simd_allow_avx2(true);
    if (!(r == rb)) {
      std::fprintf(stderr, "message %zu: the AVX2 and baseline decodes differ\n", i);
      return 1;
    }
    put32(fs, static_cast<uint32_t>(m.size()));
    std::fwrite(m.data(), 1, m.size(), fs);
    put32(fe, r.status);
    if (r.status == 0) {
      for (uint32_t v : {uint32_t{r.h.width}, uint32_t{r.h.height}, r.h.frame_number, r.h.request_echo,
                         static_cast<uint32_t>(r.h.missing_slices()), static_cast<uint32_t>(r.invalid)})
        put32(fe, v);
      uint32_t a;
      std::memcpy(&a, &r.h.alpha, 4);
      put32(fe, a);
      put32(fe, r.h.key ? 1 : 0);
      std::fwrite(r.rgba.data(), 1, r.rgba.size(), fe);
    }
    std::printf("message %zu: %zu bytes, status %u\n", i, m.size(), r.status);
  }
  return std::fclose(fs) == 0 && std::fclose(fe) == 0 ? 0 : 1;
}
