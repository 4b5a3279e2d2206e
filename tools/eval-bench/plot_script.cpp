// SPDX-License-Identifier: LGPL-2.1-or-later
// See plot_script.h.
#include "tools/eval-bench/plot_script.h"

#include <glib.h>
#include <sys/wait.h>

#include <cstdio>

#ifndef EVAL_BENCH_SOURCE_ROOT
#define EVAL_BENCH_SOURCE_ROOT "."
#endif

namespace balance::eval {
namespace {

constexpr const char *kPython = "/usr/bin/python3";
// plot_results.py's exit status when matplotlib cannot be imported.
constexpr int kNoMatplotlib = 3;

}  // namespace

std::string plot_script_path() { return EVAL_BENCH_SOURCE_ROOT "/tools/plots/plot_results.py"; }

PlotOutcome draw_result_plots(const std::string &json, const std::string &out_path, const std::string &subcommand) {
  const std::string script = plot_script_path();
  if (!g_file_test(kPython, G_FILE_TEST_IS_EXECUTABLE)) {
    std::printf("plots: not drawn, no %s (the JSON is the output; apt-get install python3-matplotlib)\n", kPython);
    return PlotOutcome::unavailable;
  }
  if (!g_file_test(script.c_str(), G_FILE_TEST_EXISTS)) {
    std::printf("plots: not drawn, no plot script at %s\n", script.c_str());
    return PlotOutcome::unavailable;
  }
  const gchar *argv[] = {kPython, script.c_str(), subcommand.c_str(), json.c_str(), "--out", out_path.c_str(), nullptr};
  gchar *out = nullptr, *err = nullptr;
  gint status = 0;
  GError *e = nullptr;
  if (!g_spawn_sync(nullptr, const_cast<gchar **>(argv), nullptr, G_SPAWN_DEFAULT, nullptr, nullptr, &out, &err,
                    &status, &e)) {
    std::printf("plots: not drawn, cannot run %s: %s\n", kPython, e ? e->message : "?");
    if (e) g_error_free(e);
    return PlotOutcome::failed;
  }
  std::fputs(out ? out : "", stdout);
  const bool exited = WIFEXITED(status);
  const int code = exited ? WEXITSTATUS(status) : -1;
  PlotOutcome outcome = PlotOutcome::drawn;
  if (code == kNoMatplotlib) {
    std::printf(
        "plots: not drawn, %s has no matplotlib (apt-get install python3-matplotlib); the JSON is the "
        "output\n",
        kPython);
    outcome = PlotOutcome::unavailable;
  } else if (code != 0) {
    std::printf("plots: %s failed (status %d): %s\n", script.c_str(), code, err ? err : "");
    outcome = PlotOutcome::failed;
  }
  g_free(out);
  g_free(err);
  return outcome;
}

}  // namespace balance::eval
