// SPDX-License-Identifier: LGPL-2.1-or-later
// See group_delay.h.
#include "control/group_delay.h"

#include <algorithm>
#include <cmath>

namespace balance {

void GroupDelay::observe(const PacketGroup &g, double ref) {
  const double q = (g.recv_last - g.send_first) - std::max(g.send_span(), g.bytes / ref);
  if (have_prev_ && g.send_last > prev_send_) {
    const double send_delta = g.send_last - prev_send_;
    if (send_delta > timeout_s_) {
      gradient_.reset();  // a pause: the old trend says nothing about now
    } else {
      const double d = q - prev_q_;
      if (std::fabs(d) > timeout_s_)
        gradient_.reset();
      else
        gradient_.update(d, g.recv_last, send_delta);
    }
  }
  if (!have_prev_ || g.send_last > prev_send_) {
    have_prev_ = true;
    prev_q_ = q;
    prev_send_ = g.send_last;
  }
}

}  // namespace balance
