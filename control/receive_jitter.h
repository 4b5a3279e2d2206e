// SPDX-License-Identifier: LGPL-2.1-or-later
// How late a busy receiver stamps a burst: the lateness of link-paced
// bursts against the capacity estimate, x = R - max(S, b / C) (clipped at
// 0), over the last `window` bursts, and J, the `skip`+1-th largest of them
// (a high quantile that one or two late bursts, a link that narrowed, do
// not move).  A receiver thread that was off the CPU (another process
// on its cores, a renderer at the same priority) reads, and stamps, a burst
// late by up to the time it was away; on a loaded machine that happens to
// a large part of the bursts, so J is of the order of the stalls.  A burst
// counts as congestion only when it is later than gamma + J: the idea of
// GCC's adaptive threshold (Carlucci et al. 2016, draft-ietf-rmcat-gcc-02
// section 5.4: the threshold follows the noise of the path, so that jitter
// does not read as overuse), applied to a single burst's lateness.  A link
// that narrowed by a factor k makes a burst late by (k - 1) b / C, well
// beyond the stalls of a receiver; `skip` late bursts among `window` leave J
// at 0.  docs/design/bandwidth-estimation.md, section 7.
#pragma once

#include <cstddef>
#include <deque>

namespace balance {

class ReceiveJitter {
 public:
  explicit ReceiveJitter(size_t window = 40, size_t skip = 2) : window_(window), skip_(skip) {}

  void observe(double lateness_s);
  // J in seconds; 0 until window / 4 bursts (and more than skip) were seen.
  double jitter_s() const;

 private:
  size_t window_;
  size_t skip_;
  std::deque<double> late_;
};

}  // namespace balance
