// Stage 1: grayscale, Gaussian blur, threshold. The mask is 255 where the
// pattern's ink is (dark pixels, or light ones with `invert`).
#pragma once

#include <opencv2/core.hpp>

namespace vg {

enum class PixelLayout { Gray8, I420, NV12, RGB, BGR, RGBA, BGRA, RGBx, BGRx };

// A view of one frame as it arrives; planes[0]/strides[0] is luma for I420/NV12.
struct FrameView {
  PixelLayout layout = PixelLayout::Gray8;
  int width = 0, height = 0;
  const uint8_t* planes[3] = {nullptr, nullptr, nullptr};
  int strides[3] = {0, 0, 0};
};

// Grayscale of a frame. For Gray8, I420 and NV12 this wraps the luma plane
// without copying; for packed RGB it converts into `storage`.
cv::Mat gray_view(const FrameView& frame, cv::Mat& storage);

// Otsu: two classes, ink below the threshold. Otsu3: three classes (ink, the
// ground's mid-tones, paper) and ink below the lower threshold, so a dark
// ground or a shadow does not join the ink. Fixed: a given level. Adaptive: the
// local mean minus an offset that grows with the frame's texture.
enum class ThresholdMethod { Otsu, Fixed, Adaptive, Otsu3 };

// The lower of the two thresholds that split a histogram of 256 bins into three
// classes with the largest between-class variance.
int otsu3_lower_threshold(const cv::Mat& gray);

struct BinarizeParams {
  int blur_size = 3;           // Gaussian kernel side (odd, 0 or 1 = no blur)
  double blur_sigma = 0.0;     // 0 = derived from the size, as OpenCV does
  // Adaptive by default: on the real MBZIRC frames and the generated set it
  // finds more pads than Otsu (shadows and grey ink split a global threshold),
  // with no more false positives; see tests/bench/README.md.
  ThresholdMethod method = ThresholdMethod::Adaptive;
  int fixed_threshold = 128;   // for Fixed
  int adaptive_block = 31;     // for Adaptive: odd neighbourhood side
  double adaptive_c = 10.0;    // for Adaptive: least offset below the local mean (grey levels)
  // For Adaptive: the offset grows with the frame's texture, to this many
  // times the median |pixel - local mean| when that is more than adaptive_c.
  // A grainy ground (asphalt, grass) then stays out of the mask, where a
  // fixed offset turns its grain into thousands of specks; ink on paper is
  // far darker than the grain. 0 = the fixed offset alone.
  double adaptive_noise_factor = 3.0;
  // ...but never above this (a frame or a search region filled by the pad
  // itself has large deviations from the mean everywhere: they are the
  // pattern's, not a ground's grain).
  double adaptive_max_offset = 40.0;
  bool invert = false;         // light ink on a dark pad
};

struct BinarizeResult {
  cv::Mat blurred;    // the blurred gray image the mask was thresholded from
  cv::Mat mask;       // CV_8U, 255 = ink
  cv::Mat mean;       // Adaptive: the local mean (reused between frames)
  double threshold = 0;  // the global threshold used (Otsu's or the fixed one)
  double offset = 0;     // Adaptive: the offset below the local mean that was used
};

class Binarizer {
 public:
  explicit Binarizer(BinarizeParams params = {}) : params_(params) {}
  const BinarizeParams& params() const { return params_; }
  // Reuses the result's buffers between frames (no allocation in steady state).
  void run(const cv::Mat& gray, BinarizeResult& out) const;

 private:
  BinarizeParams params_;
};

}  // namespace vg
