// SPDX-License-Identifier: LGPL-2.1-or-later
// The per-block error model: the predicted deviation sigma_r of a block's
// frequencies from the unquantized level-7 reference, from the two measured
// deviations sigma_l (level l vs l-1) and sigma_{l-1} (l-1 vs l-2).
//
// Level-ahead fits.  For a block measured at level l the model predicts its
// sigma_r not only as it is and after one more level (the paper's sigma_r and
// sigma_r->, sec. 4) but at every level m = l..7 it could be refined to, each
// unquantized and quantized at the 16 alphas of alpha_grid.h.  All are cubics
// (cubic_ridge.h) of the same normalized inputs, fitted on the same training
// blocks, so for a block they cost one set of monomials and 10 multiply-adds
// per fit.  Interrupt control needs the far levels: at large frame sizes the
// image-space levels 1..5 improve a block little (mean sigma_r 0.120, 0.115,
// 0.106, 0.097, 0.095 at 1024x600) and the ray-step levels 6 and 7 a lot
// (0.040, 0), so a rule that looks one level ahead sees a plateau and stops
// long before the frame is good (docs/design/control.md, section 6).
//
// Guarantees (tests/unit/control/test_error_model.cpp):
//  * Monotone in the level.  At a fixed alpha the prediction for level m is the
//    minimum of the fits for levels l..m, so it never rises with m: refining a
//    block never predicts a larger error.  (Independently fitted cubics can
//    cross near the edges of the training data; the true mean falls at every
//    level, docs/results/error-model-fit.md.)  The same holds for the RMS-scaled frame
//    terms (the minimum is taken after scaling).
//  * Finite and >= 0 for every input.  The level is clamped to 0..7 and the
//    target to level..7, alpha to [0.02, 10]; a NaN input counts as the low end
//    of its training range (no measured change: the prediction of an empty
//    block), +-infinity as the ends of the range.  Each fit's value is clamped to >= 0.
//  * Outside the training box.  Below it inputs are clamped to its low end.
//    Above it (a block with more contrast than any training block), the inputs
//    are scaled back onto the box along the ray through the origin, x' = x / s,
//    y' = y / s with s = max(x / x_hi, y / y_hi), and the prediction scaled up:
//      sigma_r(x, y) = s sigma_r(x', y'),
//      sigma_r(x, y; alpha) = s sigma_r(x', y'; alpha / s).
//    Both are exact for a block whose frequencies are s times those of a
//    training block under the paper's quantizer (every sigma is a norm of
//    frequency differences, and alpha round(sF / alpha) - sF = s ((alpha/s)
//    round(F / (alpha/s)) - F)); the codec's integer steps
//    (block_deviation.h) make the quantized one approximate.  Such blocks
//    come of a brighter transfer function or a higher-contrast volume.
//    s is capped at 1e6 so predictions stay finite.
//
// The controller uses the level-7 fits only for blocks not yet at level 7:
// a block at level 7 counts its measured quantization error instead
// (frame_error.h, the measured floor).
//
// RMS factors.  A fit of the conditional mean E[sigma | inputs] loses the
// spread the inputs cannot explain, so the root mean square of the predictions
// over a frame underestimates the frame's true RMS error (by 2-27 %, most at
// small alpha and at the poorly predicted levels 0 and 5).  The controller
// compares frames at different levels and alphas by that RMS, so it must be
// unbiased across them: with the spread taken as proportional to the
// prediction, E[sigma^2 | inputs] = f^2 pred^2 with, per level, target level
// and grid alpha, over the fit's training samples,
//   f(l, m, alpha_k) = sqrt(mean(sigma_true^2) / mean(sigma_pred^2))
// (1 where the predictions are all 0), clamped to [1/4, 4]; the controller uses
// E = sqrt(mean_b frame_term_b^2), frame_term = f pred.  Between grid alphas f
// is interpolated like the fits.
//
// Per frame size.  The fits are shared by all frame sizes, but how the frame
// error is calibrated is not: at 1920x1080 the RMS of the predictions of
// levels 3..5 falls short of the truth by a factor 1.4-1.8, at 256x150 it
// exceeds it (0.55-0.85 at levels 4, 5), since the image-space levels resolve
// more of a small frame's error (docs/results/error-model-fit.md, per-size table).  So
// the model carries RMS factors per calibrated frame size as well, and
// for_frame(pixels) makes the model of a frame size: its factors interpolated
// linearly in log(pixels) between the two nearest calibrated sizes (the
// nearest one outside their range).  The fits, and so every guarantee above,
// are unchanged by it.
//
// The model file (save/load) is binary, little endian, format version 3:
//   char[8]  magic "BALERRMD"
//   u32      version (3), levels (8), alphas (16), terms (10)
//   f64[16]  the alpha grid (must equal alpha_grid())
//   per level l: u64 training samples; f64 x_lo, x_hi, y_lo, y_hi;
//                per target level m = l..7: f64[10] unquantized fit,
//                f64[10] x 16 quantized fits, f64[16] RMS factors
//   u32      calibrated frame sizes K (0..16); per size: f64 pixels
//            (increasing), then per level l and target m = l..7 f64[16] RMS factors
//   u64      FNV-1a 64 hash of every byte before it
// (Versions 1 and 2 looked one level ahead only; they are rejected: retrain
// with tools/train-model.)  Loading rejects, with a ModelFileError naming the
// problem, a wrong magic, another version, other counts, a size that is not
// exactly right (truncated or trailing data), a hash mismatch, another alpha
// grid, non-finite numbers, fit coefficients above kMaxCoefficient in magnitude,
// inverted ranges and RMS factors out of range.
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
  // Indexed by the target level m; entries m < the model's level are unused.
  std::array<CubicFit, kNumLevels> ahead;                            // sigma_r at m
  std::array<std::array<CubicFit, kNumAlphas>, kNumLevels> q_ahead;  // quantized at alpha_k
  std::array<std::array<double, kNumAlphas>, kNumLevels> rms;        // RMS factors (1: none)
  LevelModel() {
    for (auto &r : rms) r.fill(1.0);
  }
};

