// Writes the fuzzer's seed corpus: valid key frames and key+delta pairs at a few
// sizes, levels and alphas (in fuzz_decoder's input format).
//   usage: make_corpus DIR
#include <cstdio>
#include <string>
#include <vector>

#include "codec/block_levels.h"
#include "codec/encoder.h"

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
      std::vector<uint8_t> levels(enc.block_count());
      for (size_t b = 0; b < levels.size(); ++b) levels[b] = static_cast<uint8_t>((b + n) % balance::kNumLevels);
      std::vector<uint8_t> key, delta;
      enc.encode(pattern(w, h, 0).data(), static_cast<size_t>(w) * 4, levels.data(), alpha, true, key);
      enc.encode(pattern(w, h, 3).data(), static_cast<size_t>(w) * 4, levels.data(), alpha, false, delta);
      write(dir + "/key-" + std::to_string(n), key);
      std::vector<uint8_t> pair = {static_cast<uint8_t>(key.size()), static_cast<uint8_t>(key.size() >> 8)};
      pair.insert(pair.end(), key.begin(), key.end());
      pair.insert(pair.end(), delta.begin(), delta.end());
      write(dir + "/pair-" + std::to_string(n), pair);
      ++n;
    }
  return 0;
}
