// SPDX-License-Identifier: LGPL-2.1-or-later
// The user of every run, in this process or in the netns client child: the
// source's first frame and `warm_up` requests for poses -warm_up .. -1 of the
// same orbit, paced like the rest (start-up is not measured), then pose after
// pose along the orbit, the next request when the previous frame was shown but
// not before one latency target after the previous request.
#pragma once

#include <algorithm>
#include <chrono>
#include <thread>

#include "tools/eval-bench/bench_types.h"

namespace balance::eval {

// `await_frame(deadline, img, rec, shown_at)` waits for the first frame of a
// request newer than the last one shown; `before_request(k)` runs when pose k
// is due, before the request is made and timed (the steps scenario changes the
// link there); `request(k)` asks for pose k; `on_frame(k, img, rec)` gets each
// shown frame with its latency and request time set.  A request whose frame
// never comes counts in res.requested only.  False if the warm-up frame never
// came.
template <class Await, class Request, class OnFrame, class BeforeRequest>
bool play_user(int poses, int warm_up, double T, RunResult &res, Await await_frame, Request request, OnFrame on_frame,
               BeforeRequest before_request) {
  Image img;
  FrameRecord warm;
  double shown = now_s();
  if (!await_frame(now_s() + 10.0, img, warm, shown)) return false;
  double last_request = shown - T;
  for (int k = -warm_up; k < poses; ++k) {
    const double at = std::max(last_request + T, shown);
    while (now_s() < at) std::this_thread::sleep_for(std::chrono::microseconds(500));
    if (k >= 0) before_request(k);
    last_request = now_s();
    request(k);
    if (k < 0) {  // warm-up: not scored; a warm-up frame that never comes ends the run
      if (!await_frame(last_request + 20 * T + 5.0, img, warm, shown)) return false;
      continue;
    }
    res.requested++;
    FrameRecord rec;
    if (!await_frame(last_request + 20 * T + 5.0, img, rec, shown)) continue;  // never shown
    rec.latency = shown - last_request;
    rec.requested_at = last_request;
    on_frame(k, img, rec);
  }
  return true;
}

template <class Await, class Request, class OnFrame>
bool play_user(int poses, int warm_up, double T, RunResult &res, Await await_frame, Request request, OnFrame on_frame) {
  return play_user(poses, warm_up, T, res, await_frame, request, on_frame, [](int) {});
}

}  // namespace balance::eval
