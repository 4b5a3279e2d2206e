// SPDX-License-Identifier: LGPL-2.1-or-later
// Training data for the error model, and the fit.
//
// The training program renders representative frames fully to level 7 and,
// for every block and every level l = 0..7 it passed through, adds one
// BlockSample (block_deviation.h defines each sigma).  fit() then solves,
// per level, one ridge regression (cubic_ridge.h) per target, all sharing
// the level's pseudo-Vandermonde matrix: for every level m = l..7 the block
// will reach, sigma_r at m unquantized and quantized at each of the 16 alphas
// of alpha_grid.h (error_model.h, level-ahead fits).
//
// Conventions the trainer follows: at l = 0 sigma_l is the deviation of
// level 0 from an all-zero block and sigma_{l-1} = 0; at l = 1 sigma_{l-1}
// is level 0's sigma_l.  sigma_r at level 7 is 0 (quantized: the pure
// quantization error).  Targets for m < l are not used.
//
// Memory: a sample is 552 bytes.  With max_per_level > 0 the set keeps a
// uniform random subset of that many samples per level (reservoir sampling,
// Vitter's algorithm R, with a fixed seed so fits are reproducible).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <random>
#include <vector>

#include "control/error_model.h"

namespace balance {

struct BlockSample {
  int level = 0;
  float sigma_l = 0, sigma_lm1 = 0;
  // sigma_r of the block once at level m (vs the unquantized level-7 reference),
  // unquantized and quantized at alpha_k; m >= level.
  std::array<float, kNumLevels> sigma_r_at{};
  std::array<std::array<float, kNumAlphas>, kNumLevels> sigma_r_q_at{};

  float sigma_r() const { return sigma_r_at[level]; }
  float sigma_r_next() const { return sigma_r_at[level < kMaxLevel ? level + 1 : kMaxLevel]; }
};

// The 8 samples of one block from its weighted frequencies at every level
// (freqs[l] points at 64 floats, 0 beyond level l's count), following the
// conventions above; quantized targets use quantized_block_deviation()
// (round half away from zero).  A trainer whose codec quantizes otherwise
// fills the quantized targets itself.  Throws std::invalid_argument for a
// null pointer.
std::array<BlockSample, kNumLevels> block_samples(const std::array<const float *, kNumLevels> &freqs);

// Fit quality of one target at one level, on the training samples.
struct TargetStats {
  double r2 = 1.0;        // 1 - SS_res / SS_tot (1 when the target is constant and met)
  double rmse = 0.0;      // root mean square residual
  double mean_abs = 0.0;  // mean |residual|
  double p90_abs = 0.0;   // 90th percentile of |residual|
  double target_mean = 0.0;
};

struct LevelFitStats {
  size_t samples = 0;
  double condition = 1.0;  // of G + lambda P (cubic_ridge.h)
  double lambda = 0.0;
  // Per target level m (entries below the level unused), unquantized and
  // quantized; `current` and `next` are m = level and level + 1.
  std::array<TargetStats, kNumLevels> ahead;
  std::array<std::array<TargetStats, kNumAlphas>, kNumLevels> q_ahead;
  TargetStats current, next;
  std::array<TargetStats, kNumAlphas> q_current, q_next;
};

struct FitOptions {
  double lambda_rel = 1e-6;  // ridge penalty relative to trace(G) / 10
};

struct FitResult {
  ErrorModel model;
  std::array<LevelFitStats, kNumLevels> stats;
};

// RMS factors of `model`'s fits measured on the samples of one frame size
// (error_model.h, per frame size): per level, target level and grid alpha,
// sqrt(sum true^2 / sum predicted^2) over the samples of that level, clamped
// like the pooled factors; 1 where a level has no samples or predictions.
class TrainingSet;
SizeCalibration calibrate_size(const ErrorModel &model, double pixels, const TrainingSet &samples);

// The quantization floor, predicted against measured.  For a block measured
// at level l and a grid alpha alpha_k, the controller's term of the block
// once fully refined is p = model.frame_term(features_l, 7, alpha_k) (RMS
// factor x the quantized level-7 prediction), and what it really sends at
// level 7 is its quantization error y = sigma(s round(F_7 / s), F_7) with
// the codec's steps s (block_deviation.h)
// (sigma_r_q_at[7][k]).  Over the samples, per level and alpha,
//
//   ratio(l, k) = sqrt( sum p^2 / sum y^2 ),
//
// the frame error E at the floor predicted over measured (1 = unbiased; E is
// a root mean square, so sums of squares are what it sees).  Pass the model
// of the samples' frame size (ErrorModel::for_frame).  Conditioning: sums of
// non-negative squares in double (no cancellation); the ratio is NaN where
// nothing was measured (no samples at the level, or every y = 0: blocks that
// quantize exactly, such as an empty one), never a division by zero.  At
// l = 7 the controller counts the measured value itself where the encoder has
// it (frame_error.h); that row is the model's prediction for a view without
// the measured floor.
struct FloorSums {
  double predicted2 = 0.0, measured2 = 0.0;
  size_t blocks = 0;
  double ratio() const;  // sqrt(predicted2 / measured2); NaN for measured2 = 0
};
using FloorCalibration = std::array<std::array<FloorSums, kNumAlphas>, kNumLevels>;  // [level][alpha]
// Adds the samples (any levels; invalid levels are skipped) to `sums`.
void add_floor_sums(const ErrorModel &sized, const std::vector<BlockSample> &samples, FloorCalibration &sums);

class TrainingSet {
 public:
  explicit TrainingSet(size_t max_per_level = 0, uint64_t seed = 0x5eed);

  // Throws std::invalid_argument for a level outside 0..7 or any sigma that
  // is negative or not finite.
  void add(const BlockSample &sample);

  size_t size(int level) const;     // samples kept at a level
  size_t offered(int level) const;  // samples ever added at a level
  const std::vector<BlockSample> &samples(int level) const;

  // Throws std::runtime_error if a level has no samples.  Predictions of
  // the fitted model are clamped as ErrorModel documents; the stats are of
  // those clamped predictions.
  FitResult fit(const FitOptions &options = {}) const;

 private:
  size_t max_per_level_;
  std::mt19937_64 rng_;
  std::array<std::vector<BlockSample>, kNumLevels> samples_;
  std::array<size_t, kNumLevels> offered_{};
};

}  // namespace balance
