// SPDX-License-Identifier: LGPL-2.1-or-later
// The delay signal of consecutive packet groups for the delay-gradient
// detector (delay_gradient.h; GCC: Carlucci et al. 2016,
// draft-ietf-rmcat-gcc-02).  Group i's delay is its last arrival less its
// first send time, less the time the group needed to leave: its send span S
// (the sender's pacing) or its own burst b_i at a reference rate C^ (the
// capacity estimate), whichever is longer:
//   q_i = (t_last - T_first) - max(S_i, b_i / C^),     d_i = q_i - q_{i-1}
// with the same C^ for both groups, so that a new estimate does not read as
// a delay change.  That is the first packet's queue plus how late the burst
// ran (BandwidthEstimator's `late`).  GCC times a group by its last packet
// alone; here a frame is one group however the pacer spread it
// (packet_groups.h), and timed by its last packet a frame spread over S
// would read S early, so that a small frame after a large one read as a
// growing queue of the large one's S (40 ms for 5.6 kB paced at 2.5 x
// 58 kB/s); timed without b_i / C^ a larger burst would read as a growing
// queue.  A send gap beyond the stream timeout, or a jump
// of d beyond it (a clock that jumped, as libwebrtc's InterArrival resets),
// restarts the trend; a reordered older group is no reference.
#pragma once

#include "control/delay_gradient.h"
#include "control/packet_groups.h"

namespace balance {

class GroupDelay {
 public:
  GroupDelay(const DelayGradientConfig &config, double timeout_s) : gradient_(config), timeout_s_(timeout_s) {}

  void observe(const PacketGroup &g, double ref_rate_Bps);
  DelayState state() const { return gradient_.state(); }
  // The detector's adaptive threshold gamma, in seconds.
  double threshold_s() const { return gradient_.threshold_ms() * 1e-3; }

 private:
  DelayGradient gradient_;
  double timeout_s_;
  bool have_prev_ = false;
  double prev_q_ = 0.0, prev_send_ = 0.0;
};

}  // namespace balance
