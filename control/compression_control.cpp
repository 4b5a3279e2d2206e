// SPDX-License-Identifier: LGPL-2.1-or-later
// See compression_control.h for the model and its guards.
#include "control/compression_control.h"

#include <algorithm>
#include <cmath>

#include "control/rate_clamp.h"

namespace balance {

namespace {
constexpr double kMinSlope = -4.0;
constexpr double kFlat = 1e-3;
constexpr double kProbeFactor = 1.6;
constexpr double kMinGrowth = 0.1;      // log n must grow this much to measure c
constexpr double kMinGrowthExp = 0.25;  // lower clamp of c

double finite_or(double v, double fallback) { return std::isfinite(v) ? v : fallback; }
double log_size(double bytes) { return std::log(std::max(finite_or(bytes, 1.0), 1.0)); }
double log_count(double n) { return std::log(std::max(finite_or(n, 1.0), 1.0)); }
}  // namespace

ByteBudgets byte_budgets(double time_left, double next_iteration, double encode, const LinkEstimate &link,
                         double safety) {
  // +inf: unlimited; NaN and -inf: nothing.
  const double bw = planning_bandwidth(link.bandwidth_Bps, link.bandwidth_Bps > 0 ? kMaxPlanningBandwidth_Bps : 0.0);
  const double lat = std::max(finite_or(link.latency_s, 0.0), 0.0);
  safety = std::min(std::max(finite_or(safety, 1.0), 0.0), 1.0);
  time_left = finite_or(time_left, 0.0);
  next_iteration = std::max(finite_or(next_iteration, 0.0), 0.0);
  encode = std::max(finite_or(encode, 0.0), 0.0);
  ByteBudgets b;
  b.now = safety * bw * std::max(0.0, time_left - encode - lat);
  b.next = safety * bw * std::max(0.0, time_left - next_iteration - encode - lat);
  return b;
}

void SizeModel::observe(double alpha_a, double bytes_a, double alpha_b, double bytes_b, double n) {
  const double la = std::log(clamp_alpha(alpha_a)), lb = std::log(clamp_alpha(alpha_b));
  const double sa = log_size(bytes_a), sb = log_size(bytes_b), ln = log_count(n);
  double b = prior_;
  if (std::fabs(sa - sb) < kFlat) {
    b = 0.0;
  } else if (std::fabs(la - lb) > 1e-9) {
    const double measured = (sb - sa) / (lb - la);
    // A rising or undefined slope is noise: the prior stays.
    if (std::isfinite(measured) && measured < 0.0) b = prior_ = std::max(measured, kMinSlope);
  }
  b_ = b;
  // The probe pair's centre, and the growth exponent c from the previous
  // probe of the same frame (log S at alpha = 1 against log n).
  const double ls = 0.5 * (sa + sb), lm = 0.5 * (la + lb);
  if (have_point_ && ln - point_ln_ > kMinGrowth) {
    const double measured = ((ls - b * lm) - (point_ls_ - b * point_la_)) / (ln - point_ln_);
    if (std::isfinite(measured)) c_ = std::min(std::max(measured, kMinGrowthExp), 1.0);
  }
  have_point_ = true;
  point_ln_ = ln;
  point_ls_ = ls;
  point_la_ = lm;
  a_ = ls - b * lm - c_ * ln;
  valid_ = true;
}

void SizeModel::observe_point(double alpha, double bytes, double n) {
  const double la = std::log(clamp_alpha(alpha)), ls = log_size(bytes), ln = log_count(n);
  if (have_point_ && ln - point_ln_ > kMinGrowth) {
    const double measured = ((ls - b_ * la) - (point_ls_ - b_ * point_la_)) / (ln - point_ln_);
    if (std::isfinite(measured)) c_ = std::min(std::max(measured, kMinGrowthExp), 1.0);
  }
  have_point_ = true;
  point_ln_ = ln;
  point_ls_ = ls;
  point_la_ = la;
  a_ = ls - b_ * la - c_ * ln;
  valid_ = true;
}

double SizeModel::predict(double alpha, double n) const {
  const double l = a_ + b_ * std::log(clamp_alpha(alpha)) + c_ * log_count(n);
  return std::exp(std::min(l, 700.0));
}

double SizeModel::alpha_for(double budget, double n) const {
  if (!(budget > 0.0) || !valid_) return valid_ ? kAlphaMax : 1.0;
  if (b_ == 0.0) return predict(kAlphaMin, n) <= budget ? kAlphaMin : kAlphaMax;
  const double la = (std::log(std::min(budget, 1e300)) - c_ * log_count(n) - a_) / b_;
  return clamp_alpha(std::exp(std::max(std::min(la, 50.0), -50.0)));
}

void SizeModel::probe_alphas(double alpha, double *lo, double *hi) {
  alpha = clamp_alpha(alpha);
  double a = alpha / kProbeFactor, b = alpha * kProbeFactor;
  if (a < kAlphaMin) {
    a = kAlphaMin;
    b = kAlphaMin * kProbeFactor * kProbeFactor;
  }
  if (b > kAlphaMax) {
    b = kAlphaMax;
    a = kAlphaMax / (kProbeFactor * kProbeFactor);
  }
  *lo = a;
  *hi = b;
}

}  // namespace balance
