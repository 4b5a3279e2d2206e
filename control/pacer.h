// SPDX-License-Identifier: LGPL-2.1-or-later
// Send pacing of RTP packets against the bandwidth estimate r (bytes/s),
// the part of WebRTC's pacer (libwebrtc modules/pacing, PacingController:
// a media budget refilled at pacing factor x target rate, 2.5 by default)
// that a sender needs whose frames do not keep to their budget.  Two
// conditions, each a GCRA (the virtual-scheduling form of a token bucket,
// ITU-T I.371): a packet of s bytes leaves at the earliest
//
//     t = max(now, A - tau, P),
//     then A <- max(A, t) + s / r,   P <- t + s / (k r)
//
//   average: A, the theoretical send time of the next byte at r; tau
//            (`burst_s`) lets a burst of tau r bytes go at once after a
//            pause, so a frame within its budget leaves as one burst and the
//            bottleneck, not the sender, spreads it (the capacity sample of
//            burst dispersion, control/capacity_sampler.h); a source that
//            sends more than r (a flood of minimal frames) waits, so the
//            link's queue cannot grow without bound behind an estimate that
//            is right;
//   peak:    P, packets at most k r (`factor`): a burst is spread at k times
//            the estimate, as WebRTC's pacer spreads a frame, so that a
//            bottleneck narrower than k r still spreads it (and a wider one
//            reads as a lower bound k r above the estimate, which lifts it).
//
// Packets leave in pairs (`burst_packets`): the second of a pair, handed
// over within `pair_window_s` of the first's send time, goes at once, charged to A and P as any other, so the pair
// keeps the average and the peak rates over two packets.  Paced one by one at a low rate (1400-byte packets at 2.5 x 60
// kB/s are 9 ms apart) every packet would be a packet group of its own (control/packet_groups.h cuts at 2 ms), and a
// stream of single-packet groups has no dispersion to measure the link by; a back-to-back pair is a packet-pair probe
// (Keshav 1991; the dispersion of two packets is one packet's time at the bottleneck).
//
// A packet may leave up to `early_s` before t (libwebrtc's pacer sends what
// falls due within its burst interval at once): a sender that sleeps for
// less than a millisecond before each packet wakes late on a loaded machine
// and stretches the frame more than the pacing does, so that the link is
// measured at the sender's pace; where the packets are far apart (a low
// rate) they still leave one by one.  The GCRA state runs on t, so the
// rates hold over anything longer than the allowance.  At a low rate the
// allowance is at least `early_packets` packets at the peak rate (3: 28 ms
// for 1400-byte packets at 2.5 x 60 kB/s), so that a frame's head still
// leaves as a burst whose dispersion the link sets: paced one by one beyond
// the 2 ms that end a packet group (control/packet_groups.h), a frame has
// none.
//
// No wait is longer than `max_wait_s`: an estimate that collapsed must not
// stop the stream (a late packet is no worse than a lost one), and r at or
// below 0, or not finite, paces nothing (no estimate yet).
#pragma once

namespace balance {

struct PacerConfig {
  double factor = 2.5;           // peak rate / r; 0: no peak condition
  double burst_s = 0.1;          // tau: the burst, in seconds of r, that may go at once
  double max_wait_s = 0.25;      // no packet is held longer than this
  double early_s = 0.005;        // a packet may leave this much before its time
  int early_packets = 3;         // ... or this many packets at the peak rate, where longer
  int burst_packets = 1;         // packets that leave back to back (1: each paced)
  double pair_window_s = 0.001;  // ... when handed over within this of the burst's last
};

class Pacer {
 public:
  explicit Pacer(const PacerConfig &config = {});

  // When a packet of `bytes` handed over at `now_s` may leave at the rate
  // `rate_Bps` (>= now_s): max(now, t - early_s); it counts as sent at t.
  double schedule(double bytes, double now_s, double rate_Bps);
  // Forget the history (a flush, a restart): the next packet goes at once.
  void reset();

 private:
  PacerConfig cfg_;
  bool started_ = false;
  double avg_ = 0.0;   // A
  double peak_ = 0.0;  // P
  double last_ = 0.0;  // the latest send time
  int left_ = 0;       // packets of the current burst still to go at once
};

}  // namespace balance
