// SPDX-License-Identifier: LGPL-2.1-or-later
// The packet groups of one transport-wide feedback report (TWCC): the
// received packets, ordered by send time, cut wherever two send times are
// more than train_gap apart, unless the later packet was queued behind the
// earlier one.  A video frame leaves as one burst, so a group is a frame
// (GCC's packet group, draft-ietf-rmcat-gcc-02 section 5.1, whose 5 ms burst
// time plays the same part).
//
// Queued behind: a paced sender (control/pacer.h: a frame spread at 2.5 x
// the estimate, in runs of a few packets) leaves send gaps of 4-50 ms inside
// a frame at 15-60 kB/s.  Cut there, one frame was five to eight groups, and
// the queue that the frame itself builds in front of a link narrower than
// the pacing read as a growing delay from group to group (an overuse
// decrease, 0.4 of a 60 kB/s link, in test_rate_change) and a receiver's
// batched read as several compressed bursts in a row (a "wider link" of 16x).
// A packet joins across such a gap when the packet sent before it was still
// queued when it was sent (its delay above the base delay exceeded the send
// gap, by a margin for the receiver's lateness), so the link was busy from
// one to the other, and when it came no later than 1.5 x its own time on the
// link at the reference rate (plus two ticks) after that one (libwebrtc's
// InterArrival::BelongsToBurst joins a packet that caught up with the one
// before within 5 ms; here the queue is measured, as the 5 ms are 10-90 ms
// of link time at 15 kB/s).  Only gaps of up to 1.5 packets' time at the
// reference rate join (the pacer's runs leave about 1.2): frames apart by
// more stay groups of their own even behind a standing queue, so the delay
// detector keeps one sample per frame; and a group joined so spans at most
// max_burst_s of arrivals (libwebrtc's kMaxBurstDuration, 100 ms), so that a
// standing queue behind a flood of small frames still gives the detector a
// sample every 100 ms.  The queue test needs no rate (a
// reference rate that fell would otherwise join idle single packets into
// groups paced by the sender, which lift nothing).
//
// Per group: its bytes b after the first arrival (a packet lost alone
// between its first and last send time counts as sent through the link, a
// run of losses as dropped before it), less the packets that a token bucket
// passed ahead of the link's pace; its receive span R and send span S.  The
// rules and their measurements: docs/design/bandwidth-estimation.md,
// section 7.
#pragma once

#include <cmath>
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
  // stall's, not the link's.  So is a tail read within one tick after a
  // receive gap of four ticks or more and more than three times any gap
  // before it (a receiver away before the burst's last packets; a narrower
  // link spreads them all).
  bool batched = false;
  // Its first packet was queued behind the last packet of the report before
  // (a report that cut a frame): the rest of a group already measured, whose
  // first packet's delay is its own frame's queue.
  bool continued = false;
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

// How packets are cut into groups.
struct GroupingRule {
  double train_gap_s = 0.002;    // a send gap that ends a group unless the packet was queued
  double resolution_s = 250e-6;  // the receive clock's tick
  double ref_Bps = 0.0;          // the rate a packet's time on the link is reckoned at (<= 0: no joining)
  double base_owd_s = NAN;       // the path's base one-way delay (clock difference); NaN: unknown, no joining
  double queue_margin_s = 0.0;   // beyond two ticks, of a packet's queue before it counts (the receiver's lateness)
  double max_burst_s = 0.1;      // the arrival span a group joined across send gaps may reach
};

// The end of a report, for the next one: its latest-sent received packet
// and the first arrival of that packet's group.
struct GroupTail {
  bool valid = false;
  PacketFeedback last;
  double group_first_recv = 0.0;
};

// count >= 1.  previous: the tail of the report before (or null); `tail`,
// when given, receives this report's (or keeps the previous one's, where
// this report received nothing later).
PacketReport group_packets(const PacketFeedback *packets, size_t count, const GroupingRule &rule,
                           const GroupTail *previous = nullptr, GroupTail *tail = nullptr);

// Whether packet `p` joins the group of `before`, the packet sent before it,
// whose group's first arrival was at `group_first_recv`.
bool joins_group(const PacketFeedback &before, const PacketFeedback &p, double group_first_recv,
                 const GroupingRule &rule);

}  // namespace balance
