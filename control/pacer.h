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
// No wait is longer than `max_wait_s`: an estimate that collapsed must not
// stop the stream (a late packet is no worse than a lost one), and r at or
// below 0, or not finite, paces nothing (no estimate yet).
#pragma once

namespace balance {

struct PacerConfig {
  double factor = 2.5;      // peak rate / r; 0: no peak condition
  double burst_s = 0.1;     // tau: the burst, in seconds of r, that may go at once
  double max_wait_s = 0.25; // no packet is held longer than this
};

class Pacer {
 public:
  explicit Pacer(const PacerConfig &config = {});

  // When a packet of `bytes` handed over at `now_s` may leave at the rate
  // `rate_Bps` (>= now_s); the packet counts as sent then.
  double schedule(double bytes, double now_s, double rate_Bps);
  // Forget the history (a flush, a restart): the next packet goes at once.
  void reset();

 private:
  PacerConfig cfg_;
  bool started_ = false;
  double avg_ = 0.0;   // A
  double peak_ = 0.0;  // P
};

}  // namespace balance
