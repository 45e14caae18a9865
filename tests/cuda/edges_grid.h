// The frame search's kernels' per-thread functions over a whole frame on the
// CPU, in the kernels' order: shared by the grid test and the device test.
#pragma once

#include "kernels/edge_ops.h"
#include "vision/segment_finder.h"

#include <opencv2/core.hpp>

#include <vector>

namespace vgtest {

inline vg::SegmentFinder::FrameEdges grid_frame_edges(const vg::SegmentFinder& finder, const cv::Mat& gray) {
  using namespace vg::cuda_ops;
  vg::SegmentFinder::FrameEdges out;
  out.factor = finder.frame_factor(gray.size());
  const int f = out.factor;
  const int w = f > 1 ? cvRound(gray.cols / double(f)) : gray.cols, h = f > 1 ? cvRound(gray.rows / double(f)) : gray.rows;
  cv::Mat small(h, w, CV_8U);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      small.at<uint8_t>(y, x) = f > 1 ? area_mean_at(gray.data, int(gray.step), f, x, y) : gray.at<uint8_t>(y, x);
  std::vector<int> rows(size_t(w) * h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) rows[size_t(y) * w + x] = gauss5_row_at(small.data, int(small.step), w, x, y);
  cv::Mat blurred(h, w, CV_8U);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) blurred.at<uint8_t>(y, x) = gauss5_column_at(rows.data(), w, h, x, y);
  out.size = {w, h};
  out.dx.create(h, w, CV_16S);
  out.dy.create(h, w, CV_16S);
  std::vector<unsigned int> hist(kMagnitudeBins, 0);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      int16_t gx, gy;
      sobel_at(blurred.data, w, h, x, y, gx, gy);
      out.dx.at<int16_t>(y, x) = gx;
      out.dy.at<int16_t>(y, x) = gy;
      ++hist[size_t(magnitude_bin(gx, gy))];
    }
  const vg::SegmentParams& p = finder.params();
  int low, high;
  frame_canny_thresholds(hist.data(), w * h, p.canny_low, p.canny_high, p.frame_min_edge, low, high);
  cv::Mat map(h, w, CV_8U);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      map.at<uint8_t>(y, x) = canny_peak_at(out.dx.ptr<int16_t>(), out.dy.ptr<int16_t>(), w, h, x, y, low, high);
  for (bool changed = true; changed;) {
    changed = false;
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) changed = canny_grow_at(map.data, w, h, x, y) || changed;
  }
  const cv::Mat region = finder.frame_region({w, h});
  out.edges.create(h, w, CV_8U);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      out.edges.at<uint8_t>(y, x) =
          map.at<uint8_t>(y, x) == kCannyEdge && (region.empty() || region.at<uint8_t>(y, x)) ? 255 : 0;
  return out;
}

}  // namespace vgtest
