// Lane paint masks: HSV colour ranges for white and yellow paint, and a
// horizontal-gradient mask for faint or worn paint. Plain C++ and OpenCV.
#pragma once

#include <opencv2/core.hpp>

namespace vg {

// Bits of a lane mask pixel: which test it passed.
enum LaneMaskBits : uint8_t {
  kLaneMaskWhite = 1 << 0,
  kLaneMaskYellow = 1 << 1,
  kLaneMaskGradient = 1 << 2,
  kLaneMaskRidge = 1 << 3,
};

// HSV in OpenCV's ranges: H 0..180, S and V 0..255.
struct LaneMaskOptions {
  // White paint: little saturation, bright.
  int white_s_max = 60;
  int white_v_min = 185;
  // Yellow paint: a hue band, saturated enough to tell from grey concrete.
  int yellow_h_min = 12;
  int yellow_h_max = 38;
  int yellow_s_min = 70;
  int yellow_v_min = 110;
  // |d/dx| of V (Sobel 3x3) at least this: a gradient pixel. 0 = no gradient mask.
  int gradient_min = 0;
  // A ridge pixel: brighter by at least ridge_min than the road ridge_reach_px
  // to its left and to its right alike (paint in shadow, on pale concrete,
  // worn). Needs paint of about one width everywhere, so it suits the
  // bird's-eye view; 0 = no ridge mask.
  int ridge_min = 0;
  int ridge_reach_px = 8;
};

// A CV_8U mask of LaneMaskBits for a BGR image (0 = no paint).
void make_lane_mask(const cv::Mat& bgr, const LaneMaskOptions& options, cv::Mat& mask);

}  // namespace vg
