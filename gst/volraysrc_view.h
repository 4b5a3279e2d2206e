// SPDX-License-Identifier: LGPL-2.1-or-later
// "The same view" for volraysrc: whether a new request asks for the image the
// finished frame already shows (camera, data, time step, transfer function,
// window, clip box, shading, step, background).  A client that asks again for
// the view it has (volraynav repeating a request that was slow to answer, a
// web page sending its camera again, eval-bench's first request) then gets
// the finished frame under the new request, refined on where it was, instead
// of a frame started again from nothing: a still view converges to the exact
// image whatever the request ids.  Any difference is a new view, and starts
// a new frame at once.  The size is not compared here: new caps invalidate
// the frame (FrameScheduler::invalidate).
#pragma once

#include "gst/volraysrc_settings.h"

namespace balance {

// True when `a` and `b` ask for the same image (every setting that starts a
// new frame when it changes, compared exactly).
bool same_view(const VolraySrcSettings &a, const VolraySrcSettings &b);

}  // namespace balance
