// SPDX-License-Identifier: LGPL-2.1-or-later
#include "gst/gstvolraymeta.h"

#include <gst/video/video.h>

#include <cstring>

GType gst_volray_meta_api_get_type(void) {
  static GType type = 0;
  static const gchar *tags[] = {GST_META_TAG_VIDEO_STR, nullptr};
  if (g_once_init_enter(&type)) {
    // The plugin and programs that link this file (tests, tools) each hold a
    // copy: whoever comes second finds the type already registered.
    GType t = g_type_from_name("GstVolrayMetaAPI");
    if (!t) t = gst_meta_api_type_register("GstVolrayMetaAPI", tags);
    g_once_init_leave(&type, t);
  }
  return type;
}

static gboolean volray_meta_init(GstMeta *meta, gpointer, GstBuffer *) {
  auto *m = reinterpret_cast<GstVolrayMeta *>(meta);
  m->request_id = 0;
  m->iteration = 0;
  m->final = FALSE;
  m->client_request = 0;
  m->request_time = 0;
  m->reported_request = m->reported_latency = 0;
  m->blocks_x = m->blocks_y = 0;
  m->levels = nullptr;
  m->rays = m->samples = m->total_rays = m->total_samples = 0;
  m->render_time = m->total_render_time = 0;
  m->resolve_time = m->output_time = m->plan_wait_time = 0;
  m->pushed_at = 0;
  return TRUE;
}

static void volray_meta_free(GstMeta *meta, GstBuffer *) {
  auto *m = reinterpret_cast<GstVolrayMeta *>(meta);
  g_free(m->levels);
  m->levels = nullptr;
}

static gboolean volray_meta_transform(GstBuffer *dest, GstMeta *meta, GstBuffer *, GQuark type, gpointer) {
  auto *src = reinterpret_cast<GstVolrayMeta *>(meta);
  // Level maps describe pixel positions: only plain copies keep them valid.
  if (!GST_META_TRANSFORM_IS_COPY(type)) return FALSE;
  GstVolrayMeta *d = gst_buffer_add_volray_meta(dest, src->blocks_x, src->blocks_y);
  if (!d) return FALSE;
  GstMeta header = d->meta;
  guint8 *levels = d->levels;
  *d = *src;
  d->meta = header;
  d->levels = levels;
  if (src->levels) std::memcpy(d->levels, src->levels, static_cast<size_t>(src->blocks_x) * src->blocks_y);
  return TRUE;
}

const GstMetaInfo *gst_volray_meta_get_info(void) {
  static const GstMetaInfo *info = nullptr;
  if (g_once_init_enter(&info)) {
    const GstMetaInfo *mi = gst_meta_get_info("GstVolrayMeta");
    if (!mi)
      mi = gst_meta_register(GST_VOLRAY_META_API_TYPE, "GstVolrayMeta", sizeof(GstVolrayMeta), volray_meta_init,
                             volray_meta_free, volray_meta_transform);
    g_once_init_leave(&info, mi);
  }
  return info;
}

GstVolrayMeta *gst_buffer_add_volray_meta(GstBuffer *buffer, guint blocks_x, guint blocks_y) {
  g_return_val_if_fail(GST_IS_BUFFER(buffer), nullptr);
  auto *m = reinterpret_cast<GstVolrayMeta *>(gst_buffer_add_meta(buffer, GST_VOLRAY_META_INFO, nullptr));
  if (!m) return nullptr;
  m->blocks_x = blocks_x;
  m->blocks_y = blocks_y;
  m->levels = static_cast<guint8 *>(g_malloc0(static_cast<gsize>(blocks_x) * blocks_y + 1));
  return m;
}
