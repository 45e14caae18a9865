// What the lane elements share: the frame in colour, as the lane masks need it.
#pragma once

#include <gst/video/video.h>
#include <opencv2/core.hpp>

namespace vgst {

// The frame as BGR: the frame's own memory for BGR, a conversion into
// `storage` otherwise (GRAY8 gives gray BGR: white paint only).
cv::Mat frame_bgr(GstVideoFrame* frame, cv::Mat& storage);

}  // namespace vgst
