// SPDX-License-Identifier: LGPL-2.1-or-later
// Interrupt control (paper, sec. 3, Alg. 1 lines 8-13): keep refining, or
// stop and send.
//
// E_now  = predicted frame error if the frame is sent now with alpha,
// E_next = predicted frame error after the next iteration, sent with its
//          (larger) alpha->.
// Both are root mean squares of the per-block predictions of the error
// model (error_model.h) over all blocks, E = sqrt(mean_b sigma_b^2): the
// standard deviation of the whole frame's frequencies from the reference,
// each block counting by its 64 frequencies.
//
// Rules (Tab. 5c of the paper names each by its stopping condition,
// "beta sigma_r < sigma_r->"):
//   Standard  continue while     E_next < E_now          (beta = 1)
//   Bias05    continue while 0.5 E_next < E_now          (beta = 0.5)
//   Bias2     continue while   2 E_next < E_now          (beta = 2)
//   HalfTime  continue while  t < 0.5 t-bar              (errors ignored)
// i.e. the bias factor beta multiplies the predicted error after the next
// iteration, and refinement continues while beta E_next < E_now.  With
// beta = 0.5 refinement goes on until the next iteration would make the
// frame twice as bad, so it renders longer; with beta = 2 it stops unless
// the next iteration halves the error, so it renders less.  This is the
// direction the paper measured (Tab. 5c at 2 MB/s: render time 0.118 s for
// "0.5 sigma_r < sigma_r->", 0.083 s standard, 0.024 s for "2 sigma_r <
// sigma_r->"; its text: the 0.5 variant "forc[es] a relatively high ratio of
// render time" and exceeds the latency at low bandwidth).  The paper's
// prose around Fig. 1 states the two variants the other way round once, and
// its Alg. 1 line 10 swaps sigma_r and sigma_r->; we follow the measurements.
//
// The outlook (refinement_outlook.h).  The one-step comparison is a hill
// climb that stops at the first plateau of the error curve.  Where it would
// stop, the controller asks the outlook for E_far, the lowest error predicted
// for any later state the time left can reach, and the rule continues while
//   beta E_next < E_now   or   beta E_far < (1 - kOutlookMinGain) E_now,
// so a frame stops on an error crossing only where more refinement cannot pay
// off: no reachable state beats sending now by more than 1 %, e.g. when the
// frame is at its quantization floor.  Without an outlook (E_far NaN: not
// asked, or no size fit yet) the rule is the paper's.
//
// At the same alpha.  Where the next iteration's frame still fits at an
// alpha no coarser than now's (the link does not make refinement cost
// quantization), and E_now > 0 (an empty frame has nothing to gain), the
// error rules continue: more samples only bring blocks
// closer to the direct render, and at the quantization floor the
// predicted E_next and E_now differ by less than the model's error there
// (at 256x150 the frame shown differs from the reference by 2.3-2.9x E there,
// docs/results/error-model-fit.md).
// Stopped on that crossing, 1024x600 frames left 10-15 ms of T unused at
// alpha 0.02 and read MS-SSIM 0.9906 where q90, rendering to its time-up,
// read 0.9935 (docs/results/evaluation.md).  HalfTime keeps its own rule.
//
// Hard stops, for every rule, checked first:
//   SourceFinal   the renderer says this iteration is the last,
//   AllMaxLevel   no block can advance,
//   TimeUp        the frame after the next iteration cannot be sent in time
//                 even at the largest alpha allowed (10, or the fixed alpha),
//   IterationLimit a safety cap on iterations per frame (no stall on a clock
//                 that does not advance).
#pragma once

#include <cmath>

namespace balance {

enum class InterruptRule { Standard, Bias05, Bias2, HalfTime };

enum class StopReason {
  Continue,
  ErrorCrossing,
  HalfTime,
  TimeUp,
  AllMaxLevel,
  SourceFinal,
  IterationLimit,
};

const char *stop_reason_name(StopReason reason);
const char *interrupt_rule_name(InterruptRule rule);
// The bias factor beta of a rule (1 for Standard and HalfTime).
double interrupt_bias(InterruptRule rule);

// The least gain over sending now for which the outlook keeps refining.
constexpr double kOutlookMinGain = 0.01;

struct InterruptInputs {
  double error_now = 0.0;   // E_now
  double error_next = 0.0;  // E_next
  double error_far = NAN;   // E_far, the outlook's best (NaN: none)
  double elapsed_s = 0.0;   // t since the frame request
  double target_s = 0.15;   // t-bar
  bool source_final = false;
  bool can_advance = true;  // some block is below level 7
  bool next_fits = true;    // the next iteration's frame can still be sent in time
  bool iteration_limit = false;
  // The next iteration's frame goes out at an alpha no coarser than now's:
  // refining costs no quantization (see the rule above).
  bool same_alpha = false;
};

StopReason interrupt_decision(InterruptRule rule, const InterruptInputs &in);

}  // namespace balance
