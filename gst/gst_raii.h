// SPDX-License-Identifier: LGPL-2.1-or-later
// RAII for GStreamer mappings: a mapping ends with its scope, on every path.
#pragma once

#include <gst/gst.h>
#include <gst/video/video.h>

namespace balance {

class BufferMap {
 public:
  BufferMap(GstBuffer *buffer, GstMapFlags flags) : buffer_(buffer) { ok_ = gst_buffer_map(buffer_, &info_, flags); }
  ~BufferMap() {
    if (ok_) gst_buffer_unmap(buffer_, &info_);
  }
  BufferMap(const BufferMap &) = delete;
  BufferMap &operator=(const BufferMap &) = delete;
  explicit operator bool() const { return ok_; }
  guint8 *data() const { return info_.data; }
  gsize size() const { return info_.size; }

 private:
  GstBuffer *buffer_;
  GstMapInfo info_{};
  bool ok_ = false;
};

class VideoFrameMap {
 public:
  VideoFrameMap(const GstVideoInfo *info, GstBuffer *buffer, GstMapFlags flags) {
    ok_ = gst_video_frame_map(&frame_, info, buffer, flags);
  }
  ~VideoFrameMap() {
    if (ok_) gst_video_frame_unmap(&frame_);
  }
  VideoFrameMap(const VideoFrameMap &) = delete;
  VideoFrameMap &operator=(const VideoFrameMap &) = delete;
  explicit operator bool() const { return ok_; }
  guint8 *plane(int i) const { return static_cast<guint8 *>(GST_VIDEO_FRAME_PLANE_DATA(&frame_, i)); }
  gint stride(int i) const { return GST_VIDEO_FRAME_PLANE_STRIDE(&frame_, i); }
  GstVideoFrame *get() { return &frame_; }

 private:
  GstVideoFrame frame_{};
  bool ok_ = false;
};

}  // namespace balance
