// SPDX-License-Identifier: LGPL-2.1-or-later
// The delivery rate of a link that stayed busy: while every packet group
// found a standing queue in front of the link, the link never idled, so the
// bytes that arrived over a receive interval are what it passes in that
// time (BBR's delivery rate over an interval, Cardwell et al. 2016; GCC's
// acknowledged bitrate, draft-ietf-rmcat-gcc-02 section 5.5, measured only
// where it is the link's and not the sender's rate):
//
//     C_busy = (sum of the run's bytes after its first arrival) / (last arrival - first arrival)
//
// over a run of consecutive queued groups, closed once it spans
// `min_span_s` and `min_groups` groups; the next run starts at its last
// arrival.  A group that found no queue (the link may have idled before it),
// or that arrived before the run's last arrival (reordered), ends the run.
// It measures what burst dispersion cannot: a stream of single-packet
// groups (minimal frames paced one by one at a low rate, control/pacer.h)
// keeps a queue standing but has no dispersion.  A busy receiver's late,
// batched stamps move packets within the run, not its bytes or its ends
// (unless a stall falls on an end: one in a run of 0.25 s or more).
//
// recent_rate(): what arrived over the last `recent_s` of receive time,
// whatever the queue (GCC's acknowledged bitrate, what its overuse
// decreases from): a link that shows overuse was delivering all it could.
// docs/design/bandwidth-estimation.md, section 7.2.
#pragma once

#include <deque>

namespace balance {

class BusyDelivery {
 public:
  explicit BusyDelivery(double min_span_s = 0.25, int min_groups = 6, double recent_s = 0.5)
      : min_span_s_(min_span_s), min_groups_(min_groups), recent_s_(recent_s) {}

  // One group: its first and last arrival, all its bytes, those of its first
  // arrival, and whether it found a standing queue.  Returns a rate sample
  // (bytes/s) when it closes a run, else 0.
  double observe(double recv_first, double recv_last, double bytes, double first_bytes, bool queued);
  void reset() { running_ = false; }
  // The delivery rate over the last recent_s (bytes/s; 0 before a tenth of it).
  double recent_rate() const;

 private:
  double min_span_s_;
  int min_groups_;
  bool running_ = false;
  double start_ = 0.0, last_ = 0.0, bytes_ = 0.0;
  int groups_ = 0;
  double recent_s_;
  struct Arrival {
    double first, last, bytes, first_bytes;
  };
  std::deque<Arrival> recent_;  // in receive order
};

}  // namespace balance
