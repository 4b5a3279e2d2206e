// SPDX-License-Identifier: LGPL-2.1-or-later
// Faulting in a buffer pool's next buffer while the element is idle.
//
// A pool's buffers are allocated on first use, and their pages are mapped on
// first write: the first frame decoded into a fresh 1024x600 RGBA buffer took
// 7.5 ms in balancedec against 1.5 ms into one written before (2.4 MB of page
// faults on the 2-core VM; eval-bench cpu1024 over netns, the client's first
// frame after the source's).  A sink that keeps the last frame (basesink's
// last-sample, a queue) holds the first buffer until the next frame arrives,
// so that next frame -- the viewer's first interaction -- always lands in a
// fresh one, and was late for its latency target by that much.
#pragma once

#include <gst/gst.h>

namespace balance {

// Takes a free buffer of `pool` without waiting (one being allocated, when
// every buffer is out), writes one byte in each of its memory pages and gives
// it back.  False where the pool had none to give or it cannot be mapped.
bool warm_next_pool_buffer(GstBufferPool *pool);

}  // namespace balance