// RMS factors measured on frames of one size.
struct SizeCalibration {
  double pixels = 0.0;
  // [level][target][alpha]; entries with target < level unused.
  std::array<std::array<std::array<double, kNumAlphas>, kNumLevels>, kNumLevels> rms{};
};

// One block's inputs, prepared once for all its predictions.
struct BlockFeatures {
  int level = 0;
  double scale = 1.0;  // s > 1 above the training box (header comment)
  double terms[kCubicTerms] = {};
};

class ErrorModel {
 public:
  static constexpr uint32_t kFileVersion = 3;
  static constexpr double kMinRmsFactor = 0.25, kMaxRmsFactor = 4.0;
  static constexpr double kMaxScale = 1e6;
  // The fits predict sigmas of 8-bit pixel frequencies (a few thousand at
  // most; the shipped model's coefficients stay below 5).  A file with larger
  // coefficients is corrupt, and the bound keeps every prediction finite:
  // kMaxScale * kMaxRmsFactor * kCubicTerms * kMaxCoefficient = 4e16
  // (fuzz_error_model found a file whose prediction overflowed to infinity).
  static constexpr double kMaxCoefficient = 1e9;

  // A model that predicts 0 everywhere.
  ErrorModel() = default;

  // An untrained stand-in for use before a trained model exists: sigma_r =
  // sigma_l, halving with every further level (0 at level 7), quantization
  // adds 0.25 alpha / sqrt(12) (a uniform quantizer's error on a quarter of
  // the 64 frequencies).
  static ErrorModel heuristic();

  BlockFeatures features(int level, double sigma_l, double sigma_lm1) const;
  // sigma_r after refining the block to `target` (clamped to level..7).
  double predict(const BlockFeatures &f, int target) const;
  // The same quantized with alpha.
  double predict_quantized(const BlockFeatures &f, int target, double alpha) const;
  // The block's term of the frame error E: the quantized prediction scaled by
  // the RMS factor of its fit.
  double frame_term(const BlockFeatures &f, int target, double alpha) const;
  double frame_term(const BlockFeatures &f, int target, const AlphaPoint &alpha) const;  // the same, bit for bit

  // The paper's four predictions (current and next level) for one block.
  double sigma_r(int level, double sigma_l, double sigma_lm1) const;
  double sigma_r_next(int level, double sigma_l, double sigma_lm1) const;
  double sigma_r_quantized(int level, double sigma_l, double sigma_lm1, double alpha) const;
  double sigma_r_next_quantized(int level, double sigma_l, double sigma_lm1, double alpha) const;
  // The RMS factor f(level, target, alpha).
  double rms_factor(int level, int target, double alpha) const;

  // The model for frames of `pixels` pixels (header comment); itself when no
  // size is calibrated or pixels is not a positive number.
  ErrorModel for_frame(double pixels) const;
  const std::vector<SizeCalibration> &sizes() const { return sizes_; }
  // Throws std::invalid_argument unless the pixels increase, are positive and
  // finite, there are at most kMaxSizes, and every factor is in range.
  void set_sizes(std::vector<SizeCalibration> sizes);
  static constexpr size_t kMaxSizes = 16;

  LevelModel &level(int l) { return levels_.at(l); }
  const LevelModel &level(int l) const { return levels_.at(l); }

  std::vector<uint8_t> serialize() const;
  static ErrorModel deserialize(const uint8_t *data, size_t size);
  void save(const std::string &path) const;         // throws ModelFileError on I/O errors
  static ErrorModel load(const std::string &path);  // throws ModelFileError
  static size_t file_bytes(size_t sizes = 0);

 private:
  std::array<LevelModel, kNumLevels> levels_{};
  std::vector<SizeCalibration> sizes_;
};

}  // namespace balance
