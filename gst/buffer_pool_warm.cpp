// SPDX-License-Identifier: LGPL-2.1-or-later
// Faulting in a buffer pool's next buffer (buffer_pool_warm.h).
#include "gst/buffer_pool_warm.h"

#include <unistd.h>

#include "gst/gst_raii.h"

namespace balance {

bool warm_next_pool_buffer(GstBufferPool *pool) {
  if (!pool || !gst_buffer_pool_is_active(pool)) return false;
  GstBufferPoolAcquireParams params{};
  params.flags = GST_BUFFER_POOL_ACQUIRE_FLAG_DONTWAIT;
  GstBuffer *buffer = nullptr;
  if (gst_buffer_pool_acquire_buffer(pool, &buffer, &params) != GST_FLOW_OK || !buffer) return false;
  bool ok = false;
  {
    BufferMap map(buffer, GST_MAP_WRITE);
    if (map) {
      const long page = sysconf(_SC_PAGESIZE);
      const gsize step = page > 0 ? static_cast<gsize>(page) : 4096;
      // The contents are the next frame's to write; only the mapping matters.
      volatile guint8 *p = map.data();
      for (gsize i = 0; i < map.size(); i += step) p[i] = 0;
      ok = true;
    }
  }
  gst_buffer_unref(buffer);  // back to the pool, its pages mapped
  return ok;
}

}  // namespace balance
