// SPDX-License-Identifier: LGPL-2.1-or-later
#include "gst/steering.h"

#include <vector>

GstQuery *volray_steering_query_new(void) {
  return gst_query_new_custom(GST_QUERY_CUSTOM,
                              gst_structure_new(VOLRAY_STEERING_QUERY, "steering", G_TYPE_BOOLEAN, FALSE, nullptr));
}

gboolean volray_steering_query_is(GstQuery *query) {
  if (GST_QUERY_TYPE(query) != GST_QUERY_CUSTOM) return FALSE;
  const GstStructure *s = gst_query_get_structure(query);
  return s && gst_structure_has_name(s, VOLRAY_STEERING_QUERY);
}

gboolean volray_steering_query_parse(GstQuery *query) {
  gboolean steering = FALSE;
  if (!volray_steering_query_is(query)) return FALSE;
  gst_structure_get_boolean(gst_query_get_structure(query), "steering", &steering);
  return steering;
}

void volray_steering_query_set_steering(GstQuery *query, gboolean steering) {
  GstStructure *s = gst_query_writable_structure(query);
  gst_structure_set(s, "steering", G_TYPE_BOOLEAN, steering, nullptr);
}

gboolean volray_steering_query_samples_only(GstQuery *query) {
  gboolean samples_only = FALSE;
  if (!volray_steering_query_is(query)) return FALSE;
  gst_structure_get_boolean(gst_query_get_structure(query), "samples-only", &samples_only);
  return samples_only;
}

void volray_steering_query_set_samples_only(GstQuery *query, gboolean samples_only) {
  GstStructure *s = gst_query_writable_structure(query);
  gst_structure_set(s, "samples-only", G_TYPE_BOOLEAN, samples_only, nullptr);
}

GstEvent *volray_plan_event_new(guint64 request_id, guint iteration, gboolean done, const guint32 *blocks,
                                gsize n_blocks, guint64 ray_budget) {
  std::vector<guint8> le(n_blocks * 4);
  for (gsize i = 0; i < n_blocks; ++i) GST_WRITE_UINT32_LE(le.data() + 4 * i, blocks[i]);
  GBytes *bytes = g_bytes_new(le.data(), le.size());
  GstStructure *s = gst_structure_new(VOLRAY_PLAN_EVENT, "request-id", G_TYPE_UINT64, request_id, "iteration",
                                      G_TYPE_UINT, iteration, "done", G_TYPE_BOOLEAN, done, "blocks", G_TYPE_BYTES,
                                      bytes, "ray-budget", G_TYPE_UINT64, ray_budget, nullptr);
  g_bytes_unref(bytes);
  return gst_event_new_custom(GST_EVENT_CUSTOM_UPSTREAM, s);
}

gboolean volray_plan_event_is(GstEvent *event) {
  if (GST_EVENT_TYPE(event) != GST_EVENT_CUSTOM_UPSTREAM) return FALSE;
  const GstStructure *s = gst_event_get_structure(event);
  return s && gst_structure_has_name(s, VOLRAY_PLAN_EVENT);
}
