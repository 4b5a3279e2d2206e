// SPDX-License-Identifier: LGPL-2.1-or-later
// Ridge (Tikhonov) regression of a cubic polynomial in two variables.
//
// Model (Frey, Sadlo, Ertl: "Balanced Sampling and Compression for Remote
// Visualization", sec. 4): a block's error sigma_r is predicted from
// x = sigma_l and y = sigma_{l-1} by a full degree-3 polynomial, 10 terms,
//
//   p(u, v) = c0 + c1 u + c2 v + c3 u^2 + c4 u v + c5 v^2
//               + c6 u^3 + c7 u^2 v + c8 u v^2 + c9 v^3,
//
// where u, v are x, y mapped affinely onto [-1, 1] by the training range of
// each variable (u = (clamp(x, lo, hi) - mid) / half).  The rows of the
// pseudo-Vandermonde matrix V are the 10 terms of each training sample, so
// every column lies in [-1, 1]: this column scaling is what keeps the
// Gram matrix G = V^T V well conditioned although sigma values span several
// orders of magnitude (a raw cubic in x ~ 100 has columns ~ 1e6).
//
// Ridge solution: c = argmin ||V c - t||^2 + lambda ||P c||^2, with P the
// identity without the intercept (the constant term is not shrunk, so a
// constant target is reproduced exactly), i.e. (G + lambda P) c = V^T t.
// lambda = lambda_rel * trace(G) / 10, so the penalty is relative to the
// data's own scale and independent of the sample count.  The 10x10 system is
// solved through the SVD of the symmetric positive definite G + lambda P
// (Eigen::JacobiSVD; singular values = eigenvalues); its condition number
// (largest / smallest singular value) is reported, and if it exceeds
// kMaxCondition lambda is raised tenfold until it does not.  This is the
// same solution as the SVD of the augmented system [V; sqrt(lambda) P],
// without ever storing V: G and V^T t can be accumulated sample by sample.
//
// Evaluation outside the training range clamps each variable to its range
// first, so a prediction is always a value the polynomial takes on the
// (bounded) training box: finite for any input, NaN and infinities included.
#pragma once

#include <Eigen/Dense>
#include <array>
#include <cstddef>

namespace balance {

constexpr int kCubicTerms = 10;
// Beyond this the fit is considered ill-conditioned and lambda is raised.
constexpr double kMaxCondition = 1e10;

using CubicCoefs = std::array<double, kCubicTerms>;
using Gram = Eigen::Matrix<double, kCubicTerms, kCubicTerms>;
using GramRhs = Eigen::Matrix<double, kCubicTerms, 1>;

// Affine map of one variable's training range [lo, hi] onto [-1, 1].
struct AxisRange {
  double lo = 0.0, hi = 0.0;
  // Clamped and normalized value; NaN maps to lo, +-inf to hi / lo.
  double normalize(double value) const;
};

// The 10 monomials of (u, v) in the order given above.
void cubic_terms(double u, double v, double out[kCubicTerms]);

// One fitted cubic together with the ranges its inputs were normalized by.
struct CubicFit {
  CubicCoefs coef{};
  // Value at raw (x, y): inputs clamped to the ranges, result not clamped.
  double eval(const AxisRange &rx, const AxisRange &ry, double x, double y) const;
};

struct RidgeSolution {
  CubicCoefs coef{};
  double lambda = 0.0;     // the penalty actually used
  double condition = 1.0;  // cond(G + lambda P) at that penalty
};

// Solves (G + lambda P) c = rhs as described above.  Throws
// std::invalid_argument for a non-finite system or lambda_rel < 0, and
// std::runtime_error if no penalty up to 1e12 * trace makes it solvable.
RidgeSolution ridge_solve(const Gram &gram, const GramRhs &rhs, double lambda_rel);

}  // namespace balance
