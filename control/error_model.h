// The per-block error model: predicted deviation sigma_r of a block's
// frequencies from the unquantized level-7 reference, from the two measured
// deviations sigma_l (level l vs l-1) and sigma_{l-1} (l-1 vs l-2).
//
// For each level l = 0..7 the model holds, all as cubics of cubic_ridge.h
// over the same normalized inputs:
//   current        sigma_r   of the block as it is (unquantized)
//   next           sigma_r-> of the block after advancing to l+1 (unquantized)
//   q_current[k]   sigma_r   when quantized with alpha_k (alpha_grid.h)
//   q_next[k]      sigma_r-> when quantized with alpha_k
// The paper fits current/next for sampling control and 16 quantized fits for
// interrupt control; the quantized next-level fits are what interrupt control
// needs to predict the frame after the next iteration at its larger alpha->.
// At level 7 "next" is the block itself (there is no level 8).
//
// Robustness contract: every prediction is finite and >= 0 for every input.
// Inputs are clamped per level and per variable to the range seen in
// training (NaN counts as the low end), the level to 0..7, alpha to
// [0.02, 10]; the polynomial value is clamped to >= 0.  Between alpha grid
// points the prediction is interpolated linearly in alpha (paper, sec. 4).
//
// The model file (save/load) is binary, little endian, format version 1:
//   char[8]  magic "BALERRMD"
//   u32      version (1), levels (8), alphas (16), terms (10)
//   f64[16]  the alpha grid (must equal alpha_grid())
//   per level: u64 training samples; f64 x_lo, x_hi, y_lo, y_hi;
//              f64[10] x 34: current, next, q_current[0..15], q_next[0..15]
//   u64      FNV-1a 64 hash of every byte before it
// Loading rejects, with a ModelFileError naming the problem, a wrong magic,
// another version, other counts, a size that is not exactly right (truncated
// or trailing data), a hash mismatch, another alpha grid, non-finite numbers
// and inverted ranges.
#pragma once

#include <array>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "codec/block_levels.h"
#include "control/alpha_grid.h"
#include "control/cubic_ridge.h"

namespace balance {

class ModelFileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct LevelModel {
  AxisRange x, y;        // training ranges of sigma_l and sigma_{l-1}
  uint64_t samples = 0;  // training samples the fits came from
  CubicFit current, next;
  std::array<CubicFit, kNumAlphas> q_current, q_next;
};

class ErrorModel {
 public:
  static constexpr uint32_t kFileVersion = 1;

  // A model that predicts 0 everywhere.
  ErrorModel() = default;

  // An untrained stand-in for use before a trained model exists: sigma_r =
  // sigma_l (geometric decay with ratio 1/2 per level), sigma_r-> =
  // sigma_r / 2 (0 at level 7), quantization adds 0.25 alpha / sqrt(12) (a
  // uniform quantizer's error on a quarter of the 64 frequencies).
  static ErrorModel heuristic();

  double sigma_r(int level, double sigma_l, double sigma_lm1) const;
  double sigma_r_next(int level, double sigma_l, double sigma_lm1) const;
  double sigma_r_quantized(int level, double sigma_l, double sigma_lm1, double alpha) const;
  double sigma_r_next_quantized(int level, double sigma_l, double sigma_lm1, double alpha) const;

  LevelModel& level(int l) { return levels_.at(l); }
  const LevelModel& level(int l) const { return levels_.at(l); }

  std::vector<uint8_t> serialize() const;
  static ErrorModel deserialize(const uint8_t* data, size_t size);
  void save(const std::string& path) const;         // throws ModelFileError on I/O errors
  static ErrorModel load(const std::string& path);  // throws ModelFileError

 private:
  std::array<LevelModel, kNumLevels> levels_{};
};

}  // namespace balance
