// SPDX-License-Identifier: LGPL-2.1-or-later
// Medians and quantiles of small sample sets, and a ring of the most recent
// samples to take them of.  Header-only so that code outside control/ (the
// element glue, the tools) can use it with the include path alone.
//
// Definitions (n samples, x_(0) <= ... <= x_(n-1) their order statistics):
//   upper_median        x_(n/2)                      (integer division; a sample)
//   median              x_(n/2) if n is odd, else (x_(n/2-1) + x_(n/2)) / 2
//   upper_quantile(q)   x_(k), k = min(n-1, ceil(q n) - 1): the smallest
//                       sample with at least q n samples at or below it
//                       (Hyndman & Fan 1996, definition 1, the inverse of the
//                       empirical distribution function)
//   linear_quantile(q)  x_(i) (1-f) + x_(i+1) f, i + f = q (n-1): linear
//                       between order statistics (Hyndman & Fan definition 7,
//                       numpy's and R's default)
// The controllers take order statistics, not interpolations, so that an
// estimate is always a value that was measured; the reports interpolate.
// Selection (std::nth_element) finds an order statistic exactly, so each
// result is independent of the selection algorithm and of the input order.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <vector>

namespace balance {

// The rank of upper_quantile(q) among n >= 1 samples, for 0 < q <= 1.
inline size_t upper_quantile_rank(double q, size_t n) {
  return std::min(n - 1, static_cast<size_t>(std::ceil(q * static_cast<double>(n))) - 1);
}

// x_(k) of v[0..n), k < n; reorders v.
inline double order_statistic_in_place(double *v, size_t n, size_t k) {
  std::nth_element(v, v + k, v + n);
  return v[k];
}

// x_(k) of v[0..n), k < n; v unchanged.  For the small windows of recent
// samples (a copy on the stack up to 64 samples).
inline double order_statistic(const double *v, size_t n, size_t k) {
  constexpr size_t kStack = 64;
  if (n <= kStack) {
    double tmp[kStack];
    std::copy(v, v + n, tmp);
    return order_statistic_in_place(tmp, n, k);
  }
  std::vector<double> tmp(v, v + n);
  return order_statistic_in_place(tmp.data(), n, k);
}

inline double upper_median(const double *v, size_t n) { return order_statistic(v, n, n / 2); }
inline double upper_median_in_place(double *v, size_t n) { return order_statistic_in_place(v, n, n / 2); }
inline double upper_median_in_place(std::vector<double> &v) { return upper_median_in_place(v.data(), v.size()); }

inline double upper_quantile(const double *v, size_t n, double q) {
  return order_statistic(v, n, upper_quantile_rank(q, n));
}

// The median of v[0..n), n >= 1 (the mean of the two middle samples when n is
// even); reorders v.
inline double median_in_place(double *v, size_t n) {
  const size_t m = n / 2;
  const double hi = order_statistic_in_place(v, n, m);
  if (n % 2) return hi;
  const double lo = *std::max_element(v, v + m);  // x_(m-1): the largest below the selected rank
  return 0.5 * (lo + hi);
}

// The median of the finite samples of v; NaN when there are none.
inline double finite_median(std::vector<double> v) {
  v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return !std::isfinite(x); }), v.end());
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  return median_in_place(v.data(), v.size());
}

// linear_quantile(q) of v, 0 <= q <= 1; NaN when v is empty.
inline double linear_quantile(std::vector<double> v, double q) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(v.begin(), v.end());
  const double pos = q * static_cast<double>(v.size() - 1);
  const size_t i = static_cast<size_t>(pos);
  const double f = pos - static_cast<double>(i);
  return i + 1 < v.size() ? v[i] * (1 - f) + v[i + 1] * f : v[i];
}

// The last N items pushed (fewer before N arrived), in no order.
template <class T, size_t N>
class RecentRing {
  static_assert(N > 0, "RecentRing: at least one item");

 public:
  void push(const T &x) { v_[next_++ % N] = x; }
  void clear() { next_ = 0; }
  size_t size() const { return std::min(next_, N); }
  bool empty() const { return next_ == 0; }
  const T &operator[](size_t i) const { return v_[i]; }  // i < size()
  const T *data() const { return v_; }

 private:
  T v_[N] = {};
  size_t next_ = 0;
};

// The last N samples pushed (fewer before N arrived), in no order: what the
// controllers take their medians and quantiles of, so that one outlier (a
// stalled iteration, a late frame) moves an estimate by at most one rank.
template <size_t N>
class RecentSamples {
  static_assert(N > 0 && N <= 64, "RecentSamples: 1 to 64 samples");

 public:
  void push(double x) { r_.push(x); }
  void clear() { r_.clear(); }
  size_t size() const { return r_.size(); }
  bool empty() const { return r_.empty(); }
  // Require !empty().
  double upper_median() const { return balance::upper_median(r_.data(), size()); }
  double upper_quantile(double q) const { return balance::upper_quantile(r_.data(), size(), q); }
  double order_statistic(size_t k) const { return balance::order_statistic(r_.data(), size(), k); }

 private:
  RecentRing<double, N> r_;
};

}  // namespace balance
