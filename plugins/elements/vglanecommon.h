// What the lane elements share: the frame in colour, as the lane masks need it.
#pragma once

#include <gst/video/video.h>
#include <opencv2/core.hpp>

namespace vgst {

// The frame as BGR: the frame's own memory for BGR, a conversion into
// `storage` otherwise (GRAY8 gives gray BGR: white paint only).
cv::Mat frame_bgr(GstVideoFrame* frame, cv::Mat& storage);

}  // namespace vgst

#include "vision/lane_mask.h"

#include <glib-object.h>

namespace vgst {

// The lane paint ranges of vision/lane_mask.h as properties, shared by
// vglanefinder and vgbinarize mode=lanes: white-s-max, white-v-min,
// yellow-h-min, yellow-h-max, yellow-s-min, yellow-v-min, gradient-min, with
// the property ids first_id .. first_id + kLaneMaskPropertyCount - 1.
constexpr guint kLaneMaskPropertyCount = 7;
void install_lane_mask_properties(GObjectClass* klass, guint first_id, const char* condition);
// False when `id` is not one of them.
bool set_lane_mask_property(vg::LaneMaskOptions& options, guint first_id, guint id, const GValue* value);
bool get_lane_mask_property(const vg::LaneMaskOptions& options, guint first_id, guint id, GValue* value);

}  // namespace vgst
