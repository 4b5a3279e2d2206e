// SPDX-License-Identifier: LGPL-2.1-or-later
// The response latency of a remote client's frame requests: which request a
// frame answers, and how long after it was sent.
//
// A client (volraynav) records every request it sends; each frame it receives
// names, by a 32-bit echo (frame_request.h, request_echo()), the newest request
// the server had applied when it rendered the frame.  That frame answers that
// request and every older one of this client (the newest request wins on the
// server), so the older ones are counted as coalesced.  A request without an
// answer for kMaxAgeUs is forgotten: a shared view may never show it.  Repeats
// of an answered frame answer nothing new, and neither do the frames that
// refine a still view under the same echo (volraysrc refines a finished
// frame in its repeats, the encoder sends them up to the exact image): the
// first frame with the echo is the answer.  A request for the view already
// shown gets a new echo, and the next refinement frame answers it.
//
// Plain C++, no clock of its own: the caller passes monotonic microseconds.
#pragma once

#include <cstddef>
#include <cstdint>
#include <deque>
#include <optional>

#include "control/frame_request.h"

namespace balance {

class RequestLatency {
 public:
  static constexpr int64_t kMaxAgeUs = 10 * 1000 * 1000;
  static constexpr size_t kMaxPending = 256;

  struct Answer {
    FrameRequest request;  // the request the frame answered
    int64_t latency_us = 0;
    unsigned coalesced = 0;  // older requests it answered too
  };
  struct Stats {
    uint64_t answered = 0, coalesced = 0;
    // Over the answered requests; meaningful only when answered > 0.
    int64_t last_us = 0, min_us = 0, max_us = 0, sum_us = 0;
  };

  void reset();
  // Records a request sent at `sent_us`.
  void sent(const FrameRequest &request, int64_t sent_us);
  // A frame carrying `echo` arrived at `now_us`: the request it answers, if it
  // is one of ours not answered yet.
  std::optional<Answer> frame(uint32_t echo, int64_t now_us);

  const Stats &stats() const { return stats_; }
  // The newest answered request and its latency, as a request's latency report
  // (frame_request.h) carries it: false before any answer.
  bool report(uint32_t &sequence, uint32_t &latency_us) const;

 private:
  struct Pending {
    FrameRequest request;
    uint32_t echo;
    int64_t sent_us;
  };
  std::deque<Pending> pending_;
  uint32_t last_echo_ = 0;
  uint32_t report_sequence_ = 0, report_latency_us_ = 0;
  Stats stats_;
};

}  // namespace balance
