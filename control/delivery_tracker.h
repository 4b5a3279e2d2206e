// SPDX-License-Identifier: LGPL-2.1-or-later
// The delivery loop's memory (frame_controller.h, the delivery margin): the
// arrival planned for each of the last frames that answered a remote request,
// by the request's tag, and the client's latency reports matched against them.
//
//   after the frame is coded:     tracker.plan(tag, planned_arrival(...));
//   a report in a later request:  if (auto miss = tracker.take_report(tag, measured_s))
//                                   controller.observe_delivery(*miss);
//
// The planned arrival of a frame, counted from when the request reached the
// renderer (seconds):
//   arrival = (t_decision - t_request) + t_encode + latency + bytes / B
// with the link's one-way latency clamped to >= 0 (0 when not finite) and B
// through usable_bandwidth() (control/rate_clamp.h).  A report's miss is the
// client's measured latency minus that plan: > 0 when the frame came late.
//
// A ring of the last kCapacity plans: a report names a frame at most a few
// requests old, and a tag that fell out of the ring is answered with nothing.
// Tag 0 means "no remote request" (control/frame_request.h) and is neither
// planned nor matched.  Each reported tag is taken once: the client repeats
// its newest report in every request until a newer frame arrives.
#pragma once

#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <optional>

namespace balance {

// What a plan's transfer term counted: the link bandwidth and the frame's
// bytes (NaN: not known), so that its miss can be planned again with a later
// estimate (frame_controller.h, the delivery margin).
struct PlannedLink {
  double bandwidth_Bps = NAN;
  double bytes = NAN;
};

class DeliveryTracker {
 public:
  static constexpr size_t kCapacity = 16;

  // What the frame decided `decided_after_request_s` after its request, coded
  // to `bytes`, is planned to take to the client (the formula above).
  static double planned_arrival(double decided_after_request_s, double encode_s, double latency_s, double bandwidth_Bps,
                                double bytes);

  // Remembers the arrival planned for the frame answering `tag` (0: ignored)
  // and the link term its plan counted.
  void plan(uint64_t tag, double arrival_s, const PlannedLink &link = {});

  // The client measured `measured_s` for the frame answering `tag`: its miss
  // against the plan, once per new tag; nothing for tag 0, the tag last taken,
  // or a tag not planned (any more).  With `link`, also its plan's link term.
  std::optional<double> take_report(uint64_t tag, double measured_s, PlannedLink *link = nullptr);

  // The newest miss taken (NaN before the first).
  double last_miss() const { return last_miss_; }

 private:
  struct Planned {
    uint64_t tag = 0;
    double arrival_s = 0.0;
    PlannedLink link;
  };
  std::array<Planned, kCapacity> planned_{};
  size_t next_ = 0;
  uint64_t last_report_ = 0;
  double last_miss_ = NAN;
};

}  // namespace balance
