// Resampling the segment finder runs on every frame without a pad (the frame
// fallback), written for its one case: OpenCV's INTER_AREA is general, and
// slower there.
#pragma once

#include <opencv2/core.hpp>

namespace vg {

// cv::resize(src, dst, {}, 1.0 / factor, 1.0 / factor, INTER_AREA) for an
// 8-bit image and a whole factor >= 2: each output pixel the mean of its
// factor x factor block, rounded as OpenCV rounds it.
void downscale_area(const cv::Mat& src, int factor, cv::Mat& dst);

}  // namespace vg
