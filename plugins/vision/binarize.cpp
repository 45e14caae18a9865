#include "binarize.h"

#include <opencv2/imgproc.hpp>

namespace vg {

cv::Mat gray_view(const FrameView& f, cv::Mat& storage) {
  auto* data = const_cast<uint8_t*>(f.planes[0]);
  switch (f.layout) {
    case PixelLayout::Gray8:
    case PixelLayout::I420:
    case PixelLayout::NV12:
      return cv::Mat(f.height, f.width, CV_8UC1, data, f.strides[0]);
    case PixelLayout::RGB:
      cv::cvtColor(cv::Mat(f.height, f.width, CV_8UC3, data, f.strides[0]), storage, cv::COLOR_RGB2GRAY);
      return storage;
    case PixelLayout::BGR:
      cv::cvtColor(cv::Mat(f.height, f.width, CV_8UC3, data, f.strides[0]), storage, cv::COLOR_BGR2GRAY);
      return storage;
    case PixelLayout::RGBA:
    case PixelLayout::RGBx:
      cv::cvtColor(cv::Mat(f.height, f.width, CV_8UC4, data, f.strides[0]), storage, cv::COLOR_RGBA2GRAY);
      return storage;
    case PixelLayout::BGRA:
    case PixelLayout::BGRx:
      cv::cvtColor(cv::Mat(f.height, f.width, CV_8UC4, data, f.strides[0]), storage, cv::COLOR_BGRA2GRAY);
      return storage;
  }
  return {};
}

void Binarizer::run(const cv::Mat& gray, BinarizeResult& out) const {
  CV_Assert(gray.type() == CV_8UC1);
  const int k = params_.blur_size;
  if (k > 1)
    cv::GaussianBlur(gray, out.blurred, cv::Size(k | 1, k | 1), params_.blur_sigma, params_.blur_sigma,
                     cv::BORDER_REPLICATE);
  else
    gray.copyTo(out.blurred);

  // Ink is dark on a light pad: the mask marks pixels below the threshold.
  const int type = params_.invert ? cv::THRESH_BINARY : cv::THRESH_BINARY_INV;
  switch (params_.method) {
    case ThresholdMethod::Otsu:
      out.threshold = cv::threshold(out.blurred, out.mask, 0, 255, type | cv::THRESH_OTSU);
      break;
    case ThresholdMethod::Fixed:
      out.threshold = cv::threshold(out.blurred, out.mask, params_.fixed_threshold, 255, type);
      break;
    case ThresholdMethod::Adaptive:
      cv::adaptiveThreshold(out.blurred, out.mask, 255, cv::ADAPTIVE_THRESH_MEAN_C, type,
                            params_.adaptive_block | 1, params_.adaptive_c);
      out.threshold = -1;
      break;
  }
}

}  // namespace vg
