// SPDX-License-Identifier: LGPL-2.1-or-later
// Error model: ridge fit of the cubic, degenerate training data, clamped
// predictions, the alpha grid, and the model file's validation.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <random>
#include <string>

#include "control/block_deviation.h"
#include "control/error_model.h"
#include "control/frame_error.h"
#include "control/training_set.h"

using namespace balance;

namespace {

// A sample whose error halves with every further level; quantization adds alpha.
BlockSample sample(int level, double x, double y, double target) {
  BlockSample s;
  s.level = level;
  s.sigma_l = static_cast<float>(x);
  s.sigma_lm1 = static_cast<float>(y);
  for (int m = std::max(level, 0); m < kNumLevels; ++m) {
    s.sigma_r_at[m] = static_cast<float>(target * std::pow(0.5, m - level));
    for (int k = 0; k < kNumAlphas; ++k) s.sigma_r_q_at[m][k] = static_cast<float>(s.sigma_r_at[m] + alpha_grid()[k]);
  }
  return s;
}

double known_cubic(double x, double y) {
  return 2.0 + 0.8 * x + 0.3 * y + 0.04 * x * x + 0.02 * x * y - 0.01 * y * y + 0.002 * x * x * x - 0.001 * x * x * y +
         0.0005 * x * y * y + 0.0003 * y * y * y;
}

// Fills every level with the same cloud of samples of f plus noise.
TrainingSet noisy_set(double noise, int n) {
  TrainingSet set;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0.0, 20.0);
  std::normal_distribution<double> e(0.0, noise);
  for (int l = 0; l < kNumLevels; ++l)
    for (int i = 0; i < n; ++i) {
      const double x = u(rng), y = u(rng);
      set.add(sample(l, x, y, std::max(0.0, known_cubic(x, y) + e(rng))));
    }
  return set;
}

uint64_t fnv1a(const uint8_t *p, size_t n) {
  uint64_t h = 1469598103934665603ull;
  for (size_t i = 0; i < n; ++i) {
    h ^= p[i];
    h *= 1099511628211ull;
  }
  return h;
}

void rehash(std::vector<uint8_t> &b) {
  const uint64_t h = fnv1a(b.data(), b.size() - 8);
  for (int i = 0; i < 8; ++i) b[b.size() - 8 + i] = static_cast<uint8_t>(h >> (8 * i));
}

