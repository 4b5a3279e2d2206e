// SPDX-License-Identifier: LGPL-2.1-or-later
// A simulated bottleneck link and a TWCC sender on a virtual clock, for the
// bandwidth estimator's tests (tests/unit/control/test_bandwidth_estimator.cpp).
//
// Link: one FIFO of `capacity` bytes/s behind a drop-tail queue that holds at
// most max_queue_s of transmission (a router's queue): packet i starts when
// it arrives or when the link is free, whichever is later, and leaves
// bytes / capacity later, plus prop_s.  So the packets of a burst are spaced
// by size / capacity at the receiver, and a queue builds while the sender
// sends faster than the capacity.  Independent random loss after the queue
// (`random_loss`) models a lossy hop.
//
// Receiver: a thread that sleeps until a packet arrives wakes up to jitter_s
// late, or with probability hiccup_p hiccup_s late (a loaded machine); while
// it works through a backlog it reads a packet every read_s.  A busy
// receiver (busy_hz > 0) is also off the CPU for stalls of up to busy_s
// (uniform), busy_hz of them a second at random (a Poisson process): what
// arrives during a stall is read, and stamped, all at once when it ends, so
// a burst's receive span stretches or collapses and a frame reads as late
// (another process on its cores, a renderer's thread at the same priority).  It takes the
// arrival time when it reads (as udpsrc does).  Its clock is offset by
// 1000.000123 s and TWCC reports it on a 250 us grid, as GStreamer's
// rtptwcc does (receive deltas in 250 us units).
//
// Sender: a frame of B bytes leaves as one burst of 1200-byte packets, 10 us
// apart (rtpsession and udpsink per packet), up to send_jitter_s after its
// slot of the frame interval (render and encode times vary; without this the
// frames would keep one phase against the 250 us grid, which real ones do not); its TWCC report reaches the
// sender back_s after the frame's last packet arrived (feedback on the RTP
// marker bit, GStreamer's default), and is applied to the estimator before
// the first frame sent after it.  With `pacer` set, the frame's packets of
// `packet_bytes` leave when rtpbalancepay's pacer (control/pacer.h) lets them,
// against the estimate; with `cut_last`, a report ends before the frame's
// last packet, which the next report carries (TWCC feedback on a timer cuts
// frames anywhere).
#pragma once

#include <algorithm>
#include <cmath>
#include <deque>
#include <functional>
#include <random>
#include <vector>

#include "control/bandwidth_estimator.h"
#include "control/pacer.h"

namespace linksim {

struct Link {
  double capacity = 4e6;  // bytes/s; may change between frames
  double prop_s = 0.010;
  double max_queue_s = 0.5;
  double random_loss = 0.0;
  double jitter_s = 100e-6;
  double hiccup_p = 0.01;
  double hiccup_s = 0.002;
  double read_s = 5e-6;
  double resolution_s = 250e-6;
  double busy_hz = 0.0, busy_s = 0.0;
  double link_free = 0.0, last_read = 0.0;
  double stall_start = -1.0, stall_end = -1.0;  // the stall in progress or next
  uint64_t lost = 0;
  std::mt19937 rng{7};

  double uniform() { return std::uniform_real_distribution<double>(0.0, 1.0)(rng); }

  void next_stall(double after) {
    stall_start = after - std::log(1.0 - uniform()) / busy_hz;
    stall_end = stall_start + busy_s * uniform();
  }

  // The queue (s of transmission) a packet arriving at t would find.
  double queue_s(double t) const { return std::max(0.0, link_free - t); }

  // Sends one packet at t; `arrival` gets the true arrival time (NaN when lost).
  balance::PacketFeedback send(double t, uint32_t bytes, double *arrival) {
    balance::PacketFeedback p;
    p.bytes = bytes;
    p.send_s = t;
    *arrival = NAN;
    if (queue_s(t) > max_queue_s) {  // drop-tail
      p.lost = true;
      ++lost;
      return p;
    }
    link_free = std::max(t, link_free) + bytes / capacity;
    if (uniform() < random_loss) {
      p.lost = true;
      return p;
    }
    const double at = link_free + prop_s;
    double read;
    if (at > last_read) {  // asleep: it wakes up late
      read = at + jitter_s * uniform() + (uniform() < hiccup_p ? hiccup_s : 0.0);
    } else {  // still reading the backlog
      read = last_read + read_s;
    }
    if (busy_hz > 0.0) {
      if (stall_start < 0.0) next_stall(0.0);
      while (stall_end < read) next_stall(stall_end);
      if (read >= stall_start) read = std::max(stall_end, last_read + read_s);
    }
    last_read = read;
    *arrival = read;
    p.recv_s = std::floor((1000.000123 + read) / resolution_s) * resolution_s;
    return p;
  }
};

struct Frame {
  double t = 0.0;         // send time
  double planned = 0.0;   // the estimate it was planned with (bytes/s)
  double capacity = 0.0;  // the link's rate when it left
  double bytes = 0.0;
  double queue_s = 0.0;    // the queue it found
  double latency_s = 0.0;  // send to last arrival
  uint64_t lost_before = 0;
  uint64_t overuse_before = 0;
  size_t reports_before = 0;  // reports applied when it was planned (frame k sends report k)
};

class Session {
 public:
  Session(balance::BandwidthEstimator &est, Link &link, double interval_s = 0.05)
      : est_(est), link_(link), interval_(interval_s) {}

