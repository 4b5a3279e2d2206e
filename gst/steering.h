// SPDX-License-Identifier: LGPL-2.1-or-later
// The steering protocol between volraysrc and a downstream controller
// (balanceenc).  docs/design/protocols.md describes it in prose.
//
// 1. Once per stream (after caps), volraysrc sends the custom downstream query
//    "volray-steering".  A controller answers it by setting the boolean field
//    "steering" to TRUE; nobody answering means nobody steers.
// 2. While steered, volraysrc pushes one buffer per refinement iteration with a
//    GstVolrayMeta.  The controller answers each with the custom upstream event
//    "volray-plan":
//      request-id  guint64  the request of the buffer it answers
//      iteration   guint    the iteration it answers
//      done        gboolean TRUE: the frame is finished, start the newest request
//      blocks      GBytes   block indices (guint32, little endian) to advance by
//                           one level in the next iteration (may be empty)
//      ray-budget  guint64  rays the next iteration may cast (0 = no limit)
//    A plan for an older request or iteration is ignored.  If no plan arrives
//    within `plan-timeout`, volraysrc stops waiting and refines on its own.
// 3. A controller that reads only the sampled pixels of blocks at levels 0..4
//    (the codec's sparse DCT takes the samples, not the reconstruction) also
//    sets the boolean "samples-only" of the query to TRUE: volraysrc then
//    leaves the unsampled pixels of those blocks unreconstructed (background)
//    in the iteration buffers, which saves the reconstruction (most of the
//    resolve time at large frames, docs/results/iteration-cost.md).
#pragma once

#include <gst/gst.h>

#define VOLRAY_STEERING_QUERY "volray-steering"
#define VOLRAY_PLAN_EVENT "volray-plan"

G_BEGIN_DECLS

// Query helpers.
GstQuery *volray_steering_query_new(void);
gboolean volray_steering_query_parse(GstQuery *query);  // TRUE if somebody steers
gboolean volray_steering_query_is(GstQuery *query);
void volray_steering_query_set_steering(GstQuery *query, gboolean steering);
gboolean volray_steering_query_samples_only(GstQuery *query);  // TRUE if the controller set it
void volray_steering_query_set_samples_only(GstQuery *query, gboolean samples_only);

// Plan event helpers.  `blocks` may be NULL when n_blocks is 0.
GstEvent *volray_plan_event_new(guint64 request_id, guint iteration, gboolean done, const guint32 *blocks,
                                gsize n_blocks, guint64 ray_budget);
gboolean volray_plan_event_is(GstEvent *event);

G_END_DECLS
