// One thread's work for each kernel of the segment finder's frame search
// (edge_kernels.cu), for the device and the host: the area downscale by a
// whole factor, the 5x5 Gaussian (OpenCV's 8-bit fixed point, sigma from the
// size), the Sobel gradients, the magnitude histogram and Canny's thresholds
// from it, non-maximum suppression and one hysteresis step, all as
// vg::SegmentFinder::frame_edges makes them (OpenCV's default borders,
// BORDER_REFLECT_101). The grid tests (tests/cuda/test_edges_grid.cpp) run
// them over whole frames on the CPU against it, pixel for pixel.
#pragma once

#include <cmath>
#include <cstdint>

#include "binarize_ops.h"  // VG_HD

namespace vg::cuda_ops {

// OpenCV's BORDER_REFLECT_101: -1 -> 1, n -> n - 2 (one pixel wide is itself).
VG_HD inline int reflect_101(int i, int n) {
  if (n == 1) return 0;
  while (i < 0 || i >= n) i = i < 0 ? -i : 2 * n - 2 - i;  // as cv::borderInterpolate, for any reach
  return i;
}

// cv::resize(INTER_AREA) by a whole factor: the block's mean, rounded as
// OpenCV rounds it (factor 2: (sum + 2) >> 2; else the float mean, to nearest even).
VG_HD inline uint8_t area_mean_at(const uint8_t* src, int stride, int factor, int x, int y) {
  int sum = 0;
  for (int j = 0; j < factor; ++j) {
    const uint8_t* row = src + static_cast<long>(y * factor + j) * stride + x * factor;
    for (int i = 0; i < factor; ++i) sum += row[i];
  }
  if (factor == 2) return static_cast<uint8_t>((sum + 2) >> 2);
  const float v = rintf(static_cast<float>(sum) * (1.f / static_cast<float>(factor * factor)));
  return static_cast<uint8_t>(v < 0.f ? 0.f : (v > 255.f ? 255.f : v));
}

// The 5x5 Gaussian with sigma 0 is [1 4 6 4 1] / 16 each way, exact in
// OpenCV's fixed point: the row pass's sum (no rounding), then the column's,
// rounded once: (sum + 128) >> 8.
VG_HD inline int gauss5_row_at(const uint8_t* image, int stride, int width, int x, int y) {
  const uint8_t* row = image + static_cast<long>(y) * stride;
  return row[reflect_101(x - 2, width)] + 4 * row[reflect_101(x - 1, width)] + 6 * row[x] +
         4 * row[reflect_101(x + 1, width)] + row[reflect_101(x + 2, width)];
}

VG_HD inline uint8_t gauss5_column_at(const int* rows, int width, int height, int x, int y) {
  const int sum = rows[static_cast<long>(reflect_101(y - 2, height)) * width + x] +
                  4 * rows[static_cast<long>(reflect_101(y - 1, height)) * width + x] +
                  6 * rows[static_cast<long>(y) * width + x] +
                  4 * rows[static_cast<long>(reflect_101(y + 1, height)) * width + x] +
                  rows[static_cast<long>(reflect_101(y + 2, height)) * width + x];
  return static_cast<uint8_t>((sum + 128) >> 8);
}

// cv::Sobel(CV_16S, ksize 3) in x and in y.
VG_HD inline void sobel_at(const uint8_t* image, int width, int height, int x, int y, int16_t& gx, int16_t& gy) {
  const int xl = reflect_101(x - 1, width), xr = reflect_101(x + 1, width);
  const int yu = reflect_101(y - 1, height), yd = reflect_101(y + 1, height);
  auto p = [&](int xx, int yy) { return static_cast<int>(image[static_cast<long>(yy) * width + xx]); };
  gx = static_cast<int16_t>((p(xr, yu) - p(xl, yu)) + 2 * (p(xr, y) - p(xl, y)) + (p(xr, yd) - p(xl, yd)));
  gy = static_cast<int16_t>((p(xl, yd) - p(xl, yu)) + 2 * (p(x, yd) - p(x, yu)) + (p(xr, yd) - p(xr, yu)));
}

// The segment finder's auto-Canny histogram bin: half the L1 magnitude, to 1023.
constexpr int kMagnitudeBins = 1024;
VG_HD inline int magnitude_bin(int gx, int gy) {
  const int m = ((gx < 0 ? -gx : gx) + (gy < 0 ? -gy : gy)) >> 1;
  return m < kMagnitudeBins - 1 ? m : kMagnitudeBins - 1;
}

// The frame search's thresholds (SegmentFinder::frame_thresholds) from the
// histogram: high = max(30, 0.9 * the 98th percentile, frame_min_edge),
// low = 0.4 high, unless both are set; as Canny takes them, floored.
VG_HD inline void frame_canny_thresholds(const unsigned int* hist, int count, double canny_low, double canny_high,
                                         int frame_min_edge, int& low, int& high) {
  double lo = canny_low, hi = canny_high;
  if (lo <= 0 || hi <= 0) {
    const int target = count - count / 50;
    int acc = 0, p98 = 0;
    for (int i = 0; i < kMagnitudeBins; ++i) {
      acc += static_cast<int>(hist[i]);
      if (acc >= target) {
        p98 = i;
        break;
      }
    }
    hi = 2.0 * p98 * 0.45;
    if (hi < 30.0) hi = 30.0;
    if (hi < frame_min_edge) hi = frame_min_edge;
    lo = 0.4 * hi;
  }
  if (lo > hi) {  // as cv::Canny: the thresholds in either order
    const double t = lo;
    lo = hi;
    hi = t;
  }
  low = static_cast<int>(floor(lo));
  high = static_cast<int>(floor(hi));
}

// Canny's map values: maybe (a weak peak), no, edge.
constexpr uint8_t kCannyMaybe = 0, kCannyNo = 1, kCannyEdge = 2;

// Non-maximum suppression at (x, y), OpenCV's tangent test and tie rule, on
// the L1 magnitude (neighbours outside the image count 0).
VG_HD inline uint8_t canny_peak_at(const int16_t* dx, const int16_t* dy, int width, int height, int x, int y, int low,
                                   int high) {
  auto mag = [&](int xx, int yy) {
    if (xx < 0 || yy < 0 || xx >= width || yy >= height) return 0;
    const long i = static_cast<long>(yy) * width + xx;
    return (dx[i] < 0 ? -dx[i] : dx[i]) + (dy[i] < 0 ? -dy[i] : dy[i]);
  };
  const int m = mag(x, y);
  if (m <= low) return kCannyNo;
  const long i = static_cast<long>(y) * width + x;
  const int xs = dx[i], ys = dy[i];
  const int ax = xs < 0 ? -xs : xs;
  constexpr int kShift = 15;
  const long tg22 = static_cast<long>(0.4142135623730950488016887242097 * (1 << kShift) + 0.5);
  const long ay = static_cast<long>(ys < 0 ? -ys : ys) << kShift;
  const long tg22x = ax * tg22;
  bool peak;
  if (ay < tg22x) {
    peak = m > mag(x - 1, y) && m >= mag(x + 1, y);
  } else {
    const long tg67x = tg22x + (static_cast<long>(ax) << (kShift + 1));
    if (ay > tg67x) {
      peak = m > mag(x, y - 1) && m >= mag(x, y + 1);
    } else {
      const int s = (xs ^ ys) < 0 ? -1 : 1;
      peak = m > mag(x - s, y - 1) && m > mag(x + s, y + 1);
    }
  }
  if (!peak) return kCannyNo;
  return m > high ? kCannyEdge : kCannyMaybe;
}

// One hysteresis step at (x, y): a weak peak next to an edge (8-neighbours)
// becomes one. Repeated until nothing changes, it gives Canny's edges
// whatever the order (the weak peaks connected to a strong one).
VG_HD inline bool canny_grow_at(uint8_t* map, int width, int height, int x, int y) {
  const long i = static_cast<long>(y) * width + x;
  if (map[i] != kCannyMaybe) return false;
  for (int dy = -1; dy <= 1; ++dy)
    for (int dx = -1; dx <= 1; ++dx) {
      const int xx = x + dx, yy = y + dy;
      if ((dx || dy) && xx >= 0 && yy >= 0 && xx < width && yy < height &&
          map[static_cast<long>(yy) * width + xx] == kCannyEdge) {
        map[i] = kCannyEdge;
        return true;
      }
    }
  return false;
}

}  // namespace vg::cuda_ops
