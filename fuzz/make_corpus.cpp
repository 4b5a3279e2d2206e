// SPDX-License-Identifier: LGPL-2.1-or-later
// Writes the fuzzer's seed corpus: valid key frames and key+delta pairs at a few
// sizes, levels, alphas and slicings, and pairs whose delta has its first slice
// marked missing, and key+lossless pairs (the whole residual in one frame, one
// block row of it, one with its first slice missing), in fuzz_decoder's input
// format.
//   usage: make_corpus DIR
#include <cstdio>
#include <string>
#include <vector>

#include "codec/block_levels.h"
#include "codec/encoder.h"
#include "codec/frame_header.h"

namespace {
std::vector<uint8_t> pattern(int w, int h, int phase) {
  std::vector<uint8_t> img(static_cast<size_t>(w) * h * 4);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      uint8_t *p = &img[(static_cast<size_t>(y) * w + x) * 4];
      p[0] = static_cast<uint8_t>(x * 7 + phase);
      p[1] = static_cast<uint8_t>(y * 5 + x * x / 3);
      p[2] = static_cast<uint8_t>((x ^ y) * 3);
      p[3] = 255;
    }
  return img;
}

// The frame with its first slice marked missing (as rtpbalancedepay writes it).
std::vector<uint8_t> drop_first_slice(const std::vector<uint8_t> &frame) {
  balance::FrameHeader h = balance::parse_header(frame.data(), frame.size());
  std::vector<uint8_t> out(frame.begin(), frame.begin() + static_cast<long>(h.header_size()));
  out.insert(out.end(), frame.begin() + static_cast<long>(h.header_size() + h.slices[0].packed_size), frame.end());
  h.slices[0].raw_size = h.slices[0].packed_size = 0;
  balance::write_header(h, out.data());
  return out;
}

std::vector<uint8_t> pair_of(const std::vector<uint8_t> &a, const std::vector<uint8_t> &b) {
  std::vector<uint8_t> pair = {static_cast<uint8_t>(a.size()), static_cast<uint8_t>(a.size() >> 8)};
  pair.insert(pair.end(), a.begin(), a.end());
  pair.insert(pair.end(), b.begin(), b.end());
  return pair;
}

void write(const std::string &path, const std::vector<uint8_t> &bytes) {
  if (FILE *f = std::fopen(path.c_str(), "wb")) {
    std::fwrite(bytes.data(), 1, bytes.size(), f);
    std::fclose(f);
  }
}
}  // namespace

int main(int argc, char **argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s DIR\n", argv[0]);
    return 2;
  }
  const std::string dir = argv[1];
  int n = 0;
  for (auto [w, h] : {std::pair{8, 8}, {17, 9}, {32, 24}})
    for (float alpha : {0.02f, 1.0f, 10.0f}) {
      balance::Encoder enc(w, h);
      enc.set_slice_rows(n % 2);  // one row per slice, or chosen by size
      std::vector<uint8_t> levels(enc.block_count());
      for (size_t b = 0; b < levels.size(); ++b) levels[b] = static_cast<uint8_t>((b + n) % balance::kNumLevels);
      std::vector<uint8_t> key, delta;
      enc.encode(pattern(w, h, 0).data(), static_cast<size_t>(w) * 4, levels.data(), alpha, true, key);
      enc.encode(pattern(w, h, 3).data(), static_cast<size_t>(w) * 4, levels.data(), alpha, false, delta);
      write(dir + "/key-" + std::to_string(n), key);
      write(dir + "/pair-" + std::to_string(n), pair_of(key, delta));
      write(dir + "/partial-" + std::to_string(n), pair_of(key, drop_first_slice(delta)));
      // Lossless frames on the key frame: towards another image, all at once
      // (exact) and one block row at a time.
      balance::Encoder still(w, h);
      std::vector<uint8_t> base, lossless;
      still.encode(pattern(w, h, 0).data(), static_cast<size_t>(w) * 4, levels.data(), alpha, true, base);
      const std::vector<uint8_t> target = pattern(w, h, 5);
      still.emit_lossless(target.data(), static_cast<size_t>(w) * 4, n % 2 ? 1u : 1u << 20, lossless);
      write(dir + "/lossless-" + std::to_string(n), pair_of(base, lossless));
      write(dir + "/lossless-partial-" + std::to_string(n), pair_of(base, drop_first_slice(lossless)));
      ++n;
    }
  return 0;
}
