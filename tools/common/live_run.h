// SPDX-License-Identifier: LGPL-2.1-or-later
// Running a live pipeline from a command-line tool: a GMainLoop that watches
// the bus (an error message is printed and ends the run, EOS ends it), and
// SIGINT / SIGTERM.  A live source never ends by itself, so the first signal
// (or finish()) sends EOS, letting the sinks finish (the last PNG written, a
// file closed), and ends the run 2 s later if the EOS does not come back; a
// second signal ends it at once.  Used by rtp-client and rtp-server.
#pragma once

#include <gst/gst.h>

#include <functional>
#include <string>

namespace balance {

class LiveRun {
 public:
  // `tool` prefixes the lines it prints on stderr; `pipeline` is not owned.
  LiveRun(std::string tool, GstElement *pipeline);
  ~LiveRun();
  LiveRun(const LiveRun &) = delete;
  LiveRun &operator=(const LiveRun &) = delete;

  // Element messages of the pipeline (on the loop's thread).
  void on_element(std::function<void(GstMessage *)> handler) { on_element_ = std::move(handler); }
  // Asks `done` every `interval_ms`; finish() once it says true.
  void finish_when(guint interval_ms, std::function<bool()> done);
  // An extra source on the loop (a status line), removed with the run.
  void every_seconds(guint seconds, std::function<void()> tick);

  // Sends EOS into the pipeline (once) and ends the run when it comes back
  // or 2 s later.
  void finish();

  // PLAYING, then the loop until the run ends.  When the pipeline does not
  // start, prints "TOOL: `start_failure`".  Returns false on that or on an
  // error message.  The pipeline is left as it is (the caller stops it).
  bool run(const std::string &start_failure);

 private:
  static gboolean on_bus(GstBus *, GstMessage *msg, gpointer self);
  static gboolean on_signal(gpointer self);

  std::string tool_;
  GstElement *pipeline_;
  GMainLoop *loop_;
  std::function<void(GstMessage *)> on_element_;
  std::function<bool()> done_;
  std::function<void()> tick_;
  bool error_ = false, eos_sent_ = false;
  guint bus_watch_ = 0, sigint_ = 0, sigterm_ = 0, done_check_ = 0, tick_source_ = 0, eos_timeout_ = 0;
};

}  // namespace balance
