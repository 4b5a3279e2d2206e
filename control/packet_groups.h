// SPDX-License-Identifier: LGPL-2.1-or-later
// The packet groups of one transport-wide feedback report (TWCC): the
// received packets, ordered by send time, cut wherever two send times are
// more than train_gap apart.  A video frame leaves as one burst, so a group
// is a frame (GCC's packet group, draft-ietf-rmcat-gcc-02 section 5.1, whose
// 5 ms burst time plays the same part).  Per group: its bytes b after the
// first arrival (packets lost between its first and last send time count as
// sent through the link), less the packets that a token bucket passed ahead
// of the link's pace; its receive span R and send span S.  The rules and
// their measurements: docs/design/bandwidth-estimation.md, section 7.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace balance {

struct PacketFeedback {
  uint32_t bytes = 0;
  double send_s = 0.0;  // sender clock
  double recv_s = 0.0;  // receiver clock; ignored when lost
  bool lost = false;
};

struct PacketGroup {
  size_t received = 0;
  double send_first = 0.0, send_last = 0.0;  // send times of its first and last packet
  double recv_first = 0.0, recv_last = 0.0;  // its first and last arrival
  double owd_first = 0.0;                    // arrival - send of the first packet sent
  double first_sent_bytes = 0.0;             // its size
  double bytes = 0.0;                        // b
  double received_bytes = 0.0;               // all its received bytes
  double first_arrival_bytes = 0.0;          // those of its first arrival
  // A receiver's batched read inside the group: after a receive gap of four
  // ticks or more, two packets or more stamped within one tick that were
  // sent two ticks or more apart.  No link compresses packets below their
  // send spacing after it idled (no queue is left to compress them), so the
  // receiver was away and read what arrived meanwhile at once: R is the
  // stall's, not the link's.
  bool batched = false;
  double span_cut = 0.0;  // of the receive span, left with the first tick (see R)
  double recv_span() const { return recv_last - recv_first; }
  double send_span() const { return send_last - send_first; }
  // R: the receive span b was delivered in.
  double paced_span() const { return recv_span() - span_cut; }
};

struct PacketReport {
  std::vector<PacketGroup> groups;  // in send order
  double loss_fraction = 0.0;       // of all packets of the report (lost or without valid times)
};

// count >= 1.  train_gap_s: a send gap that ends a group; resolution_s: the
// receive clock's tick.
PacketReport group_packets(const PacketFeedback *packets, size_t count, double train_gap_s, double resolution_s);

}  // namespace balance
