// One thread's work for the far-ring figure comparison's kernels
// (figure_kernels.cu), for the device and the host: a disc sample of a ring's
// inside (vg::bilinear in the ring's affine frame), one ring's samples made
// zero-mean and unit-norm with the contrast test, and one template's
// correlation, each as vg::match_figure computes it (figure_template.cpp),
// operation for operation. The grid tests (tests/cuda/test_figure_grid.cpp)
// run them on the CPU against it.
#pragma once

#include <cmath>
#include <cstdint>

#include "label_ops.h"  // VG_HD

namespace vg::cuda_ops {

// A ring's affine frame: its centre, semi-axes and the cosine and sine of its
// first axis's angle (the host's std::cos/std::sin of the same float).
struct FigureRing {
  float cx, cy, a, b, cos_t, sin_t;
};

// vg::bilinear: the grey level at (x, y), -1 where the 2x2 cell leaves the image.
VG_HD inline float figure_bilinear(const uint8_t* gray, int stride, int width, int height, float x, float y) {
  // In floats first: a NaN or huge point casts to different ints on the device and the host.
  if (!(x >= 0.f && y >= 0.f && x < static_cast<float>(width - 1) && y < static_cast<float>(height - 1))) return -1.f;
  const int x0 = static_cast<int>(floorf(x)), y0 = static_cast<int>(floorf(y));
  if (x0 < 0 || y0 < 0 || x0 + 1 >= width || y0 + 1 >= height) return -1.f;
  const float fx = x - static_cast<float>(x0), fy = y - static_cast<float>(y0);
  const uint8_t* r0 = gray + static_cast<long>(y0) * stride + x0;
  const uint8_t* r1 = r0 + stride;
  return (1 - fy) * ((1 - fx) * r0[0] + fx * r0[1]) + fy * ((1 - fx) * r1[0] + fx * r1[1]);
}

// The sample at disc point (qx, qy) (in ring radii).
VG_HD inline float figure_sample(const uint8_t* gray, int stride, int width, int height, const FigureRing& r, float qx,
                                 float qy) {
  const float x = qx * r.a, y = qy * r.b;
  return figure_bilinear(gray, stride, width, height, r.cx + (x * r.cos_t - y * r.sin_t),
                         r.cy + (x * r.sin_t + y * r.cos_t));
}

// One ring's `count` samples, in place: less their mean, over their norm.
// False (the samples left as they are) when one is off the image (the ring
// runs off the frame) or their spread is under `min_contrast`.
// `rms`: where given, the samples' spread (RMS grey levels about their mean).
VG_HD inline bool figure_normalise(float* patch, int count, float min_contrast, float* rms = nullptr) {
  float lo = 255.f, hi = 0.f;
  double sum = 0;
  for (int i = 0; i < count; ++i) {
    const float v = patch[i];
    if (v < 0.f) return false;
    lo = v < lo ? v : lo;
    hi = v > hi ? v : hi;
    sum += v;
  }
  if (hi - lo < min_contrast) return false;
  const float mean = static_cast<float>(sum / static_cast<double>(count));
  double norm = 0;
  for (int i = 0; i < count; ++i) {
    patch[i] -= mean;
    norm += static_cast<double>(patch[i]) * patch[i];
  }
  const float scale = static_cast<float>(1.0 / sqrt(norm));
  for (int i = 0; i < count; ++i) patch[i] *= scale;
  if (rms) *rms = static_cast<float>(sqrt(norm / static_cast<double>(count)));
  return true;
}

// The most radial bands a blurred bank may have (the disc is 12 samples in
// radius: 13).
constexpr int kMaxFigureBands = 16;

// A normalised patch less its radially symmetric part (on each band its mean
// and its slope across the band) and its plane, of unit norm again, as
// vg::match_blurred_figure takes them out (figure_template.cpp's
// without_symmetric); false when what is left spreads less than
// `min_share * min_contrast` grey levels (RMS; `rms`: the patch's own).
// `band`, `offset`: per point; `spread`: per band; `xy`: the points.
VG_HD inline bool figure_unsymmetric(float* t, int count, const int* band, const float* offset, const double* spread,
                                     int bands, const float* xy, double plane_norm, float rms, float min_share,
                                     float min_contrast) {
  double sum[kMaxFigureBands], slope[kMaxFigureBands];
  int n[kMaxFigureBands];
  if (bands > kMaxFigureBands) return false;
  for (int k = 0; k < bands; ++k) sum[k] = 0.0, slope[k] = 0.0, n[k] = 0;
  for (int i = 0; i < count; ++i) {
    const int k = band[i];
    sum[k] += t[i], slope[k] += static_cast<double>(t[i]) * offset[i], ++n[k];
  }
  for (int k = 0; k < bands; ++k) {
    sum[k] /= n[k] > 1 ? n[k] : 1;
    slope[k] = spread[k] > 1e-9 ? slope[k] / spread[k] : 0.0;
  }
  for (int i = 0; i < count; ++i) {
    const int k = band[i];
    t[i] -= static_cast<float>(sum[k] + slope[k] * offset[i]);
  }
  double tx = 0, ty = 0;
  for (int i = 0; i < count; ++i) tx += static_cast<double>(t[i]) * xy[2 * i], ty += static_cast<double>(t[i]) * xy[2 * i + 1];
  for (int i = 0; i < count; ++i)
    t[i] -= static_cast<float>(tx / plane_norm * xy[2 * i] + ty / plane_norm * xy[2 * i + 1]);
  double norm = 0;
  for (int i = 0; i < count; ++i) norm += static_cast<double>(t[i]) * t[i];
  if (norm < 1e-12) return false;
  const float inv = static_cast<float>(1.0 / sqrt(norm));
  for (int i = 0; i < count; ++i) t[i] *= inv;
  return static_cast<float>(sqrt(norm)) * rms >= min_share * min_contrast;
}

// The blurred bank's correlation: four lanes, added as figure_template.cpp's
// dot adds them.
VG_HD inline float figure_correlation4(const float* a, const float* b, int count) {
  float l0 = 0, l1 = 0, l2 = 0, l3 = 0;
  int i = 0;
  for (; i + 4 <= count; i += 4)
    l0 += a[i] * b[i], l1 += a[i + 1] * b[i + 1], l2 += a[i + 2] * b[i + 2], l3 += a[i + 3] * b[i + 3];
  for (; i < count; ++i) l0 += a[i] * b[i];
  return (l0 + l1) + (l2 + l3);
}

// The correlation of a normalised patch with one template, summed in order.
VG_HD inline float figure_correlation(const float* patch, const float* templ, int count) {
  float dot = 0;
  for (int i = 0; i < count; ++i) dot += patch[i] * templ[i];
  return dot;
}

}  // namespace vg::cuda_ops
