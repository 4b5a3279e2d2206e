// SPDX-License-Identifier: LGPL-2.1-or-later
// libFuzzer target for the error-model file (control/error_model.h,
// ErrorModel::deserialize).  Each input is read with its last 8 bytes replaced
// by the FNV-1a hash of the rest, so that mutations reach the checks behind the
// checksum (the mismatch itself is tests/unit/control/test_error_model.cpp's;
// reading each input as it is too cost a third of the runs' time and found
// nothing more).  A ModelFileError is the right answer for bad
// bytes.  A model that loads must save to the same bytes (but for the alpha
// grid, which loading accepts within 1e-9, and the hash), and keep the header's
// guarantees: every prediction finite and >= 0, and none rising with the target
// level, for any input, NaN and infinities included, at every calibrated size.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <vector>

#include "control/error_model.h"

namespace {
[[noreturn]] void finding(const char *what) {
  std::fprintf(stderr, "fuzz_error_model: %s\n", what);
  std::abort();
}

// The file's hash (error_model.h).  Not instrumented for coverage, nor inlined
// into code that is: its loop over every byte has no branch worth finding and
// cost a fifth of each run.
__attribute__((noinline, no_sanitize("coverage"))) uint64_t fnv1a(const uint8_t *p, size_t n) {
  uint64_t h = 1469598103934665603ull;
  for (size_t i = 0; i < n; ++i) {
    h ^= p[i];
    h *= 1099511628211ull;
  }
  return h;
}

constexpr size_t kGridAt = 24, kGridBytes = 8 * balance::kNumAlphas;

void check_value(double v, int level, double x, double y, int target) {
  if (std::isfinite(v) && v >= 0.0) return;
  std::fprintf(stderr, "fuzz_error_model: level %d, sigmas %g %g, target %d: %g\n", level, x, y, target, v);
  finding("prediction not finite and >= 0");
}

void check_predictions(const balance::ErrorModel &m) {
  const double inf = std::numeric_limits<double>::infinity(), nan = std::nan("");
  // Inside, below and far above the training box, and the non-finite inputs.
  const double inputs[] = {0.0, 37.5, 1e9, -inf, nan};
  const double alphas[] = {0.02, 0.7, 1e3, nan};
  for (int l = 0; l < balance::kNumLevels; ++l)
    for (double x : inputs)
      for (double y : {0.0, 1e9, inf}) {
        const balance::BlockFeatures f = m.features(l, x, y);
        double last = inf;
        for (int t = l; t <= balance::kMaxLevel; ++t) {
          const double p = m.predict(f, t);
          check_value(p, l, x, y, t);
          if (p > last) finding("prediction rises with the target level");
          last = p;
        }
        for (double a : alphas) {
          double last_q = inf, last_e = inf;
          for (int t = l; t <= balance::kMaxLevel; ++t) {
            const double q = m.predict_quantized(f, t, a), e = m.frame_term(f, t, a);
            check_value(q, l, x, y, t);
            check_value(e, l, x, y, t);
            if (q > last_q || e > last_e) finding("quantized prediction rises with the target level");
            last_q = q;
            last_e = e;
          }
        }
      }
}

void check_model(const balance::ErrorModel &m, const uint8_t *data, size_t size) {
  const std::vector<uint8_t> saved = m.serialize();
  if (saved.size() != size || std::memcmp(saved.data(), data, kGridAt) != 0 ||
      std::memcmp(saved.data() + kGridAt + kGridBytes, data + kGridAt + kGridBytes, size - kGridAt - kGridBytes - 8) !=
          0)
    finding("a loaded model does not save to the bytes it was loaded from");
  check_predictions(m);
  // Between and beyond the calibrated sizes (the factors there are interpolated).
  if (!m.sizes().empty()) {
    check_predictions(m.for_frame(std::sqrt(m.sizes().front().pixels * m.sizes().back().pixels)));
    check_predictions(m.for_frame(m.sizes().back().pixels * 4.0));
  }
}

void load(const uint8_t *data, size_t size) {
  try {
    const balance::ErrorModel m = balance::ErrorModel::deserialize(data, size);
    check_model(m, data, size);
  } catch (const balance::ModelFileError &) {
    // rejected as it should be
  }
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  if (size < 16) {
    load(data, size);
    return 0;
  }
  std::vector<uint8_t> fixed(data, data + size);
  const uint64_t h = fnv1a(fixed.data(), size - 8);
  for (int i = 0; i < 8; ++i) fixed[size - 8 + i] = static_cast<uint8_t>(h >> (8 * i));
  load(fixed.data(), size);
  return 0;
}
