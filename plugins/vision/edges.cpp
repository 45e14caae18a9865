#include "edges.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

namespace vg {

void downscale_area(const cv::Mat& src, int factor, cv::Mat& dst) {
  CV_Assert(src.type() == CV_8UC1 && factor >= 2);
  const int w = cvRound(src.cols / double(factor)), h = cvRound(src.rows / double(factor));
  if (w * factor > src.cols || h * factor > src.rows) {  // a last, partial block: OpenCV's own rule
    cv::resize(src, dst, {}, 1.0 / factor, 1.0 / factor, cv::INTER_AREA);
    return;
  }
  dst.create(h, w, CV_8U);
  thread_local std::vector<int> sums;
  sums.assign(size_t(src.cols), 0);
  const float scale = 1.f / float(factor * factor);
  for (int y = 0; y < h; ++y) {
    std::fill(sums.begin(), sums.end(), 0);
    for (int k = 0; k < factor; ++k) {
      const uint8_t* s = src.ptr<uint8_t>(y * factor + k);
      for (int x = 0; x < w * factor; ++x) sums[size_t(x)] += s[x];
    }
    uint8_t* d = dst.ptr<uint8_t>(y);
    for (int x = 0; x < w; ++x) {
      int sum = 0;
      for (int k = 0; k < factor; ++k) sum += sums[size_t(x * factor + k)];
      d[x] = factor == 2 ? uint8_t((sum + 2) >> 2) : cv::saturate_cast<uint8_t>(float(sum) * scale);
    }
  }
}

}  // namespace vg
