// A plain reimplementation of the thesis's landing chain, for benchmarks only:
// OpenCV calls in the thesis's order with fixed parameters, no normalisation of
// the ring, no sub-pixel refinement, no whole-frame fallback. vguide's figures
// are reported beside this one, measured in the same run.
#pragma once

#include "vision/types.h"

#include <opencv2/core.hpp>

#include <vector>

namespace vg::bench {

struct BaselineTimes {
  double binarize_us = 0, ellipses_us = 0, segments_us = 0, join_us = 0, match_us = 0;
};

std::vector<Detection> thesis_detect(const cv::Mat& gray, BaselineTimes* times = nullptr);

}  // namespace vg::bench
