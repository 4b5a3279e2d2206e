// SPDX-License-Identifier: LGPL-2.1-or-later
// state-cycles: NULL -> PLAYING -> NULL, N times (default 100), on every
// element the project's plugins register (balance, volray, balanceeval), for a leak checker
// to watch: built with -Db_sanitize=address, LeakSanitizer reports what is
// left at exit (tools/soak/lsan.supp holds the suppressions of GLib's,
// GStreamer's and Mesa's one-time allocations); or under valgrind.
//
// Per element factory of the plugins:
//   alone    the element by itself, no pads linked, cycled N times;
//   chain    the element in a small working pipeline (a recipe below: a
//            source, what it needs upstream, a fakesink), cycled N times, each
//            time in PLAYING until a buffer has reached the sink (at most
//            --wait seconds), so the streaming code runs and is torn down.
// A factory without a recipe fails the run (a new element must get one).
// At the end every object is released and gst_deinit() runs, so what the
// leak checker sees is what the elements kept.
//
// Exit status: 0 when every cycle reached PLAYING (and a buffer in the chain
// runs), 1 otherwise, 2 on bad options.
//   usage: state-cycles [--cycles N] [--wait S] [--only FACTORY]
#include <gst/gst.h>

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <string>
#include <vector>

#include "tools/common/cli.h"
#include "tools/common/plugin_find.h"

namespace {

const char *kRaw = "video/x-raw,format=RGBA,width=32,height=24,framerate=30/1";

// The pipeline each element is cycled in (the element under test is named t).
std::map<std::string, std::string> recipes() {
  const std::string test_src = std::string("videotestsrc pattern=ball ! ") + kRaw;
  const std::string vol_src = std::string("volraysrc dataset-size=8 frame-time=0 ! ") + kRaw;
  return {
      {"volraysrc", "volraysrc name=t dataset-size=8 frame-time=0 ! " + std::string(kRaw) + " ! fakesink name=sink"},
      {"volraynav", vol_src + " ! volraynav name=t ! fakesink name=sink"},
      // Under volraysrc: the steering controller and the error model run.
      {"balanceenc", vol_src + " ! balanceenc name=t ! fakesink name=sink"},
      {"balancedec", test_src + " ! balanceenc quality=80 ! balancedec name=t ! fakesink name=sink"},
      {"rtpbalancepay", test_src + " ! balanceenc quality=80 ! rtpbalancepay name=t mtu=300 ! fakesink name=sink"},
      {"rtpbalancedepay", test_src + " ! balanceenc quality=80 ! rtpbalancepay mtu=300 ! rtpbalancedepay name=t "
                                     "! balancedec ! fakesink name=sink"},
      {"balanceshaper", test_src + " ! balanceenc quality=80 ! rtpbalancepay ! balanceshaper name=t rate=1000000 "
                                   "delay=1000000 ! fakesink name=sink"},
  };
}

std::atomic<int> g_handoffs{0};

void on_handoff(GstElement *, GstBuffer *, GstPad *, gpointer) { ++g_handoffs; }

bool wait_state(GstElement *e, GstState want, double seconds) {
  GstState cur = GST_STATE_VOID_PENDING, pending = GST_STATE_VOID_PENDING;
  const GstStateChangeReturn r =
      gst_element_get_state(e, &cur, &pending, static_cast<GstClockTime>(seconds * GST_SECOND));
  return r != GST_STATE_CHANGE_FAILURE && cur == want;
}

// An ERROR on the bus, printed; true if there was one.
bool bus_error(GstElement *pipe) {
  GstBus *bus = gst_element_get_bus(pipe);
  bool error = false;
  while (GstMessage *m = gst_bus_pop_filtered(bus, GST_MESSAGE_ERROR)) {
    GError *err = nullptr;
    gchar *dbg = nullptr;
    gst_message_parse_error(m, &err, &dbg);
    std::fprintf(stderr, "state-cycles: error from %s: %s\n", GST_OBJECT_NAME(GST_MESSAGE_SRC(m)), err->message);
    g_error_free(err);
    g_free(dbg);
    gst_message_unref(m);
    error = true;
  }
  gst_object_unref(bus);
  return error;
}

bool cycle_alone(const std::string &factory, int cycles) {
  GstElement *e = gst_element_factory_make(factory.c_str(), nullptr);
  if (!e) {
    std::fprintf(stderr, "state-cycles: cannot make %s\n", factory.c_str());
    return false;
  }
  gst_object_ref_sink(e);
  int ok = 0;
  for (int i = 0; i < cycles; ++i) {
    // Alone, a source cannot preroll (nothing to push into): ASYNC or
    // NO_PREROLL are fine; only FAILURE counts.
    const GstStateChangeReturn r = gst_element_set_state(e, GST_STATE_PLAYING);
    ok += r != GST_STATE_CHANGE_FAILURE;
    gst_element_set_state(e, GST_STATE_NULL);
  }
  gst_object_unref(e);
  std::printf("  %-16s alone: %d of %d cycles reached PLAYING\n", factory.c_str(), ok, cycles);
  return ok == cycles;
}

bool cycle_chain(const std::string &factory, const std::string &desc, int cycles, double wait) {
  GError *err = nullptr;
  GstElement *pipe = gst_parse_launch(desc.c_str(), &err);
  if (!pipe) {
    std::fprintf(stderr, "state-cycles: %s: %s\n", desc.c_str(), err ? err->message : "?");
    if (err) g_error_free(err);
    return false;
  }
  GstElement *sink = gst_bin_get_by_name(GST_BIN(pipe), "sink");
  g_object_set(sink, "signal-handoffs", TRUE, "sync", FALSE, nullptr);
  g_signal_connect(sink, "handoff", G_CALLBACK(on_handoff), nullptr);
  int playing = 0, flowed = 0;
  bool error = false;
  for (int i = 0; i < cycles && !error; ++i) {
    g_handoffs = 0;
    if (gst_element_set_state(pipe, GST_STATE_PLAYING) != GST_STATE_CHANGE_FAILURE &&
        wait_state(pipe, GST_STATE_PLAYING, wait))
      ++playing;
    const gint64 end = g_get_monotonic_time() + static_cast<gint64>(wait * 1e6);
    while (g_handoffs.load() == 0 && g_get_monotonic_time() < end) g_usleep(2000);
    flowed += g_handoffs.load() > 0;
    gst_element_set_state(pipe, GST_STATE_NULL);
    error = bus_error(pipe);
  }
  gst_object_unref(sink);
  gst_object_unref(pipe);
  std::printf("  %-16s chain: %d of %d cycles reached PLAYING, %d had a buffer at the sink%s\n", factory.c_str(),
              playing, cycles, flowed, error ? " (ERROR)" : "");
  return playing == cycles && flowed == cycles && !error;
}

// On stdout for --help (exit 0), else on stderr (exit 2).
int usage(std::FILE *to = stderr) {
  std::fprintf(to, "usage: state-cycles [--cycles N] [--wait S] [--only FACTORY]\n");
  return to == stdout ? 0 : 2;
}

}  // namespace

