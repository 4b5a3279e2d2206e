// SPDX-License-Identifier: LGPL-2.1-or-later
// See packet_groups.h.
#include "control/packet_groups.h"

#include <algorithm>
#include <cmath>

namespace balance {

namespace {

bool by_send(const PacketFeedback &a, const PacketFeedback &b) { return a.send_s < b.send_s; }

// Whether rx[start, end) holds a receiver's batched read (PacketGroup::batched).
bool batched_read(const std::vector<PacketFeedback> &rx, size_t start, size_t end, double res) {
  if (end - start < 3) return false;
  std::vector<const PacketFeedback *> by_recv;
  by_recv.reserve(end - start);
  for (size_t j = start; j < end; ++j) by_recv.push_back(&rx[j]);
  std::sort(by_recv.begin(), by_recv.end(),
            [](const PacketFeedback *a, const PacketFeedback *b) { return a->recv_s < b->recv_s; });
  for (size_t j = 1; j + 1 < by_recv.size(); ++j) {
    if (by_recv[j]->recv_s - by_recv[j - 1]->recv_s < 4.0 * res) continue;
    double lo = by_recv[j]->send_s, hi = lo;
    size_t m = j;
    for (; m < by_recv.size() && by_recv[m]->recv_s - by_recv[j]->recv_s < 0.5 * res; ++m) {
      lo = std::min(lo, by_recv[m]->send_s);
      hi = std::max(hi, by_recv[m]->send_s);
    }
    if (m - j >= 2 && hi - lo >= 2.0 * res) return true;
  }
  // The burst's tail read at once after a stall: from some arrival on, all
  // within one tick, after a receive gap of four ticks or more and more than
  // three times any gap before it (two gaps before it at least: with fewer, a
  // token bucket's pair and one packet at the link's pace look the same).  A
  // narrower link spreads every packet of the burst, not the tail; counted,
  // one 20 ms stall before a 2 MB/s burst's last packets made the link read
  // 0.35 of itself (an overuse decrease from the stretched burst).
  const size_t n = by_recv.size();
  double before = 0.0;
  for (size_t i = 1; i < n; ++i) {
    const double gap = by_recv[i]->recv_s - by_recv[i - 1]->recv_s;
    if (i >= 3 && gap >= 4.0 * res && gap > 3.0 * before + 2.0 * res &&
        by_recv[n - 1]->recv_s - by_recv[i]->recv_s < res)
      return true;
    before = std::max(before, gap);
  }
  return false;
}

// Group rx[start, end) of the received packets sorted by send time; `lost`
// the lost ones with a send time, sorted the same way.
PacketGroup make_group(const std::vector<PacketFeedback> &rx, size_t start, size_t end,
                       const std::vector<PacketFeedback> &lost, double res) {
  PacketGroup g;
  g.received = end - start;
  g.send_first = rx[start].send_s;
  g.send_last = rx[end - 1].send_s;
  g.owd_first = rx[start].recv_s - rx[start].send_s;
  g.first_sent_bytes = rx[start].bytes;
  g.recv_first = INFINITY;
  g.recv_last = -INFINITY;
  double total = 0.0, first_bytes = 0.0;
  for (size_t j = start; j < end; ++j) {
    if (rx[j].recv_s < g.recv_first) {
      g.recv_first = rx[j].recv_s;
      first_bytes = rx[j].bytes;
    }
    g.recv_last = std::max(g.recv_last, rx[j].recv_s);
    total += rx[j].bytes;
  }
  // A packet lost alone in the middle of the group occupied the link too:
  // random loss after the bottleneck must not read as less capacity.  Two
  // or more lost in a row are a queue that overflowed in front of the link
  // (drop-tail drops runs): they never reached it, and counted they made a
  // burst that overflowed a 60 kB/s link's queue read as ten times the link.
  auto begin = std::upper_bound(lost.begin(), lost.end(), rx[start], by_send);
  auto stop = begin;
  while (stop != lost.end() && stop->send_s < g.send_last) ++stop;
  // Whether no received packet of the group was sent between a and b.
  auto adjacent = [&](const PacketFeedback &a, const PacketFeedback &b) {
    auto r = std::upper_bound(rx.begin() + start, rx.begin() + end, a, by_send);
    return r == rx.begin() + end || !(r->send_s < b.send_s);
  };
  for (auto it = begin; it != stop; ++it) {
    const bool run = (it != begin && adjacent(*(it - 1), *it)) || (it + 1 != stop && adjacent(*it, *(it + 1)));
    if (!run) total += it->bytes;
  }
  g.received_bytes = total;
  g.first_arrival_bytes = first_bytes;
  g.bytes = total - first_bytes;
  // A token bucket's burst (a router's or tc tbf's `burst`): the packets
  // that arrive in the first arrival's clock tick while the rest of the
  // group comes spaced by more than two ticks a packet passed on tokens,
  // ahead of the link's pace, and say nothing of its rate.  Counted, they
  // made the dispersion of a small frame read (n - 1) / (n - k) of the rate
  // (k packets in the burst): 1.17 for the 8 packets of a 4.7 kB frame
  // behind tbf's two-packet bucket at 0.3 MB/s (docs/results/bandwidth.md, "Bandwidth
  // from the network").  On a link that the tick cannot resolve packet by
  // packet (two ticks a packet or less) nothing is taken out.
  double lead_bytes = -first_bytes;  // the first tick's bytes beyond the first arrival (already out of b)
  size_t lead = 0;                   // packets in the first tick, the first arrival included
  for (size_t j = start; j < end; ++j)
    if (rx[j].recv_s - g.recv_first < 0.5 * res) lead_bytes += rx[j].bytes, ++lead;
  const size_t rest = g.received - lead;
  const double r_span = g.recv_span();
  const bool bucket = lead >= 2 && rest >= 2 && r_span > 2.0 * res * static_cast<double>(rest);
  // Where the tick cannot resolve the packets (a fast link), the burst
  // hides among the first tick's paced packets: the whole first tick is
  // left out, b counting what arrived after it and the span running from
  // its end, t_last - t_first - tick / 2 (the expected time between the
  // first tick's end and the last arrival, for receive times rounded or
  // truncated to the tick).  Groups of at least 2.5 ticks only.
  const bool fast_burst = !bucket && lead >= 2 && r_span >= 2.5 * res;
  if (bucket || fast_burst) g.bytes -= lead_bytes;
  if (fast_burst) g.span_cut = 0.5 * res;
  g.batched = batched_read(rx, start, end, res);
  return g;
}

}  // namespace

bool joins_group(const PacketFeedback &before, const PacketFeedback &p, double group_first_recv,
                 const GroupingRule &rule) {
  const double send_gap = p.send_s - before.send_s;
  if (send_gap <= rule.train_gap_s) return true;
  const double ref = rule.ref_Bps, res = rule.resolution_s;
  if (!(ref > 0.0) || !std::isfinite(rule.base_owd_s)) return false;
  if (p.recv_s - group_first_recv > rule.max_burst_s) return false;
  const double packet_s = std::max(before.bytes, p.bytes) / ref;
  const double queued = (before.recv_s - before.send_s) - rule.base_owd_s;
  const double arrival_gap = p.recv_s - before.recv_s;
  return send_gap <= 1.5 * packet_s && queued >= send_gap + 2.0 * res + rule.queue_margin_s &&
         arrival_gap <= 1.5 * p.bytes / ref + 2.0 * res;
}

PacketReport group_packets(const PacketFeedback *packets, size_t count, const GroupingRule &rule,
                           const GroupTail *previous, GroupTail *tail) {
  const double res = rule.resolution_s;
  std::vector<PacketFeedback> rx, lost_pk;
  rx.reserve(count);
  size_t lost = 0;
  for (size_t i = 0; i < count; ++i) {
    const PacketFeedback &p = packets[i];
    if (p.lost || !std::isfinite(p.recv_s) || !std::isfinite(p.send_s)) {
      ++lost;
      if (std::isfinite(p.send_s)) lost_pk.push_back(p);
      continue;
    }
    rx.push_back(p);
  }
  PacketReport r;
  r.loss_fraction = static_cast<double>(lost) / count;
  std::sort(rx.begin(), rx.end(), by_send);
  std::sort(lost_pk.begin(), lost_pk.end(), by_send);
  if (tail && previous) *tail = *previous;
  if (rx.empty()) return r;
  // The first packet may continue the previous report's last group.
  const bool continued = previous && previous->valid && previous->last.send_s < rx.front().send_s &&
                         joins_group(previous->last, rx.front(), previous->group_first_recv, rule);
  double group_first_recv = continued ? previous->group_first_recv : rx.front().recv_s;
  size_t start = 0;
  for (size_t i = 1; i <= rx.size(); ++i) {
    if (i < rx.size() && joins_group(rx[i - 1], rx[i], group_first_recv, rule)) continue;
    r.groups.push_back(make_group(rx, start, i, lost_pk, res));
    if (i < rx.size()) group_first_recv = rx[i].recv_s;
    start = i;
  }
  r.groups.front().continued = continued;
  if (tail && !(tail->valid && tail->last.send_s >= rx.back().send_s)) {
    tail->valid = true;
    tail->last = rx.back();
    tail->group_first_recv = group_first_recv;
  }
  return r;
}

}  // namespace balance
