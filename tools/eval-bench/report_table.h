// SPDX-License-Identifier: LGPL-2.1-or-later
// The text report on stdout: the table (docs/results/evaluation.md explains its columns),
// each baseline sweep split by split, and Fig. 1's numbers.
#pragma once

#include <cstdio>
#include <string>
#include <vector>

#include "tools/eval-bench/fig1.h"
#include "tools/eval-bench/summary.h"

namespace balance::eval {

void print_table(std::FILE *out, const std::vector<Row> &rows, int repeats);
// One line per -best row: every split's MS-SSIM and share within T.
void print_sweeps(std::FILE *out, const std::vector<Row> &rows);
void print_fig1(std::FILE *out, const Fig1Result &fig1, const std::string &dataset);

}  // namespace balance::eval
