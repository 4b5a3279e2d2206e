// SPDX-License-Identifier: LGPL-2.1-or-later
// The base delay of a path and the standing queue above it (as LEDBAT,
// RFC 6817, and BBR take it): the base is the least one-way delay of the
// groups' first packets over the last base_window_s, the queue q the latest
// group's first-packet delay above it.  A fall of the base counts only once
// two groups in a row show it (one corrupt receive time does not set it),
// and only groups that start with a full-size packet set it (a frame of one
// small packet spends less time on the link, which is no shorter queue).  A
// queue beyond the stream timeout is a clock that jumped: the base starts
// over.  Delays in the clock difference of the packets (receiver - sender),
// so only differences mean anything.
#pragma once

#include <deque>
#include <utility>

namespace balance {

class BaseDelay {
 public:
  BaseDelay(double window_s, double timeout_s) : window_s_(window_s), timeout_s_(timeout_s) {}

  // One group: its first packet's one-way delay and size, at `now`.
  void observe(double owd, double first_bytes, double now);
  // q in seconds, >= 0 (0 before any group).
  double queue() const;
  // The base one-way delay (the clock difference's), NaN before any group.
  double base() const;

 private:
  double window_s_, timeout_s_;
  std::deque<std::pair<double, double>> owd_;  // (now, owd), increasing owd: a sliding minimum
  double last_owd_ = 0.0;
  bool have_owd_ = false;
  double largest_first_ = 0.0;  // bytes of the largest first packet of a group
};

}  // namespace balance
