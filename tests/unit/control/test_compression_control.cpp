// SPDX-License-Identifier: LGPL-2.1-or-later
// Compression control (byte budgets, size model, alpha) and interrupt rules.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "control/compression_control.h"
#include "control/interrupt_control.h"

using namespace balance;

namespace {
const double kInf = std::numeric_limits<double>::infinity();
double power_law(double alpha, double n) { return 50.0 * n * std::pow(alpha, -0.8); }
}  // namespace

TEST(ByteBudgets, FromBandwidthLatencyAndTimeLeft) {
  const LinkEstimate link{1e6, 0.01};
  ByteBudgets b = byte_budgets(0.1, 0.02, 0.005, link, 1.0);
  EXPECT_NEAR(b.now, 1e6 * 0.085, 1e-6);
  EXPECT_NEAR(b.next, 1e6 * 0.065, 1e-6);
  b = byte_budgets(0.1, 0.02, 0.005, link, 0.5);
  EXPECT_NEAR(b.now, 0.5e6 * 0.085, 1e-6);
  // Out of time, no bandwidth, unlimited bandwidth, NaN everywhere.
  b = byte_budgets(-0.5, 0.02, 0.005, link);
  EXPECT_EQ(b.now, 0.0);
  EXPECT_EQ(b.next, 0.0);
  b = byte_budgets(0.1, 0.02, 0.005, {0.0, 0.0});
  EXPECT_LT(b.now, 1.0);
  b = byte_budgets(0.1, 0.02, 0.005, {kInf, 0.0});
  EXPECT_TRUE(std::isfinite(b.now));
  EXPECT_GT(b.now, 1e11);
  b = byte_budgets(std::nan(""), std::nan(""), std::nan(""), {std::nan(""), std::nan("")}, std::nan(""));
  EXPECT_TRUE(std::isfinite(b.now) && std::isfinite(b.next));
}

TEST(SizeModel, RecoversPowerLawAndInverts) {
  SizeModel m;
  EXPECT_EQ(m.alpha_for(1000, 100), 1.0);  // no fit yet
  m.observe(0.5, power_law(0.5, 1000), 1.2, power_law(1.2, 1000), 1000);
  ASSERT_TRUE(m.valid());
  EXPECT_NEAR(m.slope(), -0.8, 1e-9);
  EXPECT_NEAR(m.predict(3.0, 1000), power_law(3.0, 1000), 1e-6 * power_law(3.0, 1000));
  EXPECT_NEAR(m.alpha_for(power_law(0.3, 1000), 1000), 0.3, 1e-9);
  // Extrapolation to a frame with more frequencies (the frame after refinement).
  EXPECT_NEAR(m.alpha_for(power_law(0.3, 4000), 4000), 0.3, 1e-9);
  // Clamped alphas.
  EXPECT_EQ(m.alpha_for(1e30, 1000), kAlphaMin);
  EXPECT_EQ(m.alpha_for(1.0, 1000), kAlphaMax);
  EXPECT_EQ(m.alpha_for(0.0, 1000), kAlphaMax);
  EXPECT_EQ(m.alpha_for(-5.0, 1000), kAlphaMax);
  EXPECT_EQ(m.alpha_for(std::nan(""), 1000), kAlphaMax);
  EXPECT_EQ(m.alpha_for(kInf, 1000), kAlphaMin);
}

TEST(SizeModel, DegenerateMeasurements) {
  SizeModel m;
  // Equal sizes: size independent of alpha (an empty frame).
  m.observe(0.5, 300, 1.5, 300, 64);
  EXPECT_EQ(m.slope(), 0.0);
  EXPECT_EQ(m.alpha_for(301, 64), kAlphaMin);
  EXPECT_EQ(m.alpha_for(299, 64), kAlphaMax);
  // Zero sizes.
  m.observe(0.5, 0, 1.5, 0, 0);
  EXPECT_TRUE(std::isfinite(m.predict(1.0, 0)));
  EXPECT_EQ(m.alpha_for(10, 0), kAlphaMin);
  // Non-monotone (bigger at the larger alpha): the prior slope is kept.
  SizeModel n;
  n.observe(0.5, power_law(0.5, 100), 1.2, power_law(1.2, 100), 100);
  n.observe(0.5, 1000, 1.2, 2000, 100);
  EXPECT_NEAR(n.slope(), -0.8, 1e-9);
  const double a = n.alpha_for(1400, 100);
  EXPECT_TRUE(a >= kAlphaMin && a <= kAlphaMax);
  // Equal alphas: prior slope, intercept through the point.
  n.observe(0.7, 5000, 0.7, 5000, 100);
  EXPECT_TRUE(std::isfinite(n.predict(2.0, 100)));
  n.observe(0.7, 5000, 0.7, 7000, 100);
  EXPECT_NEAR(n.slope(), -0.8, 1e-9);
  // Absurd sizes.
  n.observe(0.5, kInf, 1.2, std::nan(""), std::nan(""));
  EXPECT_TRUE(std::isfinite(n.predict(1.0, 10)));
  const double b = n.alpha_for(1e6, 10);
  EXPECT_TRUE(b >= kAlphaMin && b <= kAlphaMax);
  // A very steep measured slope is clamped.
  n.observe(0.5, 1e12, 1.2, 1.0, 100);
  EXPECT_GE(n.slope(), -4.0);
}