int main(int argc, char **argv) {
  if (balance::help_asked(argc, argv)) return usage(stdout);
  int cycles = 100;
  double wait = 10.0;
  std::string only;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--cycles" && i + 1 < argc)
      cycles = std::atoi(argv[++i]);
    else if (a == "--wait" && i + 1 < argc)
      wait = std::atof(argv[++i]);
    else if (a == "--only" && i + 1 < argc)
      only = argv[++i];
    else
      return usage();
  }
  if (cycles < 1 || !(wait > 0)) return usage();
  std::setvbuf(stdout, nullptr, _IOLBF, 0);  // progress visible in a log
  gst_init(&argc, &argv);
  if (!balance::find_project_plugin("state-cycles")) return 1;
  bool all_ok = true;
  {
    std::vector<std::string> factories;
    for (const char *name : {"balance", "volray", "balanceeval"}) {
      GstPlugin *plugin = gst_registry_find_plugin(gst_registry_get(), name);
      if (!plugin) {
        std::fprintf(stderr, "state-cycles: the %s plugin is not on GST_PLUGIN_PATH\n", name);
        return 1;
      }
      GList *features = gst_registry_get_feature_list_by_plugin(gst_registry_get(), name);
      for (GList *l = features; l; l = l->next)
        if (GST_IS_ELEMENT_FACTORY(l->data)) factories.push_back(GST_OBJECT_NAME(l->data));
      gst_plugin_feature_list_free(features);
      gst_object_unref(plugin);
    }
    const auto rec = recipes();
    std::printf("state-cycles: %zu elements in the project's plugins, %d cycles each\n", factories.size(), cycles);
    for (const std::string &f : factories) {
      if (!only.empty() && f != only) continue;
      all_ok &= cycle_alone(f, cycles);
      const auto it = rec.find(f);
      if (it == rec.end()) {
        std::printf("  %-16s chain: no recipe (add one to tools/soak/state_cycles.cpp)\n", f.c_str());
        all_ok = false;
        continue;
      }
      all_ok &= cycle_chain(f, it->second, cycles, wait);
    }
  }
  gst_deinit();
  std::printf("state-cycles: %s\n", all_ok ? "PASS" : "FAIL");
  return all_ok ? 0 : 1;
}
