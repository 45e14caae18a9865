#include "lane_mask.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>

namespace vg {

void make_lane_mask(const cv::Mat& bgr, const LaneMaskOptions& options, cv::Mat& mask) {
  CV_Assert(bgr.type() == CV_8UC3);
  cv::Mat hsv;
  cv::cvtColor(bgr, hsv, cv::COLOR_BGR2HSV);
  mask.create(bgr.size(), CV_8U);
  for (int y = 0; y < hsv.rows; ++y) {
    const uint8_t* p = hsv.ptr<uint8_t>(y);
    uint8_t* m = mask.ptr<uint8_t>(y);
    for (int x = 0; x < hsv.cols; ++x, p += 3) {
      const int h = p[0], s = p[1], v = p[2];
      uint8_t bits = 0;
      if (s <= options.white_s_max && v >= options.white_v_min) bits |= kLaneMaskWhite;
      if (h >= options.yellow_h_min && h <= options.yellow_h_max && s >= options.yellow_s_min &&
          v >= options.yellow_v_min)
        bits |= kLaneMaskYellow;
      m[x] = bits;
    }
  }
  if (options.ridge_min > 0) {
    const int reach = options.ridge_reach_px;
    for (int y = 0; y < hsv.rows; ++y) {
      const uint8_t* p = hsv.ptr<uint8_t>(y);
      uint8_t* m = mask.ptr<uint8_t>(y);
      for (int x = reach; x < hsv.cols - reach; ++x) {
        const int v = p[3 * x + 2];
        const int left = p[3 * (x - reach) + 2], right = p[3 * (x + reach) + 2];
        // Black outside the warped frame is no road to compare with.
        if (left > 0 && right > 0 && v - std::max(left, right) >= options.ridge_min) m[x] |= kLaneMaskRidge;
      }
    }
  }
  if (options.gradient_min > 0) {
    cv::Mat value, gradient;
    cv::extractChannel(hsv, value, 2);
    cv::Sobel(value, gradient, CV_16S, 1, 0, 3);
    cv::Mat strong = cv::abs(gradient) >= options.gradient_min;  // 0 or 255
    mask |= strong & kLaneMaskGradient;
  }
}

}  // namespace vg
