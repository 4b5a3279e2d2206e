// SPDX-License-Identifier: LGPL-2.1-or-later
// See cubic_ridge.h for the math.
#include "control/cubic_ridge.h"

// GCC 12 reports -Wmaybe-uninitialized inside Eigen's fixed-size SVD kernels
// (a known false positive of its inliner); the values are all written first.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif

#include <cmath>
#include <stdexcept>

namespace balance {

double AxisRange::normalize(double value) const {
  if (std::isnan(value)) value = lo;
  if (value < lo) value = lo;
  if (value > hi) value = hi;
  const double half = 0.5 * (hi - lo);
  // A degenerate (constant) range maps everything onto 0: the polynomial's
  // terms in this variable vanish and ridge sends their coefficients to 0.
  if (!(half > 0.0)) return 0.0;
  const double mid = 0.5 * (hi + lo);
  return (value - mid) / half;
}

void cubic_terms(double u, double v, double out[kCubicTerms]) {
  out[0] = 1.0;
  out[1] = u;
  out[2] = v;
  out[3] = u * u;
  out[4] = u * v;
  out[5] = v * v;
  out[6] = u * u * u;
  out[7] = u * u * v;
  out[8] = u * v * v;
  out[9] = v * v * v;
}

double CubicFit::eval(const AxisRange &rx, const AxisRange &ry, double x, double y) const {
  double t[kCubicTerms];
  cubic_terms(rx.normalize(x), ry.normalize(y), t);
  double s = 0.0;
  for (int i = 0; i < kCubicTerms; ++i) s += coef[i] * t[i];
  return s;
}

RidgeSolution ridge_solve(const Gram &gram, const GramRhs &rhs, double lambda_rel) {
  if (!(lambda_rel >= 0.0) || !std::isfinite(lambda_rel))
    throw std::invalid_argument("ridge_solve: lambda_rel must be a finite value >= 0");
  if (!gram.allFinite() || !rhs.allFinite())
    throw std::invalid_argument("ridge_solve: non-finite Gram matrix or right-hand side");

  const double trace = gram.trace();
  // An all-zero system (no samples) still has a unique ridge answer: zero.
  const double scale = trace > 0.0 ? trace / kCubicTerms : 1.0;
  double lambda = lambda_rel * scale;
  // Even lambda_rel = 0 needs some floor to make the intercept-free part
  // definite when a variable is constant; 1e-14 of the scale is far below
  // any effect on a well-posed fit.
  if (lambda < 1e-14 * scale) lambda = 1e-14 * scale;

  for (int attempt = 0; attempt < 32; ++attempt) {
    Gram a = gram;
    for (int i = 1; i < kCubicTerms; ++i) a(i, i) += lambda;
    // The intercept is unpenalized; with no samples its row is zero, so give
    // it the same tiny floor (the answer is then 0, as it should be).
    if (!(a(0, 0) > 0.0)) a(0, 0) += lambda;
    // For a symmetric positive definite matrix the singular values are the
    // eigenvalues; one-sided Jacobi SVD is the most accurate choice at 10x10.
    Eigen::JacobiSVD<Gram> svd(a, Eigen::ComputeFullU | Eigen::ComputeFullV);
    const auto &ev = svd.singularValues();
    const double emin = ev.minCoeff(), emax = ev.maxCoeff();
    const double condition = emin > 0.0 ? emax / emin : INFINITY;
    if (condition <= kMaxCondition) {
      GramRhs proj = svd.matrixU().transpose() * rhs;
      for (int i = 0; i < kCubicTerms; ++i) proj(i) /= ev(i);
      GramRhs c = svd.matrixV() * proj;
      if (c.allFinite()) {
        RidgeSolution sol;
        for (int i = 0; i < kCubicTerms; ++i) sol.coef[i] = c(i);
        sol.lambda = lambda;
        sol.condition = condition;
        return sol;
      }
    }
    lambda *= 10.0;
    if (lambda > 1e12 * scale) break;
  }
  throw std::runtime_error("ridge_solve: system stays ill-conditioned for every penalty");
}

}  // namespace balance