TEST(SizeModel, ProbeAlphasBracketAndStayInRange) {
  double lo, hi;
  SizeModel::probe_alphas(1.0, &lo, &hi);
  EXPECT_NEAR(lo, 1.0 / 1.6, 1e-12);
  EXPECT_NEAR(hi, 1.6, 1e-12);
  for (double a : {0.0, 0.02, 0.021, 5.0, 10.0, 1e9, std::nan("")}) {
    SizeModel::probe_alphas(a, &lo, &hi);
    EXPECT_GE(lo, kAlphaMin);
    EXPECT_LE(hi, kAlphaMax);
    EXPECT_GT(hi / lo, 2.0);
  }
}

TEST(InterruptControl, RulesAndBiasFactors) {
  InterruptInputs in;
  in.error_now = 1.0;
  in.error_next = 0.8;
  EXPECT_EQ(interrupt_decision(InterruptRule::Standard, in), StopReason::Continue);
  EXPECT_EQ(interrupt_decision(InterruptRule::Bias05, in), StopReason::Continue);
  EXPECT_EQ(interrupt_decision(InterruptRule::Bias2, in), StopReason::ErrorCrossing);
  in.error_next = 1.5;  // next iteration worse, but not twice as bad
  EXPECT_EQ(interrupt_decision(InterruptRule::Standard, in), StopReason::ErrorCrossing);
  EXPECT_EQ(interrupt_decision(InterruptRule::Bias05, in), StopReason::Continue);
  in.error_next = 2.5;
  EXPECT_EQ(interrupt_decision(InterruptRule::Bias05, in), StopReason::ErrorCrossing);
  in.error_next = 0.4;  // more than halved
  EXPECT_EQ(interrupt_decision(InterruptRule::Bias2, in), StopReason::Continue);
  in.error_next = in.error_now;  // equal: stop (strict inequality)
  EXPECT_EQ(interrupt_decision(InterruptRule::Standard, in), StopReason::ErrorCrossing);
  in.error_now = in.error_next = 0.0;  // nothing to gain
  EXPECT_EQ(interrupt_decision(InterruptRule::Standard, in), StopReason::ErrorCrossing);
  in.error_now = std::nan("");
  EXPECT_EQ(interrupt_decision(InterruptRule::Standard, in), StopReason::ErrorCrossing);

  InterruptInputs h;
  h.target_s = 0.15;
  h.elapsed_s = 0.07;
  h.error_next = 100;  // ignored by the half-time rule
  EXPECT_EQ(interrupt_decision(InterruptRule::HalfTime, h), StopReason::Continue);
  h.elapsed_s = 0.075;
  EXPECT_EQ(interrupt_decision(InterruptRule::HalfTime, h), StopReason::HalfTime);
  EXPECT_EQ(interrupt_bias(InterruptRule::Bias05), 0.5);
  EXPECT_EQ(interrupt_bias(InterruptRule::Bias2), 2.0);
}

// At an alpha no coarser than now's the error rules continue while there is
// any error to gain; the hard stops, non-finite errors, the half-time rule
// and an empty frame still stop.
TEST(InterruptControl, SameAlphaKeepsRefining) {
  InterruptInputs in;
  in.error_now = 0.25;
  in.error_next = 0.26;  // the model's floor noise: no predicted gain
  EXPECT_EQ(interrupt_decision(InterruptRule::Standard, in), StopReason::ErrorCrossing);
  in.same_alpha = true;
  for (auto rule : {InterruptRule::Standard, InterruptRule::Bias05, InterruptRule::Bias2})
    EXPECT_EQ(interrupt_decision(rule, in), StopReason::Continue);
  InterruptInputs late = in;
  late.next_fits = false;
  EXPECT_EQ(interrupt_decision(InterruptRule::Standard, late), StopReason::TimeUp);
  InterruptInputs empty = in;
  empty.error_now = empty.error_next = 0.0;
  EXPECT_EQ(interrupt_decision(InterruptRule::Standard, empty), StopReason::ErrorCrossing);
  InterruptInputs broken = in;
  broken.error_next = std::nan("");
  EXPECT_EQ(interrupt_decision(InterruptRule::Standard, broken), StopReason::ErrorCrossing);
  InterruptInputs half = in;
  half.elapsed_s = 0.9 * half.target_s;
  EXPECT_EQ(interrupt_decision(InterruptRule::HalfTime, half), StopReason::HalfTime);
}

TEST(InterruptControl, HardStopsComeFirst) {
  InterruptInputs in;
  in.error_now = 10.0;
  in.error_next = 1.0;
  for (auto rule : {InterruptRule::Standard, InterruptRule::Bias05, InterruptRule::Bias2, InterruptRule::HalfTime}) {
    InterruptInputs a = in;
    a.next_fits = false;
    EXPECT_EQ(interrupt_decision(rule, a), StopReason::TimeUp);
    a.iteration_limit = true;
    EXPECT_EQ(interrupt_decision(rule, a), StopReason::IterationLimit);
    a.can_advance = false;
    EXPECT_EQ(interrupt_decision(rule, a), StopReason::AllMaxLevel);
    a.source_final = true;
    EXPECT_EQ(interrupt_decision(rule, a), StopReason::SourceFinal);
  }
  EXPECT_STREQ(stop_reason_name(StopReason::TimeUp), "time-up");
  EXPECT_STREQ(interrupt_rule_name(InterruptRule::Bias05), "bias-0.5");
}
