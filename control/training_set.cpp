// Accumulation and per-level ridge fits; see training_set.h and cubic_ridge.h.
#include "control/training_set.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <stdexcept>
#include <string>

#include "control/block_deviation.h"

namespace balance {

namespace {

bool valid_sigma(float v) { return std::isfinite(v) && v >= 0.0f; }

// Targets of a sample in fit order: current, next, q_current[16], q_next[16].
constexpr int kTargets = 2 + 2 * kNumAlphas;

float target(const BlockSample& s, int t) {
  if (t == 0) return s.sigma_r;
  if (t == 1) return s.sigma_r_next;
  if (t < 2 + kNumAlphas) return s.sigma_r_q[t - 2];
  return s.sigma_r_next_q[t - 2 - kNumAlphas];
}

CubicFit& fit_of(LevelModel& m, int t) {
  if (t == 0) return m.current;
  if (t == 1) return m.next;
  if (t < 2 + kNumAlphas) return m.q_current[t - 2];
  return m.q_next[t - 2 - kNumAlphas];
}

TargetStats& stats_of(LevelFitStats& s, int t) {
  if (t == 0) return s.current;
  if (t == 1) return s.next;
  if (t < 2 + kNumAlphas) return s.q_current[t - 2];
  return s.q_next[t - 2 - kNumAlphas];
}

TargetStats target_stats(const std::vector<BlockSample>& samples, int t, const LevelModel& m,
                         const CubicFit& f) {
  TargetStats st;
  const size_t n = samples.size();
  double mean = 0.0;
  for (const auto& s : samples) mean += target(s, t);
  mean /= n;
  std::vector<double> abs_res(n);
  double ss_res = 0.0, ss_tot = 0.0, sum_abs = 0.0;
  for (size_t i = 0; i < n; ++i) {
    const BlockSample& s = samples[i];
    double p = f.eval(m.x, m.y, s.sigma_l, s.sigma_lm1);
    if (!(p > 0.0)) p = 0.0;  // as ErrorModel predicts
    const double r = target(s, t) - p;
    ss_res += r * r;
    const double d = target(s, t) - mean;
    ss_tot += d * d;
    abs_res[i] = std::fabs(r);
    sum_abs += abs_res[i];
  }
  st.target_mean = mean;
  st.rmse = std::sqrt(ss_res / n);
  st.mean_abs = sum_abs / n;
  const size_t k = std::min(n - 1, static_cast<size_t>(std::ceil(0.9 * n)) - 1);
  std::nth_element(abs_res.begin(), abs_res.begin() + k, abs_res.end());
  st.p90_abs = abs_res[k];
  // A constant target has no variance to explain: it is either met (R^2 = 1)
  // or not (0).
  const double tiny = 1e-12 * (1.0 + mean * mean) * n;
  st.r2 = ss_tot > tiny ? 1.0 - ss_res / ss_tot : (ss_res <= tiny ? 1.0 : 0.0);
  return st;
}

}  // namespace

std::array<BlockSample, kNumLevels> block_samples(
    const std::array<const float*, kNumLevels>& freqs) {
  for (const float* f : freqs)
    if (!f) throw std::invalid_argument("block_samples: null frequency array");
  const float zero[kBlockPixels] = {};
  const auto& grid = alpha_grid();
  std::array<BlockSample, kNumLevels> out{};
  for (int l = 0; l < kNumLevels; ++l) {
    BlockSample& s = out[l];
    const int n = std::min(l + 1, kMaxLevel);
    s.level = l;
    s.sigma_l = static_cast<float>(block_deviation(freqs[l], l > 0 ? freqs[l - 1] : zero));
    s.sigma_lm1 = l == 0 ? 0.0f : out[l - 1].sigma_l;
    s.sigma_r = static_cast<float>(block_deviation(freqs[l], freqs[kMaxLevel]));
    s.sigma_r_next = static_cast<float>(block_deviation(freqs[n], freqs[kMaxLevel]));
    for (int k = 0; k < kNumAlphas; ++k) {
      s.sigma_r_q[k] =
          static_cast<float>(quantized_block_deviation(freqs[l], freqs[kMaxLevel], grid[k]));
      s.sigma_r_next_q[k] =
          static_cast<float>(quantized_block_deviation(freqs[n], freqs[kMaxLevel], grid[k]));
    }
  }
  return out;
}

TrainingSet::TrainingSet(size_t max_per_level, uint64_t seed)
    : max_per_level_(max_per_level), rng_(seed) {}

void TrainingSet::add(const BlockSample& s) {
  if (s.level < 0 || s.level > kMaxLevel)
    throw std::invalid_argument("TrainingSet: level " + std::to_string(s.level) + " outside 0..7");
  bool ok = valid_sigma(s.sigma_l) && valid_sigma(s.sigma_lm1) && valid_sigma(s.sigma_r) &&
            valid_sigma(s.sigma_r_next);
  for (int k = 0; k < kNumAlphas; ++k)
    ok = ok && valid_sigma(s.sigma_r_q[k]) && valid_sigma(s.sigma_r_next_q[k]);
  if (!ok) throw std::invalid_argument("TrainingSet: sigma values must be finite and >= 0");

  auto& v = samples_[s.level];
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
const std::vector<BlockSample>& TrainingSet::samples(int level) const { return samples_.at(level); }

FitResult TrainingSet::fit(const FitOptions& options) const {
  FitResult result;
  for (int l = 0; l < kNumLevels; ++l) {
    const auto& samples = samples_[l];
    if (samples.empty())
      throw std::runtime_error("TrainingSet::fit: no samples at level " + std::to_string(l));
    LevelModel& m = result.model.level(l);
    m.samples = offered_[l];
    m.x = {samples[0].sigma_l, samples[0].sigma_l};
    m.y = {samples[0].sigma_lm1, samples[0].sigma_lm1};
    for (const auto& s : samples) {
      m.x.lo = std::min<double>(m.x.lo, s.sigma_l);
      m.x.hi = std::max<double>(m.x.hi, s.sigma_l);
      m.y.lo = std::min<double>(m.y.lo, s.sigma_lm1);
      m.y.hi = std::max<double>(m.y.hi, s.sigma_lm1);
    }
    // One Gram matrix per level, one right-hand side per target.
    Gram gram = Gram::Zero();
    Eigen::Matrix<double, kCubicTerms, kTargets> rhs =
        Eigen::Matrix<double, kCubicTerms, kTargets>::Zero();
    for (const auto& s : samples) {
      double t[kCubicTerms];
      cubic_terms(m.x.normalize(s.sigma_l), m.y.normalize(s.sigma_lm1), t);
      Eigen::Map<const GramRhs> row(t);
      gram.noalias() += row * row.transpose();
      for (int k = 0; k < kTargets; ++k) rhs.col(k) += row * static_cast<double>(target(s, k));
    }
    LevelFitStats& st = result.stats[l];
    st.samples = samples.size();
    for (int k = 0; k < kTargets; ++k) {
      const RidgeSolution sol = ridge_solve(gram, rhs.col(k), options.lambda_rel);
      fit_of(m, k).coef = sol.coef;
      st.condition = std::max(st.condition, sol.condition);
      st.lambda = std::max(st.lambda, sol.lambda);
      stats_of(st, k) = target_stats(samples, k, m, fit_of(m, k));
    }
    // RMS factors of the quantized fits (error_model.h).
    for (int k = 0; k < kNumAlphas; ++k) {
      const double a = alpha_grid()[k];
      double t_cur = 0, p_cur = 0, t_nxt = 0, p_nxt = 0;
      for (const auto& s : samples) {
        const double pc = result.model.sigma_r_quantized(l, s.sigma_l, s.sigma_lm1, a);
        const double pn = result.model.sigma_r_next_quantized(l, s.sigma_l, s.sigma_lm1, a);
        t_cur += static_cast<double>(s.sigma_r_q[k]) * s.sigma_r_q[k], p_cur += pc * pc;
        t_nxt += static_cast<double>(s.sigma_r_next_q[k]) * s.sigma_r_next_q[k], p_nxt += pn * pn;
      }
      auto factor = [](double t2, double p2) {
        if (!(p2 > 0.0)) return 1.0;
        return std::clamp(std::sqrt(t2 / p2), ErrorModel::kMinRmsFactor, ErrorModel::kMaxRmsFactor);
      };
      m.q_current_rms[k] = factor(t_cur, p_cur);
      m.q_next_rms[k] = factor(t_nxt, p_nxt);
    }
  }
  return result;
}

}  // namespace balance
