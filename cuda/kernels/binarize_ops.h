// One thread's work for each binarize kernel, written once for the device and
// the host: the kernels in binarize_kernels.cu are loops over these, and the
// grid tests (tests/cuda/test_binarize_grid.cpp) run them on the CPU over the
// whole image and compare with vg::Binarizer. No CUDA header is needed here,
// so plain g++ compiles this file.
#pragma once

#include <cmath>
#include <cstdint>

#ifdef __CUDACC__
#define VG_HD __host__ __device__
#else
#define VG_HD
#endif

namespace vg::cuda_ops {

// The widest blur the kernels take: 31 taps (OpenCV's default sigma for that
// side is 5; wider blurs erase the pattern's thin strokes anyway).
constexpr int kMaxTaps = 31;

// A packed frame: 1 (GRAY8, or the luma plane of I420/NV12), 3 or 4 bytes a pixel.
struct PackedLayout {
  int channels = 1;
  int red_index = 0;  // 0 for RGB/RGBA/RGBx, 2 for BGR/BGRA/BGRx
};

// Gaussian weights by value, so a kernel gets them as an argument.
struct GaussianTaps {
  int count = 1;  // odd; 1 = no blur
  float weight[kMaxTaps] = {1.f};
};

VG_HD inline int clamp_index(int i, int n) { return i < 0 ? 0 : (i >= n ? n - 1 : i); }

// OpenCV's RGB2GRAY for 8 bits (RY15, GY15, BY15 in its color.hpp): BT.601
// weights in 15-bit fixed point, rounded.
VG_HD inline uint8_t rgb_to_gray(int r, int g, int b) {
  return static_cast<uint8_t>((r * 9798 + g * 19235 + b * 3735 + (1 << 14)) >> 15);
}

// Gray of pixel (x, y) of a packed frame.
VG_HD inline uint8_t gray_at(const uint8_t* src, int stride, PackedLayout layout, int x, int y) {
  const uint8_t* p = src + static_cast<long>(y) * stride + static_cast<long>(x) * layout.channels;
  if (layout.channels == 1) return p[0];
  return rgb_to_gray(p[layout.red_index], p[1], p[2 - layout.red_index]);
}

// First pass of the separable blur: along the row, borders replicated (as
// Binarizer's cv::BORDER_REPLICATE), kept in float for the second pass.
VG_HD inline float blur_row_at(const uint8_t* gray, int stride, int width, const GaussianTaps& taps, int x, int y) {
  const uint8_t* row = gray + static_cast<long>(y) * stride;
  const int radius = taps.count / 2;
  float sum = 0.f;
  for (int k = 0; k < taps.count; ++k) sum += taps.weight[k] * row[clamp_index(x + k - radius, width)];
  return sum;
}

// Second pass: along the column of the first pass's output, rounded to 8 bits.
VG_HD inline uint8_t blur_column_at(const float* rows, int width, int height, const GaussianTaps& taps, int x, int y) {
  const int radius = taps.count / 2;
  float sum = 0.f;
  for (int k = 0; k < taps.count; ++k)
    sum += taps.weight[k] * rows[static_cast<long>(clamp_index(y + k - radius, height)) * width + x];
  const int v = static_cast<int>(sum + 0.5f);
  return static_cast<uint8_t>(v < 0 ? 0 : (v > 255 ? 255 : v));
}

// Otsu's threshold from a 256-bin histogram of `total` pixels: the same
// arithmetic as OpenCV's getThreshVal_Otsu_8u, so one histogram gives one
// answer on both sides. Ink is at or below the returned level.
VG_HD inline int otsu_threshold(const unsigned int* hist, double total) {
  const double scale = 1.0 / total;
  double mu = 0;
  for (int i = 0; i < 256; ++i) mu += i * static_cast<double>(hist[i]);
  mu *= scale;
  const double eps = 1.1920928955078125e-07;  // FLT_EPSILON, as OpenCV
  double mu1 = 0, q1 = 0, max_sigma = 0;
  int best = 0;
  for (int i = 0; i < 256; ++i) {
    const double p_i = hist[i] * scale;
    mu1 *= q1;
    q1 += p_i;
    const double q2 = 1.0 - q1;
    if ((q1 < q2 ? q1 : q2) < eps || (q1 > q2 ? q1 : q2) > 1.0 - eps) continue;
    mu1 = (mu1 + i * p_i) / q1;
    const double mu2 = (mu - q1 * mu1) / q2;
    const double sigma = q1 * q2 * (mu1 - mu2) * (mu1 - mu2);
    if (sigma > max_sigma) max_sigma = sigma, best = i;
  }
  return best;
}

// Otsu3 (vg::ThresholdMethod::Otsu3, vg::otsu3_lower_threshold): three
// classes, the lower of the two thresholds that separate them best. The
// prefix sums of the histogram (flipped for light ink), then per lower
// threshold t1 (one thread each) the best score over the upper one, then the
// first t1 with the highest score: the CPU's scan order, the same doubles.
VG_HD inline void otsu3_prefix(const unsigned int* hist, bool flip, double* n, double* s) {
  n[0] = s[0] = 0;
  for (int i = 0; i < 256; ++i) {
    const double h = hist[flip ? 255 - i : i];
    n[i + 1] = n[i] + h;
    s[i + 1] = s[i] + i * h;
  }
}

VG_HD inline double otsu3_term(const double* n, const double* s, int a, int b) {  // levels [a, b)
  const double w = n[b] - n[a];
  return w > 0 ? (s[b] - s[a]) * (s[b] - s[a]) / w : 0.0;
}

VG_HD inline double otsu3_best_for(const double* n, const double* s, int t1) {
  double best = -1;
  for (int t2 = t1 + 1; t2 < 256; ++t2) {
    const double v = otsu3_term(n, s, 0, t1) + otsu3_term(n, s, t1, t2) + otsu3_term(n, s, t2, 256);
    if (v > best) best = v;
  }
  return best;
}

// `best_for` indexed by t1 (1..254).
VG_HD inline int otsu3_pick(const double* best_for) {
  double best = -1;
  int t = 0;
  for (int t1 = 1; t1 < 255; ++t1)
    if (best_for[t1] > best) best = best_for[t1], t = t1;
  return t;
}

// The mask's level for Otsu3's lower threshold t: ink is [0, t) of the ink
// side, so at or below t - 1; with `invert` (the flipped side) above 255 - t.
VG_HD inline int otsu3_mask_level(int t, bool invert) { return invert ? 255 - t : t - 1; }

// The mask: 255 for ink (at or below the threshold; above it with `invert`),
// as cv::threshold with THRESH_BINARY_INV (THRESH_BINARY).
VG_HD inline uint8_t threshold_at(uint8_t value, int threshold, bool invert) {
  const bool above = value > threshold;
  return (above == invert) ? 255 : 0;
}

// ---- the adaptive method (vg::Binarizer's ThresholdMethod::Adaptive) ----

// First pass of the box mean: the sum of `block` pixels along the row,
// borders replicated (cv::boxFilter with BORDER_REPLICATE).
VG_HD inline int box_row_at(const uint8_t* image, int width, int block, int x, int y) {
  const uint8_t* row = image + static_cast<long>(y) * width;
  const int radius = block / 2;
  int sum = 0;
  for (int k = -radius; k <= radius; ++k) sum += row[clamp_index(x + k, width)];
  return sum;
}

// Second pass: the column sum of the first pass's sums, as the mean rounded to
// the nearest level. The block's area is odd, so there is never a tie:
// (sum + area / 2) / area is OpenCV's rounded sum * (1 / area).
VG_HD inline uint8_t box_column_at(const int* rows, int width, int height, int block, int x, int y) {
  const int radius = block / 2;
  int sum = 0;
  for (int k = -radius; k <= radius; ++k) sum += rows[static_cast<long>(clamp_index(y + k, height)) * width + x];
  const int area = block * block;
  return static_cast<uint8_t>((sum + area / 2) / area);
}

// The pixels the noise estimate samples: every fourth row, every second column.
VG_HD inline bool noise_sample(int x, int y) { return (y & 3) == 0 && (x & 1) == 0; }
VG_HD inline int noise_sample_count(int width, int height) { return ((height + 3) / 4) * ((width + 1) / 2); }

VG_HD inline int abs_difference(uint8_t a, uint8_t b) { return a > b ? a - b : b - a; }

// The offset below the mean from the histogram of |pixel - mean| over the
// noise samples: the larger of `least` and `noise_factor` x (median + 0.5)
// (that at most `most`), as an integer level rounded up, at least 1 (a pixel
// is ink when mean - pixel >= it). noise_factor <= 0: `least` alone.
VG_HD inline double adaptive_offset_value(const unsigned int* hist, int samples, double least, double noise_factor,
                                          double most) {
  double offset = least;
  if (noise_factor > 0) {
    const int half = samples / 2;
    int acc = 0, median = 0;
    while (median < 255 && (acc += static_cast<int>(hist[median])) < half) ++median;
    double scaled = noise_factor * (median + 0.5);
    if (scaled > most) scaled = most;
    if (scaled > offset) offset = scaled;
  }
  return offset;
}

// The offset as the mask uses it: rounded up, at least 1.
VG_HD inline int adaptive_offset_level(double offset) {
  const int d = static_cast<int>(ceil(offset));
  return d < 1 ? 1 : d;
}

VG_HD inline int adaptive_offset(const unsigned int* hist, int samples, double least, double noise_factor,
                                 double most) {
  return adaptive_offset_level(adaptive_offset_value(hist, samples, least, noise_factor, most));
}

// A search region's offset parameters, as vgbinarize sets them: when the
// last whole frame gave an offset, at least it, with no noise term (a
// region around the pad is mostly the pad, whose deviations are no grain).
VG_HD inline void region_offset_params(double frame_offset, double& least, double& noise_factor) {
  if (frame_offset <= 0) return;
  if (frame_offset > least) least = frame_offset;
  noise_factor = 0;
}

// The mask: 255 where the pixel lies `offset` or more below its mean (above
// it with `invert`).
VG_HD inline uint8_t adaptive_at(uint8_t value, uint8_t mean, int offset, bool invert) {
  const int below = invert ? value - mean : mean - value;
  return below >= offset ? 255 : 0;
}

// OpenCV's getGaussianKernel for CV_32F: its fixed table for sides up to 9
// with sigma <= 0, else the sampled Gaussian, normalised. Returns false when
// `size` is even or wider than kMaxTaps.
inline bool gaussian_taps(int size, double sigma, GaussianTaps& taps) {
  if (size < 1 || size % 2 == 0 || size > kMaxTaps) return false;
  static const float small[5][9] = {
      {1.f},
      {0.25f, 0.5f, 0.25f},
      {0.0625f, 0.25f, 0.375f, 0.25f, 0.0625f},
      {0.03125f, 0.109375f, 0.21875f, 0.28125f, 0.21875f, 0.109375f, 0.03125f},
      {0.015625f, 0.05078125f, 0.1171875f, 0.19921875f, 0.234375f, 0.19921875f, 0.1171875f, 0.05078125f, 0.015625f}};
  taps.count = size;
  if (size <= 9 && sigma <= 0) {
    for (int i = 0; i < size; ++i) taps.weight[i] = small[size / 2][i];
    return true;
  }
  const double s = sigma > 0 ? sigma : ((size - 1) * 0.5 - 1) * 0.3 + 0.8;
  const double scale2 = -0.5 / (s * s);
  double w[kMaxTaps], sum = 0;
  for (int i = 0; i < size; ++i) {
    const double x = i - (size - 1) * 0.5;
    w[i] = std::exp(scale2 * x * x);
    sum += w[i];
  }
  for (int i = 0; i < size; ++i) taps.weight[i] = static_cast<float>(w[i] / sum);
  return true;
}

}  // namespace vg::cuda_ops
