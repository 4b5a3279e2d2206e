// SPDX-License-Identifier: LGPL-2.1-or-later
// See interrupt_control.h for the rules.
#include "control/interrupt_control.h"

#include <cmath>

namespace balance {

const char *stop_reason_name(StopReason r) {
  switch (r) {
    case StopReason::Continue:
      return "continue";
    case StopReason::ErrorCrossing:
      return "error-crossing";
    case StopReason::HalfTime:
      return "half-time";
    case StopReason::TimeUp:
      return "time-up";
    case StopReason::AllMaxLevel:
      return "all-max-level";
    case StopReason::SourceFinal:
      return "source-final";
    case StopReason::IterationLimit:
      return "iteration-limit";
  }
  return "unknown";
}

const char *interrupt_rule_name(InterruptRule r) {
  switch (r) {
    case InterruptRule::Standard:
      return "standard";
    case InterruptRule::Bias05:
      return "bias-0.5";
    case InterruptRule::Bias2:
      return "bias-2";
    case InterruptRule::HalfTime:
      return "half-time";
  }
  return "unknown";
}

double interrupt_bias(InterruptRule r) {
  switch (r) {
    case InterruptRule::Bias05:
      return 0.5;
    case InterruptRule::Bias2:
      return 2.0;
    default:
      return 1.0;
  }
}

StopReason interrupt_decision(InterruptRule rule, const InterruptInputs &in) {
  if (in.source_final) return StopReason::SourceFinal;
  if (!in.can_advance) return StopReason::AllMaxLevel;
  if (in.iteration_limit) return StopReason::IterationLimit;
  if (!in.next_fits) return StopReason::TimeUp;
  if (rule == InterruptRule::HalfTime)
    return in.elapsed_s < 0.5 * in.target_s ? StopReason::Continue : StopReason::HalfTime;
  // Non-finite errors cannot justify more work.
  if (!std::isfinite(in.error_now) || !std::isfinite(in.error_next)) return StopReason::ErrorCrossing;
  if (in.same_alpha && in.error_now > 0.0) return StopReason::Continue;
  const double beta = interrupt_bias(rule);
  if (beta * in.error_next < in.error_now) return StopReason::Continue;
  if (std::isfinite(in.error_far) && beta * in.error_far < (1.0 - kOutlookMinGain) * in.error_now)
    return StopReason::Continue;
  return StopReason::ErrorCrossing;
}

}  // namespace balance
