// SPDX-License-Identifier: LGPL-2.1-or-later
// eval-bench's command line (GOption, with GStreamer's option group).  The
// netns link's children are started with an internal command line of their
// own (netns_roles.h, netns_role_main), which these options do not show.
#pragma once

#include <string>
#include <vector>

namespace balance::eval {

struct Options {
  std::string scale = "cpu", out = ".", only, link, calibration;
  int repeats = 1;
  int warm_up = -1;  // --warm-up: requests before pose 0; < 0: the scale's
  std::vector<std::string> datasets;
  std::vector<double> fractions;   // empty: the scale's
  std::vector<double> bandwidths;  // --bandwidths: low, mid, high link rates for every dataset; empty: derived
  // --feedback: RTCP / TWCC back to balanceenc, which starts from these
  // multiples of the link rate.  --steps: the steps scenario instead of the table.
  bool feedback = false, steps = false;
  std::vector<double> start_guesses = {4.0, 0.25};
  // --client-load N (netns): the client pinned to the last CPU beside N
  // spinning processes (cpu_hogs.h).
  int client_load = 0;
  // 40 requests at the cpu scale's T of 40-51 ms: a step of 2 s or more, so
  // that the requests 1 s after a change are half of it (steps.h).
  int step_requests = 40;
};

// 0: parsed (GStreamer initialised); otherwise the exit status (2, the
// message printed).  --help prints the options and exits 0.
int parse_options(int argc, char **argv, Options &o);

// "0.3,0.5": fractions in (0, 1]; false on anything else.
bool parse_fractions(const std::string &text, std::vector<double> &out);
// "4,0.25": positive factors below max; false on anything else.
bool parse_factors(const std::string &text, std::vector<double> &out, double max = 1e6);

}  // namespace balance::eval
