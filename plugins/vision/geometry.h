// Sub-pixel helpers the stages share. Plain C++ and OpenCV.
#pragma once

#include <opencv2/core.hpp>

#include <cmath>
#include <vector>

namespace vg {

// Grey level at a sub-pixel point of a CV_8UC1 image (bilinear); -1 off the image.
inline float bilinear(const cv::Mat& gray, cv::Point2f p) {
  const int x0 = int(std::floor(p.x)), y0 = int(std::floor(p.y));
  if (x0 < 0 || y0 < 0 || x0 + 1 >= gray.cols || y0 + 1 >= gray.rows) return -1.f;
  const float fx = p.x - float(x0), fy = p.y - float(y0);
  const uint8_t* r0 = gray.ptr<uint8_t>(y0) + x0;
  const uint8_t* r1 = gray.ptr<uint8_t>(y0 + 1) + x0;
  return (1 - fy) * ((1 - fx) * r0[0] + fx * r0[1]) + fy * ((1 - fx) * r1[0] + fx * r1[1]);
}

// Total least squares line through `points`, then fitted once more without the
// points farther than `outlier` from the first line (a corner or a neighbouring
// edge caught by an edge search). False when fewer than `min_points` remain.
// `points` loses the outliers.
bool fit_line_robust(std::vector<cv::Point2f>& points, float outlier, size_t min_points, cv::Point2f& point,
                     cv::Point2f& dir);

}  // namespace vg
