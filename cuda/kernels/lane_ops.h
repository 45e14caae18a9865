// One thread's work for each lane kernel (lane_kernels.cu), written once for
// the device and the host, as binarize_ops.h: the bird's-eye remap with
// OpenCV's fixed-point bilinear tables, OpenCV's 8-bit BGR->HSV, the paint
// bits of vg::make_lane_mask (white, yellow, ridge, gradient), and the
// near-field view's nearest-neighbour sampling. The grid tests
// (tests/cuda/test_lanes_grid.cpp) run them over whole frames on the CPU and
// compare with vg::LaneFinder's masks, bit for bit. No CUDA header is needed.
#pragma once

#include <cmath>
#include <cstdint>

#include "binarize_ops.h"  // VG_HD, PackedLayout

namespace vg::cuda_ops {

// ---- the bird's-eye remap -------------------------------------------------

// OpenCV's INTER_TAB_SIZE and INTER_REMAP_COEF_BITS: a sub-pixel position is
// one of 32 x 32, each with four 15-bit weights.
constexpr int kInterTabSize = 32;
constexpr int kRemapCoefBits = 15;
constexpr int kRemapTableEntries = kInterTabSize * kInterTabSize * 4;

// OpenCV's fixed-point bilinear table (initInterTab2D for INTER_LINEAR): the
// float products rounded, then the largest or smallest of each four nudged so
// that they sum to exactly 1 << 15. Kept in 32 bits: the whole-pixel entry's
// weight is 1 << 15 itself, one more than a short holds (any 8-bit sample
// comes out unchanged either way, as cv::remap gives it). Host only; uploaded once.
inline void make_bilinear_table(int32_t* table) {
  for (int i = 0; i < kInterTabSize; ++i) {
    const float fy = static_cast<float>(i) * (1.f / kInterTabSize);
    const float vy[2] = {1.f - fy, fy};
    for (int j = 0; j < kInterTabSize; ++j) {
      const float fx = static_cast<float>(j) * (1.f / kInterTabSize);
      const float vx[2] = {1.f - fx, fx};
      int32_t* w = table + (i * kInterTabSize + j) * 4;
      int sum = 0;
      for (int k1 = 0; k1 < 2; ++k1)
        for (int k2 = 0; k2 < 2; ++k2) {
          const float v = vy[k1] * vx[k2];
          w[k1 * 2 + k2] = static_cast<int32_t>(std::lrint(v * (1 << kRemapCoefBits)));
          sum += w[k1 * 2 + k2];
        }
      const int diff = sum - (1 << kRemapCoefBits);
      if (diff != 0) {
        int lo = 0, hi = 0;  // indices of the smallest and the largest weight
        for (int k = 1; k < 4; ++k) {
          if (w[k] < w[lo]) lo = k;
          else if (w[k] > w[hi]) hi = k;
        }
        if (diff < 0) w[hi] -= diff;
        else w[lo] -= diff;
      }
    }
  }
}

// One pixel of cv::remap(src, dst, map1, map2, INTER_LINEAR, BORDER_CONSTANT
// with 0) for an 8-bit frame of `channels` bytes a pixel: (sx, sy) from map1,
// `index` (fy * 32 + fx) from map2. Samples outside the frame count as 0.
VG_HD inline void remap_linear_at(const uint8_t* src, int stride, int channels, int width, int height, int sx,
                                  int sy, int index, const int32_t* table, uint8_t* out) {
  const int32_t* w = table + (index & (kInterTabSize * kInterTabSize - 1)) * 4;
  const bool x0 = sx >= 0 && sx < width, x1 = sx + 1 >= 0 && sx + 1 < width;
  const bool y0 = sy >= 0 && sy < height, y1 = sy + 1 >= 0 && sy + 1 < height;
  const uint8_t* r0 = src + static_cast<long>(sy) * stride;
  const uint8_t* r1 = r0 + stride;
  for (int c = 0; c < channels; ++c) {
    const int v0 = x0 && y0 ? r0[sx * channels + c] : 0;
    const int v1 = x1 && y0 ? r0[(sx + 1) * channels + c] : 0;
    const int v2 = x0 && y1 ? r1[sx * channels + c] : 0;
    const int v3 = x1 && y1 ? r1[(sx + 1) * channels + c] : 0;
    const int sum = v0 * w[0] + v1 * w[1] + v2 * w[2] + v3 * w[3];
    const int v = (sum + (1 << (kRemapCoefBits - 1))) >> kRemapCoefBits;
    out[c] = static_cast<uint8_t>(v < 0 ? 0 : (v > 255 ? 255 : v));
  }
}

// ---- colour ---------------------------------------------------------------

// OpenCV's 8-bit RGB2HSV_b tables (hsv_shift 12, hue range 180).
constexpr int kHsvShift = 12;
struct HsvTables {
  int sdiv[256];
  int hdiv[256];
};

inline void make_hsv_tables(HsvTables& t) {
  t.sdiv[0] = t.hdiv[0] = 0;
  for (int i = 1; i < 256; ++i) {
    t.sdiv[i] = static_cast<int>(std::lrint((255 << kHsvShift) / (1. * i)));
    t.hdiv[i] = static_cast<int>(std::lrint((180 << kHsvShift) / (6. * i)));
  }
}

// cv::cvtColor(COLOR_BGR2HSV) of one 8-bit pixel: H 0..179, S and V 0..255.
VG_HD inline void bgr_to_hsv(int b, int g, int r, const int* sdiv, const int* hdiv, int& h, int& s, int& v) {
  v = b > g ? b : g;
  v = v > r ? v : r;
  int vmin = b < g ? b : g;
  vmin = vmin < r ? vmin : r;
  const int diff = v - vmin;
  const int vr = v == r ? -1 : 0;
  const int vg = v == g ? -1 : 0;
  s = (diff * sdiv[v] + (1 << (kHsvShift - 1))) >> kHsvShift;
  h = (vr & (g - b)) + (~vr & ((vg & (b - r + 2 * diff)) + ((~vg) & (r - g + 4 * diff))));
  h = (h * hdiv[diff] + (1 << (kHsvShift - 1))) >> kHsvShift;
  h += h < 0 ? 180 : 0;
}

// vg::LaneMaskOptions, by value for a kernel argument (vision/lane_mask.h).
struct LaneMaskParams {
  int white_s_max = 60, white_v_min = 185;
  int yellow_h_min = 12, yellow_h_max = 38, yellow_s_min = 70, yellow_v_min = 110;
  int gradient_min = 0;
  int ridge_min = 0, ridge_reach_px = 8;
};

// The bits of vg::LaneMaskBits.
constexpr uint8_t kWhiteBit = 1 << 0, kYellowBit = 1 << 1, kGradientBit = 1 << 2, kRidgeBit = 1 << 3;

VG_HD inline uint8_t colour_bits(int h, int s, int v, const LaneMaskParams& p) {
  uint8_t bits = 0;
  if (s <= p.white_s_max && v >= p.white_v_min) bits |= kWhiteBit;
  if (h >= p.yellow_h_min && h <= p.yellow_h_max && s >= p.yellow_s_min && v >= p.yellow_v_min) bits |= kYellowBit;
  return bits;
}

// The ridge bit of pixel x of a row of V: brighter by ridge_min than the road
// ridge_reach_px to its left and to its right alike (0 there: outside the view).
VG_HD inline uint8_t ridge_bit(const uint8_t* value_row, int x, int width, const LaneMaskParams& p) {
  const int reach = p.ridge_reach_px;
  if (p.ridge_min <= 0 || x < reach || x >= width - reach) return 0;
  const int v = value_row[x], left = value_row[x - reach], right = value_row[x + reach];
  return left > 0 && right > 0 && v - (left > right ? left : right) >= p.ridge_min ? kRidgeBit : 0;
}

// OpenCV's BORDER_REFLECT_101 (Sobel's default): -1 -> 1, n -> n - 2.
VG_HD inline int reflect101(int i, int n) {
  if (n == 1) return 0;
  while (i < 0 || i >= n) i = i < 0 ? -i : 2 * n - 2 - i;  // as cv::borderInterpolate
  return i;
}

// The gradient bit: |cv::Sobel(V, CV_16S, 1, 0, 3)| >= gradient_min.
VG_HD inline uint8_t gradient_bit(const uint8_t* value, int stride, int width, int height, int x, int y,
                                  const LaneMaskParams& p) {
  if (p.gradient_min <= 0) return 0;
  const int xl = reflect101(x - 1, width), xr = reflect101(x + 1, width);
  int gx = 0;
  for (int k = -1; k <= 1; ++k) {
    const uint8_t* row = value + static_cast<long>(reflect101(y + k, height)) * stride;
    gx += (k == 0 ? 2 : 1) * (row[xr] - row[xl]);
  }
  return (gx < 0 ? -gx : gx) >= p.gradient_min ? kGradientBit : 0;
}

// ---- the near field -------------------------------------------------------

// cv::resize(INTER_NEAREST) from `src_size` to `dst_size` pixels along one
// axis: the source index of destination index i.
VG_HD inline int nearest_source(int i, int src_size, int dst_size) {
  const double scale = static_cast<double>(src_size) / dst_size;
  const int s = static_cast<int>(std::floor(i * scale));
  return s < src_size - 1 ? s : src_size - 1;
}

// B, G, R of a packed pixel (PackedLayout's red_index: 0 for RGB-order frames).
VG_HD inline void bgr_of(const uint8_t* px, PackedLayout layout, int& b, int& g, int& r) {
  if (layout.channels == 1) {
    b = g = r = px[0];
    return;
  }
  r = px[layout.red_index];
  g = px[1];
  b = px[2 - layout.red_index];
}

}  // namespace vg::cuda_ops
