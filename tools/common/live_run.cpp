// SPDX-License-Identifier: LGPL-2.1-or-later
// A live pipeline run from a tool (live_run.h).
#include "tools/common/live_run.h"

#include <glib-unix.h>

#include <csignal>
#include <cstdio>

#include "tools/common/bus_error.h"

namespace balance {

LiveRun::LiveRun(std::string tool, GstElement *pipeline)
    : tool_(std::move(tool)), pipeline_(pipeline), loop_(g_main_loop_new(nullptr, FALSE)) {
  GstBus *bus = gst_element_get_bus(pipeline_);
  bus_watch_ = gst_bus_add_watch(bus, on_bus, this);
  gst_object_unref(bus);
  sigint_ = g_unix_signal_add(SIGINT, on_signal, this);
  sigterm_ = g_unix_signal_add(SIGTERM, on_signal, this);
}

LiveRun::~LiveRun() {
  for (guint id : {bus_watch_, sigint_, sigterm_, done_check_, tick_source_, eos_timeout_})
    if (id != 0) g_source_remove(id);
  g_main_loop_unref(loop_);
}

void LiveRun::finish_when(guint interval_ms, std::function<bool()> done) {
  done_ = std::move(done);
  done_check_ = g_timeout_add(
      interval_ms,
      [](gpointer data) -> gboolean {
        auto *self = static_cast<LiveRun *>(data);
        if (!self->done_()) return G_SOURCE_CONTINUE;
        self->done_check_ = 0;
        self->finish();
        return G_SOURCE_REMOVE;
      },
      this);
}

void LiveRun::every_seconds(guint seconds, std::function<void()> tick) {
  tick_ = std::move(tick);
  tick_source_ = g_timeout_add_seconds(
      seconds,
      [](gpointer data) -> gboolean {
        static_cast<LiveRun *>(data)->tick_();
        return G_SOURCE_CONTINUE;
      },
      this);
}

void LiveRun::finish() {
  if (eos_sent_) return;
  eos_sent_ = true;
  gst_element_send_event(pipeline_, gst_event_new_eos());
  eos_timeout_ = g_timeout_add_seconds(
      2,
      [](gpointer data) -> gboolean {
        auto *self = static_cast<LiveRun *>(data);
        std::fprintf(stderr, "%s: no EOS after 2 s, stopping anyway\n", self->tool_.c_str());
        self->eos_timeout_ = 0;
        g_main_loop_quit(self->loop_);
        return G_SOURCE_REMOVE;
      },
      this);
}

bool LiveRun::run(const std::string &start_failure) {
  if (gst_element_set_state(pipeline_, GST_STATE_PLAYING) == GST_STATE_CHANGE_FAILURE) {
    std::fprintf(stderr, "%s: %s\n", tool_.c_str(), start_failure.c_str());
    return false;
  }
  g_main_loop_run(loop_);
  return !error_;
}

gboolean LiveRun::on_bus(GstBus *, GstMessage *msg, gpointer data) {
  auto *self = static_cast<LiveRun *>(data);
  switch (GST_MESSAGE_TYPE(msg)) {
    case GST_MESSAGE_ERROR:
      std::fprintf(stderr, "%s: %s\n", self->tool_.c_str(), bus_error_text(msg).c_str());
      self->error_ = true;
      g_main_loop_quit(self->loop_);
      break;
    case GST_MESSAGE_EOS:
      g_main_loop_quit(self->loop_);
      break;
    case GST_MESSAGE_ELEMENT:
      if (self->on_element_) self->on_element_(msg);
      break;
    default:
      break;
  }
  return G_SOURCE_CONTINUE;
}

gboolean LiveRun::on_signal(gpointer data) {
  auto *self = static_cast<LiveRun *>(data);
  std::fprintf(stderr, "%s: interrupted, stopping\n", self->tool_.c_str());
  if (self->eos_sent_) g_main_loop_quit(self->loop_);  // a second signal: now
  self->finish();
  return G_SOURCE_CONTINUE;
}

}  // namespace balance