  // Applies the reports that have arrived by t (after `mangle`, and with
  // probability swap_p a report swapped with the next one: reordering).
  void deliver(double t) {
    while (!reports_.empty() && reports_.front().at <= t) {
      if (reports_.size() > 1 && reports_[1].at <= t && uniform() < swap_p) std::swap(reports_[0], reports_[1]);
      Report &r = reports_.front();
      if (mangle) mangle(r.packets, rng_);
      est_.on_packets(r.packets, r.at);
      ++reports_applied_;
      reports_.pop_front();
    }
  }

  // Sends the next frame of `bytes` (after delivering the feedback due).
  const Frame &send(double bytes) {
    const double t = next_t_ + send_jitter_s * uniform();
    next_t_ += interval_;
    deliver(t);
    Frame f;
    f.t = t;
    f.planned = est_.bandwidth(t);
    f.capacity = link_.capacity;
    f.queue_s = link_.queue_s(t);
    f.lost_before = link_.lost;
    f.reports_before = reports_applied_;
    f.overuse_before = est_.overuse_events();
    Report r;
    double last = t, sent = 0.0, last_but_one = t;
    bytes = std::max(bytes, 1.0);
    for (int i = 0; sent < bytes; ++i) {
      const uint32_t b = static_cast<uint32_t>(std::min(packet_bytes, std::ceil(bytes - sent)));
      double at = t + i * 10e-6;
      if (pacer) at = std::max(at, pacer->schedule(b, at, f.planned));
      double arrival;
      r.packets.push_back(link_.send(at, b, &arrival));
      if (std::isfinite(arrival)) last_but_one = last, last = std::max(last, arrival);
      sent += b;
    }
    f.bytes = sent;
    f.latency_s = last - t;
    if (cut_last && r.packets.size() > 1) {
      Report head;
      head.packets.assign(r.packets.begin(), r.packets.end() - 1);
      r.packets.erase(r.packets.begin(), r.packets.end() - 1);
      queue_report(std::move(head), last_but_one + back_s);
    }
    queue_report(std::move(r), last + back_s);
    frames_.push_back(f);
    return frames_.back();
  }

  // A frame that fills the interval at the planned rate (balanceenc's byte
  // budget is bandwidth x the time left).
  const Frame &send_at_capacity() {
    const double t = next_t_;  // feedback that is due by the frame's slot
    deliver(t);
    return send(est_.bandwidth(t) * interval_);
  }

  const std::vector<Frame> &frames() const { return frames_; }
  balance::Pacer *pacer = nullptr;
  double packet_bytes = 1200.0;
  bool cut_last = false;
  double back_s = 0.010;
  double send_jitter_s = 0.002;
  double swap_p = 0.0;
  std::function<void(std::vector<balance::PacketFeedback> &, std::mt19937 &)> mangle;

 private:
  struct Report {
    double at = 0.0;
    std::vector<balance::PacketFeedback> packets;
  };
  balance::BandwidthEstimator &est_;
  Link &link_;
  double interval_;
  double uniform() { return std::uniform_real_distribution<double>(0.0, 1.0)(rng_); }
  // Reports travel in order (a later frame's report cannot overtake).
  void queue_report(Report r, double at) {
    r.at = reports_.empty() ? at : std::max(at, reports_.back().at);
    reports_.push_back(std::move(r));
  }

  double next_t_ = 0.0;
  size_t reports_applied_ = 0;
  std::mt19937 rng_{11};
  std::deque<Report> reports_;
  std::vector<Frame> frames_;
};

}  // namespace linksim
