// SPDX-License-Identifier: LGPL-2.1-or-later
// The figures are drawn by tools/plots/plot_results.py (matplotlib, Debian's
// python3-matplotlib) from results.json; the bench runs it at the end where
// /usr/bin/python3 has matplotlib, and says so where it has not.  /usr/bin/python3
// explicitly: a `python3` on PATH may be another interpreter without it.
#pragma once

#include <string>

namespace balance::eval {

enum class PlotOutcome { drawn, unavailable, failed };

// Runs `plot_results.py SUBCOMMAND JSON --out OUT`, printing what it says (the
// files it wrote) or why no plot was drawn.  `results`: OUT is a directory;
// `steps` (the steps scenario's steps.json): OUT is the PNG.
PlotOutcome draw_result_plots(const std::string &json, const std::string &out,
                              const std::string &subcommand = "results");

// The script's path: in the source tree this bench was built from.
std::string plot_script_path();

}  // namespace balance::eval
