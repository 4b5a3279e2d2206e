// SPDX-License-Identifier: LGPL-2.1-or-later
// Accumulation and per-level ridge fits; see training_set.h and cubic_ridge.h.
#include "control/training_set.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <stdexcept>
#include <string>

#include "control/block_deviation.h"
#include "control/quantile.h"

namespace balance {

namespace {

bool valid_sigma(float v) { return std::isfinite(v) && v >= 0.0f; }

// Targets of a sample at level l in fit order: per target level m = l..7 the
// unquantized sigma_r, then the 16 quantized ones.
constexpr int kTargetsPerLevel = 1 + kNumAlphas;
int targets_at(int l) { return (kNumLevels - l) * kTargetsPerLevel; }
int target_level(int l, int t) { return l + t / kTargetsPerLevel; }
int target_alpha(int t) { return t % kTargetsPerLevel - 1; }  // -1: unquantized

float target(const BlockSample &s, int t) {
  const int m = target_level(s.level, t), k = target_alpha(t);
  return k < 0 ? s.sigma_r_at[m] : s.sigma_r_q_at[m][k];
}

CubicFit &fit_of(LevelModel &m, int l, int t) {
  const int lv = target_level(l, t), k = target_alpha(t);
  return k < 0 ? m.ahead[lv] : m.q_ahead[lv][k];
}

// The model's prediction for target t of a training sample (monotone chain included).
double predicted(const ErrorModel &model, const BlockFeatures &f, int t) {
  const int m = target_level(f.level, t), k = target_alpha(t);
  return k < 0 ? model.predict(f, m) : model.predict_quantized(f, m, alpha_grid()[k]);
}

TargetStats target_stats(const std::vector<BlockSample> &samples, int t, const std::vector<double> &pred) {
  TargetStats st;
  const size_t n = samples.size();
  double mean = 0.0;
  for (const auto &s : samples) mean += target(s, t);
  mean /= n;
  std::vector<double> abs_res(n);
  double ss_res = 0.0, ss_tot = 0.0, sum_abs = 0.0;
  for (size_t i = 0; i < n; ++i) {
    const double r = target(samples[i], t) - pred[i];
    ss_res += r * r;
    const double d = target(samples[i], t) - mean;
    ss_tot += d * d;
    abs_res[i] = std::fabs(r);
    sum_abs += abs_res[i];
  }
  st.target_mean = mean;
  st.rmse = std::sqrt(ss_res / n);
  st.mean_abs = sum_abs / n;
  st.p90_abs = order_statistic_in_place(abs_res.data(), n, upper_quantile_rank(0.9, n));
  // A constant target has no variance to explain: it is either met (R^2 = 1)
  // or not (0).
  const double tiny = 1e-12 * (1.0 + mean * mean) * n;
  st.r2 = ss_tot > tiny ? 1.0 - ss_res / ss_tot : (ss_res <= tiny ? 1.0 : 0.0);
  return st;
}

}  // namespace

std::array<BlockSample, kNumLevels> block_samples(const std::array<const float *, kNumLevels> &freqs) {
  for (const float *f : freqs)
    if (!f) throw std::invalid_argument("block_samples: null frequency array");
  const float zero[kBlockPixels] = {};
  const auto &grid = alpha_grid();
  // The targets of level m are the same for every sample of the block.
  std::array<float, kNumLevels> at{};
  std::array<std::array<float, kNumAlphas>, kNumLevels> q_at{};
  for (int m = 0; m < kNumLevels; ++m) {
    at[m] = static_cast<float>(block_deviation(freqs[m], freqs[kMaxLevel]));
    for (int k = 0; k < kNumAlphas; ++k)
      q_at[m][k] = static_cast<float>(quantized_block_deviation(freqs[m], freqs[kMaxLevel], grid[k]));
  }
  std::array<BlockSample, kNumLevels> out{};
  for (int l = 0; l < kNumLevels; ++l) {
    BlockSample &s = out[l];
    s.level = l;
    s.sigma_l = static_cast<float>(block_deviation(freqs[l], l > 0 ? freqs[l - 1] : zero));
    s.sigma_lm1 = l == 0 ? 0.0f : out[l - 1].sigma_l;
    s.sigma_r_at = at;
    s.sigma_r_q_at = q_at;
  }
  return out;
}

TrainingSet::TrainingSet(size_t max_per_level, uint64_t seed) : max_per_level_(max_per_level), rng_(seed) {}

void TrainingSet::add(const BlockSample &s) {
  if (s.level < 0 || s.level > kMaxLevel)
    throw std::invalid_argument("TrainingSet: level " + std::to_string(s.level) + " outside 0..7");
  bool ok = valid_sigma(s.sigma_l) && valid_sigma(s.sigma_lm1);
  for (int m = s.level; m < kNumLevels; ++m) {
    ok = ok && valid_sigma(s.sigma_r_at[m]);
    for (int k = 0; k < kNumAlphas; ++k) ok = ok && valid_sigma(s.sigma_r_q_at[m][k]);
  }
  if (!ok) throw std::invalid_argument("TrainingSet: sigma values must be finite and >= 0");

  auto &v = samples_[s.level];
  const size_t seen = offered_[s.level]++;
  if (max_per_level_ == 0 || v.size() < max_per_level_) {
    v.push_back(s);
    return;
  }
  // Algorithm R: keep the new sample with probability max / (seen + 1).
  std::uniform_int_distribution<size_t> pick(0, seen);
  const size_t j = pick(rng_);
  if (j < max_per_level_) v[j] = s;
}

size_t TrainingSet::size(int level) const { return samples_.at(level).size(); }
size_t TrainingSet::offered(int level) const { return offered_.at(level); }
const std::vector<BlockSample> &TrainingSet::samples(int level) const { return samples_.at(level); }

FitResult TrainingSet::fit(const FitOptions &options) const {
  FitResult result;
  for (int l = 0; l < kNumLevels; ++l) {
    const auto &samples = samples_[l];
    if (samples.empty()) throw std::runtime_error("TrainingSet::fit: no samples at level " + std::to_string(l));
    LevelModel &m = result.model.level(l);
    m.samples = offered_[l];
    m.x = {samples[0].sigma_l, samples[0].sigma_l};
    m.y = {samples[0].sigma_lm1, samples[0].sigma_lm1};
    for (const auto &s : samples) {
      m.x.lo = std::min<double>(m.x.lo, s.sigma_l);
      m.x.hi = std::max<double>(m.x.hi, s.sigma_l);
      m.y.lo = std::min<double>(m.y.lo, s.sigma_lm1);
      m.y.hi = std::max<double>(m.y.hi, s.sigma_lm1);
    }
    // One Gram matrix per level, one right-hand side per target.
    const int nt = targets_at(l);
    Gram gram = Gram::Zero();
    Eigen::Matrix<double, kCubicTerms, Eigen::Dynamic> rhs =
        Eigen::Matrix<double, kCubicTerms, Eigen::Dynamic>::Zero(kCubicTerms, nt);
    for (const auto &s : samples) {
      double t[kCubicTerms];
      cubic_terms(m.x.normalize(s.sigma_l), m.y.normalize(s.sigma_lm1), t);
      Eigen::Map<const GramRhs> row(t);
      gram.noalias() += row * row.transpose();
      for (int k = 0; k < nt; ++k) rhs.col(k) += row * static_cast<double>(target(s, k));
    }
    LevelFitStats &st = result.stats[l];
    st.samples = samples.size();
    for (int k = 0; k < nt; ++k) {
      const RidgeSolution sol = ridge_solve(gram, rhs.col(k), options.lambda_rel);
      fit_of(m, l, k).coef = sol.coef;
      st.condition = std::max(st.condition, sol.condition);
      st.lambda = std::max(st.lambda, sol.lambda);
    }
    std::vector<BlockFeatures> features(samples.size());
    for (size_t i = 0; i < samples.size(); ++i)
      features[i] = result.model.features(l, samples[i].sigma_l, samples[i].sigma_lm1);
    // RMS factors of the quantized fits (error_model.h), from each fit's own
    // predictions (the monotone chain takes its minimum after scaling).
    std::vector<double> pred(samples.size());
    for (int t = l; t < kNumLevels; ++t)
      for (int k = 0; k < kNumAlphas; ++k) {
        double t2 = 0, p2 = 0;
        for (size_t i = 0; i < samples.size(); ++i) {
          double p = 0.0;
          for (int c = 0; c < kCubicTerms; ++c) p += m.q_ahead[t][k].coef[c] * features[i].terms[c];
          p = p > 0.0 ? p : 0.0;
          const double y = samples[i].sigma_r_q_at[t][k];
          t2 += y * y, p2 += p * p;
        }
        m.rms[t][k] =
            p2 > 0.0 ? std::clamp(std::sqrt(t2 / p2), ErrorModel::kMinRmsFactor, ErrorModel::kMaxRmsFactor) : 1.0;
      }
    // Fit statistics of the final predictions.
    for (int k = 0; k < nt; ++k) {
      for (size_t i = 0; i < samples.size(); ++i) pred[i] = predicted(result.model, features[i], k);
      const int tl = target_level(l, k), ka = target_alpha(k);
      (ka < 0 ? st.ahead[tl] : st.q_ahead[tl][ka]) = target_stats(samples, k, pred);
    }
    const int nl = std::min(l + 1, kMaxLevel);
    st.current = st.ahead[l];
    st.next = st.ahead[nl];
    st.q_current = st.q_ahead[l];
    st.q_next = st.q_ahead[nl];
  }
  return result;
}

SizeCalibration calibrate_size(const ErrorModel &model, double pixels, const TrainingSet &set) {
  SizeCalibration c;
  c.pixels = pixels;
  for (auto &level : c.rms)
    for (auto &target : level) target.fill(1.0);
  for (int l = 0; l < kNumLevels; ++l) {
    const auto &samples = set.samples(l);
    const LevelModel &m = model.level(l);
    std::vector<BlockFeatures> features(samples.size());
    for (size_t i = 0; i < samples.size(); ++i)
      features[i] = model.features(l, samples[i].sigma_l, samples[i].sigma_lm1);
    for (int t = l; t < kNumLevels; ++t)
      for (int k = 0; k < kNumAlphas; ++k) {
        double t2 = 0, p2 = 0;
        for (size_t i = 0; i < samples.size(); ++i) {
          const BlockFeatures &f = features[i];
          double p = 0.0;
          for (int c = 0; c < kCubicTerms; ++c) p += m.q_ahead[t][k].coef[c] * f.terms[c];
          p = p > 0.0 ? f.scale * p : 0.0;
          const double y = samples[i].sigma_r_q_at[t][k];
          t2 += y * y, p2 += p * p;
        }
        if (p2 > 0.0)
          c.rms[l][t][k] = std::clamp(std::sqrt(t2 / p2), ErrorModel::kMinRmsFactor, ErrorModel::kMaxRmsFactor);
      }
  }
  return c;
}

double FloorSums::ratio() const { return measured2 > 0.0 ? std::sqrt(predicted2 / measured2) : NAN; }

void add_floor_sums(const ErrorModel &sized, const std::vector<BlockSample> &samples, FloorCalibration &sums) {
  for (const BlockSample &s : samples) {
    if (s.level < 0 || s.level > kMaxLevel) continue;
    const BlockFeatures f = sized.features(s.level, s.sigma_l, s.sigma_lm1);
    for (int k = 0; k < kNumAlphas; ++k) {
      FloorSums &c = sums[s.level][k];
      const double p = sized.frame_term(f, kMaxLevel, alpha_grid()[k]);
      const double y = s.sigma_r_q_at[kMaxLevel][k];
      c.predicted2 += p * p, c.measured2 += y * y, ++c.blocks;
    }
  }
}

}  // namespace balance
