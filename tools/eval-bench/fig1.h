// SPDX-License-Identifier: LGPL-2.1-or-later
// Fig. 1 of the paper for one frame of the adaptive configuration: per
// iteration, the controller's predicted error of sending now (E_now, sigma_r)
// and after the next iteration (E_next, sigma_r->), and the measured errors.
//
// Predictions: the controller's own numbers, from balanceenc's
// "balanceenc-iteration" element message (property post-iterations), one per
// decision.  Measured: the iteration buffers entering
// balanceenc (a pad probe), analysed by the codec at their block levels; per
// block the luma sigma of control/block_deviation.h against the level-7
// reference, quantized at the alpha of the decision, RMS over the blocks (the
// model's unit, E_now's definition in control/frame_controller.cpp):
//   measured_now(i)  = RMS_b sigma_q(W_i,b, W_7,b, alpha_i)
//   measured_next(i) = RMS_b sigma_q(W_i+1,b, W_7,b, alpha->_i)   (none after the stop)
//   unquantized(i)   = RMS_b sigma(W_i,b, W_7,b)
// The series go into results.json ("fig1", report_json.h), from which
// tools/plots/plot_results.py draws fig1-errors.png.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace balance::eval {

struct Fig1Iteration {
  unsigned iteration = 0;
  std::string decision;  // the stop reason logged ("continue" while refining)
  double predicted_now = 0, predicted_next = 0, alpha = 0, alpha_next = 0;
  double measured_now = 0, measured_next = 0, unquantized = 0;  // NaN where no image
};

struct Fig1Result {
  std::vector<Fig1Iteration> iterations;
  unsigned long long request = 0;
  int sent_iteration = -1;  // the iteration whose image was sent (the controller stopped)
  std::string stop_reason, error;
};

// Runs `pipeline` (volraysrc name=src ... ! balanceenc name=enc ... ! fakesink),
// waits for the warm-up frame, requests `azimuth` and records that request's
// iterations against `ref_rgba` (w x h RGBA, the level-7 render of that pose).
Fig1Result record_fig1(const std::string &pipeline, double latency_s, double azimuth, const uint8_t *ref_rgba, int w,
                       int h);

}  // namespace balance::eval
