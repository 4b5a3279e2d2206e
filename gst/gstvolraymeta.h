// SPDX-License-Identifier: LGPL-2.1-or-later
// GstVolrayMeta: what volraysrc knows about each buffer it pushes.  balanceenc
// reads it to know each block's level (which samples are real) and what the
// iteration cost; any other element may ignore it.
#pragma once

#include <gst/gst.h>

G_BEGIN_DECLS

#define GST_VOLRAY_META_API_TYPE (gst_volray_meta_api_get_type())
#define GST_VOLRAY_META_INFO (gst_volray_meta_get_info())

typedef struct _GstVolrayMeta {
  GstMeta meta;

  guint64 request_id;  // frame request this buffer belongs to (newest wins)
  guint iteration;     // 0-based refinement iteration within the request
  gboolean final;      // TRUE when no further iteration of this request follows
  // Sequence number of the newest remote frame request (back channel) this frame
  // answers, 0 when none: lets a client measure request-to-display latency.
  guint64 client_request;
  // When the newest request this frame answers was made: g_get_monotonic_time()
  // in nanoseconds (0 = unknown, e.g. the first frame).  A controller counts its
  // latency budget from here, including the wait before rendering began.
  guint64 request_time;
  // The client's newest latency report (frame_request.h, version 2): the tag
  // (as client_request) of a request of its that a frame answered, 0 = none
  // yet, and the latency it measured for it, request sent to the answering
  // frame decoded, in ns.  The same report rides on every buffer until a newer
  // one comes; balanceenc matches it with the arrival it planned for that frame.
  guint64 reported_request;
  guint64 reported_latency;

  guint blocks_x, blocks_y;  // ceil(width / 8), ceil(height / 8)
  guint8 *levels;            // blocks_x * blocks_y levels 0..7, row-major, owned

  // Cost of this iteration alone, and of the whole request so far.
  guint64 rays, samples;
  GstClockTime render_time;
  guint64 total_rays, total_samples;
  GstClockTime total_render_time;

  // Where the rest of the iteration's time went on the source's side (for the
  // per-iteration cost table, docs/results/iteration-cost.md): resolving and reading
  // back the image, building this buffer (copy, meta), and how long the
  // source waited for the plan of the previous iteration after pushing it.
  GstClockTime resolve_time, output_time, plan_wait_time;
  // g_get_monotonic_time() in ns when the buffer was pushed (0: unknown), so
  // a downstream element can measure the hand-off.
  guint64 pushed_at;
} GstVolrayMeta;

GType gst_volray_meta_api_get_type(void);
const GstMetaInfo *gst_volray_meta_get_info(void);

// Adds a meta with room for blocks_x * blocks_y levels (zeroed).
GstVolrayMeta *gst_buffer_add_volray_meta(GstBuffer *buffer, guint blocks_x, guint blocks_y);

#define gst_buffer_get_volray_meta(b) ((GstVolrayMeta *)gst_buffer_get_meta((b), GST_VOLRAY_META_API_TYPE))

G_END_DECLS