std::string error_of(const std::vector<uint8_t> &b) {
  try {
    ErrorModel::deserialize(b.data(), b.size());
  } catch (const ModelFileError &e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(AlphaGrid, EvenlySpacedInJpegQuality) {
  const auto &g = alpha_grid();
  EXPECT_DOUBLE_EQ(g[0], 0.02);
  EXPECT_DOUBLE_EQ(g[15], 10.0);
  for (int k = 1; k < kNumAlphas; ++k) EXPECT_GT(g[k], g[k - 1]);
  // Evenly spaced in quality on the continuous scale: q_k = 99 - 94 k / 15.
  for (int k = 1; k + 1 < kNumAlphas; ++k) {
    const double q = 99.0 - k * 94.0 / 15.0;
    EXPECT_NEAR(g[k], q >= 50 ? (200 - 2 * q) / 100 : 50 / q, 1e-12) << k;
  }
  EXPECT_NEAR(g[8], 1.023, 5e-4);
  // The paper's ends; the clamp is the codec's float32 range around them.
  EXPECT_EQ(g[0], 0.02);
  EXPECT_EQ(g[15], 10.0);
  EXPECT_NEAR(kAlphaMin, 0.02, 1e-9);
  EXPECT_EQ(clamp_alpha(0.0), static_cast<double>(kAlphaMin));
  EXPECT_EQ(alpha_bracket(kAlphaMin).k, 0);
  EXPECT_EQ(alpha_bracket(kAlphaMin).t, 0.0);
  EXPECT_EQ(clamp_alpha(std::nan("")), kAlphaMax);
  EXPECT_EQ(clamp_alpha(1e9), kAlphaMax);
  EXPECT_EQ(clamp_alpha(-1), kAlphaMin);
}

TEST(Ridge, RecoversKnownCubicFromNoisySamples) {
  const FitResult r = noisy_set(0.1, 4000).fit();
  for (int l = 0; l < kNumLevels; ++l) {
    EXPECT_GT(r.stats[l].current.r2, 0.999) << l;
    EXPECT_NEAR(r.stats[l].current.rmse, 0.1, 0.01) << l;  // the noise, nothing more
    EXPECT_LT(r.stats[l].condition, 1e6);
  }
  double worst = 0.0;
  for (double x = 1.0; x <= 19.0; x += 2.0)
    for (double y = 1.0; y <= 19.0; y += 2.0)
      worst = std::max(worst, std::fabs(r.model.sigma_r(3, x, y) - known_cubic(x, y)));
  EXPECT_LT(worst, 0.05);
  // The other targets come from the same design matrix.
  EXPECT_NEAR(r.model.sigma_r_next(3, 10, 10), 0.5 * known_cubic(10, 10), 0.05);
  EXPECT_NEAR(r.model.sigma_r_quantized(3, 10, 10, 1.0), known_cubic(10, 10) + 1.0, 0.1);
}

TEST(Ridge, AlphaInterpolationIsLinearBetweenGridPoints) {
  const FitResult r = noisy_set(0.0, 500).fit();
  const auto &g = alpha_grid();
  const double base = r.model.sigma_r(2, 10, 10);
  for (int k = 0; k + 1 < kNumAlphas; ++k) {
    const double mid = 0.5 * (g[k] + g[k + 1]);
    EXPECT_NEAR(r.model.sigma_r_quantized(2, 10, 10, mid), base + mid, 1e-3) << k;
  }
  // Clamped outside [0.02, 10].
  EXPECT_NEAR(r.model.sigma_r_quantized(2, 10, 10, 100.0), base + 10.0, 1e-3);
  EXPECT_NEAR(r.model.sigma_r_quantized(2, 10, 10, 0.0), base + 0.02, 1e-3);
}

TEST(Ridge, CollinearAndConstantDataStayFinite) {
  TrainingSet set;
  for (int l = 0; l < kNumLevels; ++l)
    for (int i = 0; i < 200; ++i) {
      if (l == 0)
        set.add(sample(l, 0.0, 0.0, 3.0));  // everything constant
      else if (l == 1)
        set.add(sample(l, i, i, 0.5 * i));  // sigma_l == sigma_{l-1}
      else if (l == 2)
        set.add(sample(l, i, 2.0 * i, 0.5 * i));  // y = 2x
      else if (l == 3)
        set.add(sample(l, 5.0, 5.0, 1.0 + i % 2));  // constant inputs, varying target
      else
        set.add(sample(l, i % 7, 0.0, i % 7));  // one variable constant
    }
  const FitResult r = set.fit();
  for (int l = 0; l < kNumLevels; ++l) {
    EXPECT_TRUE(std::isfinite(r.stats[l].condition)) << l;
    for (int m = l; m < kNumLevels; ++m)
      for (double c : r.model.level(l).ahead[m].coef) EXPECT_TRUE(std::isfinite(c)) << l;
  }
  EXPECT_NEAR(r.model.sigma_r(0, 0, 0), 3.0, 1e-6);
  EXPECT_NEAR(r.model.sigma_r(0, 100, -5), 3.0, 1e-6);  // clamped onto the single point
  EXPECT_NEAR(r.model.sigma_r(1, 50, 50), 25.0, 1e-3);
  EXPECT_NEAR(r.model.sigma_r(2, 50, 100), 25.0, 1e-3);
  EXPECT_NEAR(r.model.sigma_r(3, 5, 5), 1.5, 1e-6);  // the mean of the two targets
  EXPECT_NEAR(r.model.sigma_r(4, 3, 0), 3.0, 1e-3);
}

TEST(Ridge, SingleSampleAndEmptyLevel) {
  TrainingSet set;
  for (int l = 0; l < kNumLevels; ++l) set.add(sample(l, 1.0 + l, 2.0, 4.0));
  const FitResult r = set.fit();
  for (int l = 0; l < kNumLevels; ++l) EXPECT_NEAR(r.model.sigma_r(l, 1.0 + l, 2.0), 4.0, 1e-6);

  TrainingSet missing;
  missing.add(sample(0, 1, 1, 1));
  EXPECT_THROW(missing.fit(), std::runtime_error);
}

TEST(Ridge, RejectsBadSamples) {
  TrainingSet set;
  EXPECT_THROW(set.add(sample(8, 1, 1, 1)), std::invalid_argument);
  EXPECT_THROW(set.add(sample(-1, 1, 1, 1)), std::invalid_argument);
  EXPECT_THROW(set.add(sample(0, std::nan(""), 1, 1)), std::invalid_argument);
  EXPECT_THROW(set.add(sample(0, 1, -1, 1)), std::invalid_argument);
  EXPECT_THROW(ridge_solve(Gram::Zero(), GramRhs::Zero(), -1.0), std::invalid_argument);
  Gram g = Gram::Identity();
  g(3, 3) = INFINITY;
  EXPECT_THROW(ridge_solve(g, GramRhs::Zero(), 1e-6), std::invalid_argument);
}

TEST(Ridge, ReservoirKeepsAtMostTheCap) {
  TrainingSet set(100);
  for (int i = 0; i < 1000; ++i) set.add(sample(2, i, i, i));
  EXPECT_EQ(set.size(2), 100u);
  EXPECT_EQ(set.offered(2), 1000u);
  double mean = 0.0;
  for (const auto &s : set.samples(2)) mean += s.sigma_l / 100.0;
  EXPECT_NEAR(mean, 500.0, 120.0);  // a spread subset, not the first 100
}

TEST(ErrorModel, PredictionsFiniteAndNonNegativeForAnyInput) {
  const FitResult r = noisy_set(0.5, 300).fit();
  const double inf = std::numeric_limits<double>::infinity();
  const double odd[] = {0.0, -1.0, 1e-300, 1e30, -1e30, inf, -inf, std::nan(""), 7.5};
  for (const ErrorModel *m : {&r.model}) {
    ErrorModel h = ErrorModel::heuristic();
    for (const ErrorModel *mm : {m, static_cast<const ErrorModel *>(&h)})
      for (int l : {-3, 0, 4, 7, 99})
        for (double x : odd)
          for (double y : odd)
            for (double a : {std::nan(""), -1.0, 0.02, 0.5, 10.0, 1e9}) {
              const double p[] = {mm->sigma_r(l, x, y), mm->sigma_r_next(l, x, y), mm->sigma_r_quantized(l, x, y, a),
                                  mm->sigma_r_next_quantized(l, x, y, a)};
              for (double v : p) {
                ASSERT_TRUE(std::isfinite(v)) << l << " " << x << " " << y << " " << a;
                ASSERT_GE(v, 0.0);
              }
            }
  }
  // A fit whose polynomial goes negative is clamped at 0.
  TrainingSet neg;
  for (int l = 0; l < kNumLevels; ++l)
    for (int i = 0; i <= 10; ++i) neg.add(sample(l, i, 0, i < 5 ? 5 - i : 0));
  const FitResult rn = neg.fit();
  for (double x = 0; x <= 10; x += 0.25) EXPECT_GE(rn.model.sigma_r(1, x, 0), 0.0);
}

TEST(ErrorModel, HeuristicStandIn) {
  const ErrorModel h = ErrorModel::heuristic();
  EXPECT_NEAR(h.sigma_r(2, 10, 20), 10.0, 1e-9);
  EXPECT_NEAR(h.sigma_r_next(2, 10, 20), 5.0, 1e-9);
  EXPECT_NEAR(h.sigma_r_quantized(2, 10, 20, 1.0), 10.0 + 0.25 / std::sqrt(12.0), 0.01);
  EXPECT_EQ(h.sigma_r(7, 10, 20), 0.0);
  EXPECT_GT(h.sigma_r_quantized(7, 10, 20, 10.0), 0.0);
}

// The RMS factors make the frame-level RMS of the (scaled) predictions equal
// the true RMS over the training samples of every level and grid alpha, and
// they survive the file.
TEST(ErrorModel, RmsFactorsCalibrateTheFrameError) {
  const TrainingSet set = noisy_set(2.0, 400);
  const FitResult r = set.fit();
  int corrected = 0;
  for (int l = 0; l < kNumLevels; ++l) {
    for (int k = 0; k < kNumAlphas; ++k) {
      const double a = alpha_grid()[k];
      double t2 = 0, p2 = 0, q2 = 0;
      for (const auto &s : set.samples(l)) {
        const double p = r.model.sigma_r_quantized(l, s.sigma_l, s.sigma_lm1, a);
        const double q = p * r.model.rms_factor(l, l, a);
        EXPECT_NEAR(q, r.model.frame_term(r.model.features(l, s.sigma_l, s.sigma_lm1), l, a), 1e-12);
        t2 += double(s.sigma_r_q_at[l][k]) * s.sigma_r_q_at[l][k], p2 += p * p, q2 += q * q;
      }
      if (p2 <= 0.0) continue;
      EXPECT_NEAR(std::sqrt(q2 / t2), 1.0, 1e-9) << "level " << l << " alpha " << a;
      corrected += std::fabs(std::sqrt(p2 / t2) - 1.0) > 1e-3;
    }
  }
  EXPECT_GT(corrected, 0);  // the noisy set needs the correction somewhere
  const std::vector<uint8_t> bytes = r.model.serialize();
  const ErrorModel back = ErrorModel::deserialize(bytes.data(), bytes.size());
  for (int l = 0; l < kNumLevels; ++l) EXPECT_EQ(back.rms_factor(l, l + 1, 0.7), r.model.rms_factor(l, l + 1, 0.7));
  EXPECT_EQ(ErrorModel::heuristic().rms_factor(3, 3, 1.0), 1.0);
}

// Per frame size RMS factors: interpolated in log(pixels), the nearest
// outside the calibrated range; they survive the file; bad ones are refused.
TEST(ErrorModel, RmsFactorsPerFrameSize) {
  ErrorModel m = noisy_set(0.2, 200).fit().model;
  SizeCalibration small, large;
  small.pixels = 1e4;
  large.pixels = 1e6;
  for (auto &l : small.rms)
    for (auto &t : l) t.fill(1.0);
  for (auto &l : large.rms)
    for (auto &t : l) t.fill(2.0);
  m.set_sizes({small, large});
  EXPECT_NEAR(m.for_frame(1e5).rms_factor(3, 4, 0.5), 1.5, 1e-12);
  EXPECT_NEAR(m.for_frame(1e3).rms_factor(3, 4, 0.5), 1.0, 1e-12);
  EXPECT_NEAR(m.for_frame(1e8).rms_factor(3, 4, 0.5), 2.0, 1e-12);
  EXPECT_EQ(m.for_frame(std::nan("")).rms_factor(3, 4, 0.5), m.rms_factor(3, 4, 0.5));  // unchanged
  // The fits are the same at every size: only the frame terms scale.
  const BlockFeatures f = m.features(2, 3.0, 4.0);
  EXPECT_EQ(m.for_frame(1e6).predict_quantized(f, 5, 1.0), m.predict_quantized(f, 5, 1.0));
  const double base = m.for_frame(1e4).frame_term(f, 2, 1.0);
  EXPECT_NEAR(m.for_frame(1e6).frame_term(f, 2, 1.0), 2.0 * base, 1e-12);

  const std::vector<uint8_t> bytes = m.serialize();
  EXPECT_EQ(bytes.size(), ErrorModel::file_bytes(2));
  const ErrorModel back = ErrorModel::deserialize(bytes.data(), bytes.size());
  ASSERT_EQ(back.sizes().size(), 2u);
  EXPECT_EQ(back.for_frame(1e5).rms_factor(3, 4, 0.5), m.for_frame(1e5).rms_factor(3, 4, 0.5));

  EXPECT_THROW(m.set_sizes({large, small}), std::invalid_argument);  // not increasing
  SizeCalibration bad = small;
  bad.rms[1][2][3] = 100.0;
  EXPECT_THROW(m.set_sizes({bad}), std::invalid_argument);
  // A size count beyond the limit in the file.
  auto b = bytes;
  const size_t count_at = bytes.size() - 8 - ErrorModel::file_bytes(2) + ErrorModel::file_bytes(0) - 4;
  b[count_at] = 17;
  rehash(b);
  EXPECT_NE(error_of(b).find("too many"), std::string::npos);
  b[count_at] = 3;  // more sizes than the file holds
  rehash(b);
  EXPECT_NE(error_of(b).find("truncated"), std::string::npos);
}

TEST(ModelFile, RoundTrip) {
  const FitResult r = noisy_set(0.2, 200).fit();
  const std::vector<uint8_t> bytes = r.model.serialize();
  EXPECT_EQ(bytes.size(), 54052u);  // error_model.h's layout, no calibrated sizes
  EXPECT_EQ(bytes.size(), ErrorModel::file_bytes());
  const ErrorModel back = ErrorModel::deserialize(bytes.data(), bytes.size());
  EXPECT_EQ(back.serialize(), bytes);
  for (int l = 0; l < kNumLevels; ++l) {
    EXPECT_EQ(back.level(l).samples, 200u);
    EXPECT_EQ(back.sigma_r_quantized(l, 3, 4, 0.7), r.model.sigma_r_quantized(l, 3, 4, 0.7));
  }
  const std::string path = ::testing::TempDir() + "model_roundtrip.bem";
  r.model.save(path);
  const ErrorModel loaded = ErrorModel::load(path);
  EXPECT_EQ(loaded.serialize(), bytes);
  std::remove(path.c_str());
}

TEST(ModelFile, CorruptTruncatedAndMismatchedFilesAreRejected) {
  const std::vector<uint8_t> good = noisy_set(0.2, 50).fit().model.serialize();
  ASSERT_EQ(error_of(good), "");

  auto b = good;
  b[0] = 'X';
  EXPECT_NE(error_of(b).find("bad magic"), std::string::npos);

  b = good;
  b[8] = 2;  // version 2 (one level ahead)
  EXPECT_NE(error_of(b).find("unsupported version 2"), std::string::npos);
  EXPECT_NE(error_of(b).find("retrain"), std::string::npos);

  b = good;
  b[12] = 6;  // 6 levels
  EXPECT_NE(error_of(b).find("mismatched layout"), std::string::npos);

  b = good;
  b[16] = 12;  // 12 alphas
  EXPECT_NE(error_of(b).find("mismatched layout"), std::string::npos);

  b.assign(good.begin(), good.begin() + good.size() / 2);
  EXPECT_NE(error_of(b).find("truncated"), std::string::npos);
  b.assign(good.begin(), good.begin() + 10);
  EXPECT_NE(error_of(b).find("truncated"), std::string::npos);
  b.clear();
  EXPECT_NE(error_of(b).find("bad magic"), std::string::npos);

  b = good;
  b.push_back(0);
  EXPECT_NE(error_of(b).find("trailing"), std::string::npos);

  b = good;
  b[5000] ^= 0x10;  // a flipped bit in a coefficient
  EXPECT_NE(error_of(b).find("checksum"), std::string::npos);

  b = good;
  b[24 + 8 * 3 + 6] ^= 0x01;  // alpha_3 changed, hash fixed up
  rehash(b);
  EXPECT_NE(error_of(b).find("alpha grid"), std::string::npos);

  b = good;
  const size_t coef0 = 24 + 8 * kNumAlphas + 8 + 32;  // level 0, first coefficient
  const uint64_t nan_bits = 0x7ff8000000000000ull;
  for (int i = 0; i < 8; ++i) b[coef0 + i] = static_cast<uint8_t>(nan_bits >> (8 * i));
  rehash(b);
  EXPECT_NE(error_of(b).find("non-finite"), std::string::npos);

  // Finite but absurd: predictions above the training box would overflow to
  // infinity (found by fuzz_error_model).
  b = good;
  const double huge = 1e300;
  uint64_t huge_bits;
  std::memcpy(&huge_bits, &huge, 8);
  for (int i = 0; i < 8; ++i) b[coef0 + i] = static_cast<uint8_t>(huge_bits >> (8 * i));
  rehash(b);
  EXPECT_NE(error_of(b).find("implausible fit coefficient"), std::string::npos);

  b = good;
  const size_t x_lo = 24 + 8 * kNumAlphas + 8;
  const double big = 1e9;
  uint64_t bits;
  std::memcpy(&bits, &big, 8);
  for (int i = 0; i < 8; ++i) b[x_lo + i] = static_cast<uint8_t>(bits >> (8 * i));
  rehash(b);
  EXPECT_NE(error_of(b).find("inverted"), std::string::npos);

  try {
    ErrorModel::load("/nonexistent/dir/model.bem");
    FAIL();
  } catch (const ModelFileError &e) {
    EXPECT_NE(std::string(e.what()).find("cannot open"), std::string::npos);
  }
}

// At a fixed alpha a prediction never rises with the target level, whatever
// the fits do: here the targets of odd levels are made larger than those of
// the level before for part of the input space, so independent fits cross.
TEST(ErrorModel, PredictionsNeverRiseWithTheLevel) {
  TrainingSet set;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(0.0, 20.0);
  for (int l = 0; l < kNumLevels; ++l)
    for (int i = 0; i < 400; ++i) {
      const double x = u(rng), y = u(rng);
      BlockSample s = sample(l, x, y, known_cubic(x, y));
      for (int m = l + 1; m < kNumLevels; m += 2)
        if (x > 10.0) {
          s.sigma_r_at[m] = s.sigma_r_at[m - 1] * 1.5f;
          for (int k = 0; k < kNumAlphas; ++k) s.sigma_r_q_at[m][k] = s.sigma_r_q_at[m - 1][k] * 1.5f;
        }
      set.add(s);
    }
  const FitResult r = set.fit();
  int crossings = 0;  // where the raw fits rise: the guarantee is doing work
  for (int l = 0; l < kNumLevels; ++l)
    for (double x = 0.0; x <= 40.0; x += 1.3)
      for (double y = 0.0; y <= 25.0; y += 2.1) {
        const BlockFeatures f = r.model.features(l, x, y);
        for (double a : {0.02, 0.3, 1.0, 4.0, 10.0})
          for (int m = l + 1; m < kNumLevels; ++m) {
            ASSERT_LE(r.model.predict(f, m), r.model.predict(f, m - 1)) << l << " " << m << " " << x << " " << y;
            ASSERT_LE(r.model.predict_quantized(f, m, a), r.model.predict_quantized(f, m - 1, a)) << l << " " << m;
            ASSERT_LE(r.model.frame_term(f, m, a), r.model.frame_term(f, m - 1, a)) << l << " " << m;
            double raw = 0.0, below = 0.0;
            for (int c = 0; c < kCubicTerms; ++c)
              raw += r.model.level(l).ahead[m].coef[c] * f.terms[c],
                  below += r.model.level(l).ahead[m - 1].coef[c] * f.terms[c];
            crossings += raw > below + 1e-9;
          }
        EXPECT_LE(r.model.sigma_r_next(l, x, y), r.model.sigma_r(l, x, y));
        EXPECT_LE(r.model.sigma_r_next_quantized(l, x, y, 0.5), r.model.sigma_r_quantized(l, x, y, 0.5));
      }
  EXPECT_GT(crossings, 0);
}

// Above the training box a prediction follows the homogeneous extension
// (error_model.h): s times the prediction at the inputs scaled back by s, at
// alpha / s; NaN counts as the low end, +-infinity as the ends of the range.
TEST(ErrorModel, OutsideTheTrainingBoxAndNonFiniteInputs) {
  const FitResult r = noisy_set(0.1, 2000).fit();  // inputs in [0, 20)
  const ErrorModel &m = r.model;
  for (int l = 1; l < kNumLevels; ++l) {
    const double hx = m.level(l).x.hi, hy = m.level(l).y.hi, lx = m.level(l).x.lo, ly = m.level(l).y.lo;
    ASSERT_GT(hx, 19.0);
    // Along the ray through the origin, 3x beyond the box.
    const double x = 0.9 * hx, y = 0.5 * hy, px = hx, py = 0.3 * hx;
    ASSERT_LT(py, hy);
    EXPECT_EQ(m.features(l, 3 * px, 3 * py).scale, 3.0);
    EXPECT_NEAR(m.sigma_r(l, 3 * px, 3 * py), 3 * m.sigma_r(l, px, py), 1e-9);
    EXPECT_NEAR(m.sigma_r_quantized(l, 3 * px, 3 * py, 1.2), 3 * m.sigma_r_quantized(l, px, py, 0.4), 1e-9);
    // Inside the box nothing is scaled; at its edge the two agree.
    EXPECT_EQ(m.features(l, x, y).scale, 1.0);
    EXPECT_NEAR(m.sigma_r(l, hx * (1 + 1e-12), y), m.sigma_r(l, hx, y), 1e-6);
    // Far outside: large but finite (the scale is capped).
    const double huge = m.sigma_r_quantized(l, 1e300, 1e300, 1.0);
    EXPECT_TRUE(std::isfinite(huge));
    EXPECT_GT(huge, m.sigma_r_quantized(l, hx, hy, 1.0));
    // NaN: the low end of the range; infinities: the ends (no scaling).
    const double nan = std::nan(""), inf = std::numeric_limits<double>::infinity();
    EXPECT_EQ(m.sigma_r(l, nan, y), m.sigma_r(l, lx, y));
    EXPECT_EQ(m.sigma_r(l, x, nan), m.sigma_r(l, x, ly));
    EXPECT_EQ(m.sigma_r_quantized(l, nan, nan, 0.5), m.sigma_r_quantized(l, lx, ly, 0.5));
    EXPECT_EQ(m.sigma_r(l, inf, y), m.sigma_r(l, hx, y));
    EXPECT_EQ(m.sigma_r(l, -inf, y), m.sigma_r(l, lx, y));
    EXPECT_EQ(m.sigma_r_next_quantized(l, x, inf, 2.0), m.sigma_r_next_quantized(l, x, hy, 2.0));
    // And the low end is not the high end: a planted NaN -> hi would fail here.
    EXPECT_NE(m.sigma_r(l, nan, y), m.sigma_r(l, hx, y));
  }
}

// The same on the shipped model (control/models/default-error-model.bin, what
// balanceenc loads) at every level 0..7 and through every entry point: NaN
// gives exactly the prediction at the low end of the input's training range,
// +infinity the high end, -infinity the low end, for each target level and
// alpha and the frame term.  Where the ends predict differently (the range is
// not degenerate and the fit not flat there) the NaN result must differ from
// the high end's: NaN sent to the wrong end fails.
TEST(ErrorModel, ShippedModelNonFiniteInputsAtTheDocumentedEnds) {
  const char *path = std::getenv("BALANCE_MODEL_FILE");
  if (!path) GTEST_SKIP() << "BALANCE_MODEL_FILE not set";
  const ErrorModel m = ErrorModel::load(path);
  const double nan = std::nan(""), inf = std::numeric_limits<double>::infinity();
  int told_apart = 0;
  for (int l = 0; l < kNumLevels; ++l) {
    const LevelModel &lm = m.level(l);
    const double lx = lm.x.lo, hx = lm.x.hi, ly = lm.y.lo, hy = lm.y.hi;
    const double mx = 0.5 * (lx + hx), my = 0.5 * (ly + hy);
    // Each input alone and both together.
    struct Case {
      double x, y, ex, ey;
    };
    const Case cases[] = {
        {nan, my, lx, my},  {mx, nan, mx, ly},  {nan, nan, lx, ly}, {inf, my, hx, my},  {mx, inf, mx, hy},
        {inf, inf, hx, hy}, {-inf, my, lx, my}, {mx, -inf, mx, ly}, {nan, inf, lx, hy},
    };
    for (const Case &c : cases) {
      const BlockFeatures f = m.features(l, c.x, c.y), e = m.features(l, c.ex, c.ey);
      EXPECT_EQ(f.scale, 1.0) << l;
      for (int t = 0; t < kCubicTerms; ++t) EXPECT_EQ(f.terms[t], e.terms[t]) << "level " << l << " term " << t;
      for (int target = l; target < kNumLevels; ++target) {
        EXPECT_EQ(m.predict(f, target), m.predict(e, target)) << l << " " << target;
        for (double a : {0.02, 0.3, 1.0, 4.0, 10.0}) {
          EXPECT_EQ(m.predict_quantized(f, target, a), m.predict_quantized(e, target, a)) << l << " " << target;
          EXPECT_EQ(m.frame_term(f, target, a), m.frame_term(e, target, a)) << l << " " << target;
        }
      }
      EXPECT_EQ(m.sigma_r(l, c.x, c.y), m.sigma_r(l, c.ex, c.ey));
      EXPECT_EQ(m.sigma_r_next(l, c.x, c.y), m.sigma_r_next(l, c.ex, c.ey));
      EXPECT_EQ(m.sigma_r_quantized(l, c.x, c.y, 0.5), m.sigma_r_quantized(l, c.ex, c.ey, 0.5));
      EXPECT_EQ(m.sigma_r_next_quantized(l, c.x, c.y, 2.0), m.sigma_r_next_quantized(l, c.ex, c.ey, 2.0));
    }
    if (hx > lx && m.sigma_r(l, lx, my) != m.sigma_r(l, hx, my)) {
      EXPECT_NE(m.sigma_r(l, nan, my), m.sigma_r(l, hx, my)) << "level " << l;
      ++told_apart;
    } else {
      std::printf("level %d: sigma_l's ends [%g, %g] predict alike\n", l, lx, hx);
    }
    if (hy > ly && m.sigma_r(l, mx, ly) != m.sigma_r(l, mx, hy)) {
      EXPECT_NE(m.sigma_r(l, mx, nan), m.sigma_r(l, mx, hy)) << "level " << l;
      ++told_apart;
    } else {
      std::printf("level %d: sigma_{l-1}'s ends [%g, %g] predict alike\n", l, ly, hy);
    }
  }
  // Measured: 13 of the 16 inputs; the other three cannot differ (level 0 has
  // no sigma_{l-1}, its range is [0, 0]; level 7 is the reference and predicts
  // 0 everywhere).  Bound: all 13.
  std::printf("non-finite inputs: the ends told apart for %d of 16 inputs\n", told_apart);
  EXPECT_GE(told_apart, 13);
}

TEST(BlockDeviation, RmsOverSixtyFourFrequencies) {
  float a[64] = {}, b[64] = {};
  EXPECT_EQ(block_deviation(a, b), 0.0);
  a[0] = 8.0f;
  EXPECT_NEAR(block_deviation(a, b), 1.0, 1e-12);  // sqrt(64 / 64)
  for (int k = 0; k < 64; ++k) a[k] = b[k] = 0.3f * k;
  EXPECT_EQ(block_deviation(a, b), 0.0);
  EXPECT_GT(quantized_block_deviation(a, b, 1.0), 0.0);
  // At most half the largest of the codec's steps on a weighted frequency,
  // Q_k / T_k: 1 at alpha 1 (Q_k = T_k), 1 / 10 at alpha 0.02 (Q_k = 1 at T_k = 10).
  EXPECT_LE(quantized_block_deviation(a, b, 1.0), 0.5 + 1e-9);
  EXPECT_LE(quantized_block_deviation(a, b, 0.02), 0.5 * 0.1 + 1e-9);
  EXPECT_GT(quantized_block_deviation(a, b, 0.02), 0.0);
}

// frame_error.h: a level-7 block with a measured floor counts that floor
// (interpolated like the fits, no RMS factor); every other block, and every
// block of a view without floors, the model's frame_term.
TEST(FrameError, Level7BlocksCountTheirMeasuredFloor) {
  const ErrorModel m = ErrorModel::heuristic();
  const uint8_t levels[3] = {7, 6, 7};
  const float sl[3] = {0.5f, 2.0f, 0.0f}, slm1[3] = {1.0f, 3.0f, 0.0f};
  std::vector<float> floor(3 * kNumAlphas);
  for (int k = 0; k < kNumAlphas; ++k) {
    floor[k] = static_cast<float>(0.1 * alpha_grid()[k]);
    floor[kNumAlphas + k] = 99.0f;  // a level-6 block's entries are not read
    floor[2 * kNumAlphas + k] = k == 3 ? NAN : -1.0f;
  }
  BlockView v{3, levels, sl, slm1, floor.data()};
  BlockView none = v;
  none.floor = nullptr;
  for (size_t i = 0; i < 3; ++i) {
    const BlockFeatures f = m.features(levels[i], sl[i], slm1[i]);
    for (double a : {0.02, 0.3, 1.0, 4.0, 10.0}) {
      EXPECT_EQ(block_frame_term(m, none, f, i, levels[i], a), m.frame_term(f, levels[i], a)) << i << " " << a;
      if (i == 1) {
        EXPECT_EQ(block_frame_term(m, v, f, i, 7, a), m.frame_term(f, 7, a)) << a;
      }
    }
  }
  const BlockFeatures f0 = m.features(7, sl[0], slm1[0]);
  for (int k = 0; k < kNumAlphas; ++k)
    EXPECT_NEAR(block_frame_term(m, v, f0, 0, 7, alpha_grid()[k]), 0.1 * alpha_grid()[k], 1e-6) << k;
  // Linear in alpha between grid points, clamped outside the grid, NaN alpha at alpha 10.
  const double mid = 0.5 * (alpha_grid()[4] + alpha_grid()[5]);
  EXPECT_NEAR(block_frame_term(m, v, f0, 0, 7, mid), 0.1 * mid, 1e-6);
  EXPECT_NEAR(block_frame_term(m, v, f0, 0, 7, 1e-9), 0.1 * kAlphaMin, 1e-6);
  EXPECT_NEAR(block_frame_term(m, v, f0, 0, 7, 1e9), 0.1 * kAlphaMax, 1e-5);
  EXPECT_NEAR(block_frame_term(m, v, f0, 0, 7, NAN), 0.1 * kAlphaMax, 1e-5);
  // Negative or NaN floors (a corrupt view) count as 0, never as NaN.
  const BlockFeatures f2 = m.features(7, 0.0, 0.0);
  for (double a : {0.02, alpha_grid()[3], 0.5 * (alpha_grid()[3] + alpha_grid()[4]), 10.0}) {
    const double t = block_frame_term(m, v, f2, 2, 7, a);
    EXPECT_TRUE(std::isfinite(t) && t == 0.0) << a;
  }
}
