// SPDX-License-Identifier: LGPL-2.1-or-later
// eval-bench's command line (options.h).
#include "tools/eval-bench/options.h"

#include <gst/gst.h>

#include <cstdio>
#include <cstdlib>
#include <sstream>

#include "tools/common/tool_options.h"
#include "tools/eval-bench/scales.h"

namespace balance::eval {

namespace {

const char *kDescription =
    "--link shaper|netns|auto: in-process balanceshaper, or tc tbf between two network namespaces\n"
    "(root); auto (the default; quick and cpu1024: shaper) takes netns where it works.\n"
    "--only A,B: configurations whose name contains A or B.  Exit status 77: --link netns asked for\n"
    "but unavailable.\n"
    "--calibration FILE: full-render times per dataset and frame size (T and the bandwidths of the\n"
    "derived scales follow from them); read if present, entries it lacks are measured and added.\n"
    "--warm-up N: unscored requests along the orbit before pose 0 (cpu and paper: 5, others: 0).\n"
    "--repeat N: the whole table N times, interleaved; the table shows medians of the per-repetition\n"
    "means.  --frame-time-fractions: the splits of T the x264-best / jpeg-best rows sweep\n"
    "(volraysrc's frame-time as a fraction of T; default 0.3,0.4,...,0.9, cpu1024: 0.4,0.5,...,0.8).\n"
    "Writes DIR/results.json (created if missing) and, where /usr/bin/python3 has matplotlib, the\n"
    "plots of tools/plots/plot_results.py: DIR/quality-vs-bandwidth.png, quality-vs-latency.png,\n"
    "fig1-errors.png.\n"
    "--client-load N (netns): the client pinned to the last CPU, beside N processes that spin there\n"
    "  at nice 0 during each run (the server unpinned): a viewer's machine with other work on it.\n"
    "--feedback (netns): an RTP session with RTCP and TWCC back to balanceenc, whose bandwidth\n"
    "property starts at F x the link rate, one row per F (default 4,0.25); x264 still gets the rate.\n"
    "--steps (netns, with feedback): instead of the table, one run per method while tc tbf's rate\n"
    "steps high, low, middle, 10 % of high, high, N requests per step (default 40), on the first\n"
    "dataset (or those given); writes DIR/steps.json and DIR/steps.png.\n"
    "--bandwidths LOW,MID,HIGH: the three link rates (bytes/s; tbf's rate over netns) for every\n"
    "dataset instead of the scale's (which follow the paper's bytes per pixel and frame), e.g. to\n"
    "measure the estimate at 4 and 20 MB/s.";

// --dataset and the bare VOLUME arguments, in the order given.
gboolean add_dataset(const gchar *, const gchar *value, gpointer data, GError **) {
  static_cast<Options *>(data)->datasets.push_back(value);
  return TRUE;
}

// --quick and --scale: the last given counts.
gboolean set_scale(const gchar *name, const gchar *value, gpointer data, GError **) {
  static_cast<Options *>(data)->scale = g_str_equal(name, "--quick") ? "quick" : value;
  return TRUE;
}

}  // namespace

bool parse_fractions(const std::string &text, std::vector<double> &out) {
  out.clear();
  std::istringstream in(text);
  for (std::string part; std::getline(in, part, ',');) {
    char *end = nullptr;
    const double f = std::strtod(part.c_str(), &end);
    if (part.empty() || *end != 0 || !(f > 0 && f <= 1)) return false;
    out.push_back(f);
  }
  return !out.empty();
}

bool parse_factors(const std::string &text, std::vector<double> &out, double max) {
  out.clear();
  std::istringstream in(text);
  for (std::string part; std::getline(in, part, ',');) {
    char *end = nullptr;
    const double f = std::strtod(part.c_str(), &end);
    if (part.empty() || *end != 0 || !(f > 0 && f < max)) return false;
    out.push_back(f);
  }
  return !out.empty();
}

int parse_options(int argc, char **argv, Options &o) {
  gboolean feedback = FALSE, steps = FALSE;
  gchar *out = nullptr, *only = nullptr, *link = nullptr, *calibration = nullptr, *fractions = nullptr,
        *start_guess = nullptr, *bandwidths = nullptr;
  gint repeats = o.repeats, step_requests = o.step_requests, warm_up = o.warm_up, client_load = o.client_load;
  const std::string scale_help = "the scale: " + scale_names() + " (default cpu)";
  const GOptionEntry entries[] = {
      {"quick", 0, G_OPTION_FLAG_NO_ARG, G_OPTION_ARG_CALLBACK, reinterpret_cast<gpointer>(set_scale),
       "the quick scale (the CI smoke test)", nullptr},
      {"scale", 0, 0, G_OPTION_ARG_CALLBACK, reinterpret_cast<gpointer>(set_scale), scale_help.c_str(), "NAME"},
      {"link", 0, 0, G_OPTION_ARG_STRING, &link, "shaper, netns or auto (default)", "LINK"},
      {"out", 0, 0, G_OPTION_ARG_FILENAME, &out, "the output directory (default .)", "DIR"},
      {"dataset", 0, 0, G_OPTION_ARG_CALLBACK, reinterpret_cast<gpointer>(add_dataset),
       "a dataset or volume file instead of the scale's (repeatable)", "NAME"},
      {"only", 0, 0, G_OPTION_ARG_STRING, &only, "configurations whose name contains one of these", "A[,B...]"},
      {"calibration", 0, 0, G_OPTION_ARG_FILENAME, &calibration, "full-render times, read and completed", "FILE"},
      {"repeat", 0, 0, G_OPTION_ARG_INT, &repeats, "the whole table N times, interleaved (1..100)", "N"},
      {"warm-up", 0, 0, G_OPTION_ARG_INT, &warm_up, "unscored requests before pose 0 (default: the scale's)", "N"},
      {"frame-time-fractions", 0, 0, G_OPTION_ARG_STRING, &fractions, "the splits of T the -best rows sweep",
       "F,F,..."},
      {"feedback", 0, 0, G_OPTION_ARG_NONE, &feedback, "RTCP / TWCC back to balanceenc (netns)", nullptr},
      {"start-guess", 0, 0, G_OPTION_ARG_STRING, &start_guess,
       "with --feedback: balanceenc's start bandwidth as multiples of the link rate", "F,F,..."},
      {"steps", 0, 0, G_OPTION_ARG_NONE, &steps, "the steps scenario instead of the table (netns)", nullptr},
      {"step-requests", 0, 0, G_OPTION_ARG_INT, &step_requests, "with --steps: requests per step (default 40)", "N"},
      {"client-load", 0, 0, G_OPTION_ARG_INT, &client_load,
       "netns: the client pinned to the last CPU beside N spinning processes (0..16)", "N"},
      {"bandwidths", 0, 0, G_OPTION_ARG_STRING, &bandwidths, "the three link rates in bytes/s for every dataset",
       "LOW,MID,HIGH"},
      {G_OPTION_REMAINING, 0, 0, G_OPTION_ARG_CALLBACK, reinterpret_cast<gpointer>(add_dataset), nullptr,
       "[VOLUME...]"},
      {nullptr, 0, 0, G_OPTION_ARG_NONE, nullptr, nullptr, nullptr}};
  GOptionGroup *group = g_option_group_new("eval-bench", "eval-bench options", "eval-bench's options", &o, nullptr);
  g_option_group_add_entries(group, entries);
  std::string error;
  const bool parsed =
      parse_tool_options(argc, argv, "- Table 5 of the paper on a shaped link", nullptr, kDescription, &error, group);
  struct Free {
    gchar **s[7];
    ~Free() {
      for (gchar **p : s) g_free(*p);
    }
  } free_them{{&out, &only, &link, &calibration, &fractions, &start_guess, &bandwidths}};
  if (!parsed) {
    std::fprintf(stderr, "eval-bench: %s (see --help)\n", error.c_str());
    return 2;
  }
  if (out) o.out = out;
  if (only) o.only = only;
  if (link) o.link = link;
  if (calibration) o.calibration = calibration;
  o.repeats = repeats;
  o.warm_up = warm_up;
  o.step_requests = step_requests;
  o.feedback = feedback;
  o.client_load = client_load;
  o.steps = steps;
  if (fractions && !parse_fractions(fractions, o.fractions)) {
    std::fprintf(stderr, "eval-bench: --frame-time-fractions wants fractions in (0, 1], comma-separated\n");
    return 2;
  }
  if (start_guess && !parse_factors(start_guess, o.start_guesses)) {
    std::fprintf(stderr, "eval-bench: --start-guess wants positive factors, comma-separated\n");
    return 2;
  }
  if (bandwidths) {
    if (!parse_factors(bandwidths, o.bandwidths, 1e12) || o.bandwidths.size() != 3) {
      std::fprintf(stderr, "eval-bench: --bandwidths wants three rates in bytes/s, comma-separated\n");
      return 2;
    }
    for (double b : o.bandwidths)
      if (b < 1000) {
        std::fprintf(stderr, "eval-bench: --bandwidths: %g B/s is below the link's 1000 B/s\n", b);
        return 2;
      }
  }
  for (const std::string &d : o.datasets)
    if (!d.empty() && d[0] == '-') {
      std::fprintf(stderr, "eval-bench: unknown option %s (see --help)\n", d.c_str());
      return 2;
    }
  if (o.repeats < 1 || o.repeats > 100) {
    std::fprintf(stderr, "eval-bench: --repeat wants 1..100\n");
    return 2;
  }
  if (o.warm_up < -1 || o.warm_up > 100) {
    std::fprintf(stderr, "eval-bench: --warm-up wants 0..100\n");
    return 2;
  }
  if (o.step_requests < 0 || (o.steps && o.step_requests < 1)) {
    std::fprintf(stderr, "eval-bench: --step-requests wants a positive count\n");
    return 2;
  }
  if (o.client_load < 0 || o.client_load > 16) {
    std::fprintf(stderr, "eval-bench: --client-load wants 0..16 processes\n");
    return 2;
  }
  // Feedback travels over the RTP session of the netns link; the in-process link has none.
  if ((o.feedback || o.steps) && o.link == "shaper") {
    std::fprintf(stderr, "eval-bench: --feedback and --steps need --link netns\n");
    return 2;
  }
  return 0;
}

}  // namespace balance::eval
