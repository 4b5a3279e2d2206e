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
// RMS factors.  A fit of the conditional mean E[sigma | inputs] loses the
// spread the inputs cannot explain, so the root mean square of the
// predictions over a frame underestimates the frame's true RMS error (by
// 2-27 % on the shipped model's training data, most at small alpha and at the
// poorly predicted levels 0 and 5: train-model's last table).  The controller
// compares frames at different levels and alphas by that RMS (E_now, E_next),
// so it must be unbiased across them: E[sigma^2 | inputs] =
// E[sigma | inputs]^2 + Var(sigma | inputs), and with the spread taken as
// proportional to the prediction (the fit plots' residuals grow with sigma;
// a block predicted exactly 0, e.g. empty space, stays 0) that is
// f^2 pred^2 with, per level and grid alpha, over the fit's training samples,
//   f(l, alpha_k) = sqrt(mean(sigma_true^2) / mean(sigma_pred^2))
// (1 where the predictions are all 0), clamped to [1/4, 4]; the controller
// uses E = sqrt(mean_b (f(l_b, alpha) pred_b)^2).  Between grid alphas f is
// interpolated like the fits.
//
// The model file (save/load) is binary, little endian, format version 2:
//   char[8]  magic "BALERRMD"
//   u32      version (2), levels (8), alphas (16), terms (10)
//   f64[16]  the alpha grid (must equal alpha_grid())
//   per level: u64 training samples; f64 x_lo, x_hi, y_lo, y_hi;
//              f64[10] x 34: current, next, q_current[0..15], q_next[0..15];
//              f64[16] q_current RMS factors, f64[16] q_next RMS factors
//   u64      FNV-1a 64 hash of every byte before it
// (Version 1 had no RMS factors; it is rejected: retrain with tools/train-model.)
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
  std::array<double, kNumAlphas> q_current_rms{}, q_next_rms{};  // RMS factors, above (1: none)
  LevelModel() { q_current_rms.fill(1.0), q_next_rms.fill(1.0); }
};

class ErrorModel {
 public:
  static constexpr uint32_t kFileVersion = 2;
  static constexpr double kMinRmsFactor = 0.25, kMaxRmsFactor = 4.0;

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
  // The RMS factor f(level, alpha) of the quantized current / next fit.
  double rms_factor(int level, double alpha, bool next) const;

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
