// What "the same answer as vg::Binarizer" means for the CUDA binarize stage,
// shared by the grid tests and the device tests: the blurred images differ
// by at most one grey level (OpenCV blurs 8-bit images in fixed point, the
// kernels in float), Otsu's levels by at most one, and the masks only where
// a pixel's blurred value is within one level of its side's threshold.
#pragma once

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include <cstdlib>

namespace vg::cuda_test {

struct BinarizeOutput {
  cv::Mat blurred, mask;
  int threshold = -1;
};

inline ::testing::AssertionResult same_binarization(const BinarizeOutput& reference, const BinarizeOutput& ours) {
  if (std::abs(reference.threshold - ours.threshold) > 1)
    return ::testing::AssertionFailure() << "Otsu level " << ours.threshold << ", reference " << reference.threshold;
  int blur_off = 0, mask_off = 0, mask_diff = 0;
  for (int y = 0; y < reference.mask.rows; ++y)
    for (int x = 0; x < reference.mask.cols; ++x) {
      const int b_ref = reference.blurred.at<uint8_t>(y, x), b_ours = ours.blurred.at<uint8_t>(y, x);
      if (std::abs(b_ref - b_ours) > 1) ++blur_off;
      if (reference.mask.at<uint8_t>(y, x) != ours.mask.at<uint8_t>(y, x)) {
        ++mask_diff;
        if (std::abs(b_ref - reference.threshold) > 1 && std::abs(b_ours - ours.threshold) > 1) ++mask_off;
      }
    }
  if (blur_off || mask_off)
    return ::testing::AssertionFailure() << blur_off << " blurred pixels more than one level off, " << mask_off
                                         << " mask pixels differ away from the threshold (of " << mask_diff
                                         << " differing)";
  return ::testing::AssertionSuccess() << mask_diff << " mask pixels differ, all at the threshold";
}

}  // namespace vg::cuda_test
