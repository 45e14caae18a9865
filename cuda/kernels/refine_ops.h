// One thread's work for the refinement of a Hough segment on its image's
// gradients, for the device and the host: vg::refine_on_gradients
// (segment_finder.cpp) operation for operation -- the gradient's peak
// across the segment at steps along it (a parabola through the three
// samples about the peak), then vg::fit_line_robust through the peaks
// (total least squares, the points more than a pixel off dropped, fitted
// again) and the segment's ends projected onto that line -- so that on the
// host it gives the CPU's segment to the bit (tests/cuda/test_refine_grid.cpp).
//
// The CPU keeps the peaks in a vector; a thread here has no room to spare
// for a long segment's, so each pass over them (the means, the spreads,
// the outliers, the second fit's means and spreads) takes them anew, step
// by step, in the same order: the same arithmetic gives the same peaks.
#pragma once

#include <cmath>
#include <cstdint>

#include "fit_ops.h"    // tls_fit
#include "label_ops.h"  // VG_HD

namespace vg::cuda_ops {

// A refined segment (the image's pixels) and whether there is one (the CPU
// drops the segment when refinement fails).
struct RefinedSegment {
  float x0, y0, x1, y1;
  int ok;
};

// Signed 16-bit gradients, rows `stride` elements apart.
struct Gradients {
  const int16_t* dx;
  const int16_t* dy;
  int stride, width, height;
};

struct RefineWalk {
  float ax, ay;  // the segment's first end
  float dx, dy;  // along it (unit)
  float nx, ny;  // across it
  float len;
  int steps;
};

// The gradient's component across the segment at the pixel nearest (x, y);
// 0 off the image.
VG_HD inline float refine_magnitude(const Gradients& g, const RefineWalk& w, float x, float y) {
  const long xi = lroundf(x), yi = lroundf(y);
  if (xi < 0 || yi < 0 || xi >= g.width || yi >= g.height) return 0.f;
  const long at = yi * g.stride + xi;
  const float v = static_cast<float>(g.dx[at]) * w.nx + static_cast<float>(g.dy[at]) * w.ny;
  return fabsf(v);
}

// Step i's peak across the segment (1 <= i < steps): false where there is
// none (the strongest sample at either end of the seven, or no gradient).
VG_HD inline bool refine_peak(const Gradients& g, const RefineWalk& w, int i, float& x, float& y) {
  const float t = w.len * static_cast<float>(i) / static_cast<float>(w.steps);
  const float px = w.ax + t * w.dx, py = w.ay + t * w.dy;
  float best = -1.f;
  int best_k = 0;
  float m[7];
  for (int k = -3; k <= 3; ++k) {
    const float s = static_cast<float>(k);
    m[k + 3] = refine_magnitude(g, w, px + s * w.nx, py + s * w.ny);
    if (m[k + 3] > best) {
      best = m[k + 3];
      best_k = k;
    }
  }
  if (best_k == -3 || best_k == 3 || best <= 0.f) return false;
  const float l = m[best_k + 2], c = m[best_k + 3], r = m[best_k + 4];
  const float den = l - 2.f * c + r;
  const float off = den < 0.f ? 0.5f * (l - r) / den : 0.f;
  const float s = static_cast<float>(best_k) + off;
  x = px + s * w.nx;
  y = py + s * w.ny;
  return true;
}

// The total least squares line through the walk's peaks (those within
// `outlier` of the line (fx, fy) across (onx, ony) when `filter`): its
// point and direction, as vg::geometry's fit_tls; false without `min_points`.
VG_HD inline bool refine_fit(const Gradients& g, const RefineWalk& w, bool filter, float fx, float fy, float onx,
                             float ony, int min_points, float& px, float& py, float& dx, float& dy) {
  constexpr float kOutlier = 1.f;
  return tls_fit(
      [&](auto&& f) {
        for (int i = 1; i < w.steps; ++i) {
          float x, y;
          if (!refine_peak(g, w, i, x, y)) continue;
          if (filter && fabsf((x - fx) * onx + (y - fy) * ony) > kOutlier) continue;
          f(x, y);
        }
      },
      min_points, px, py, dx, dy);
}

// The segment (x0, y0)-(x1, y1) moved onto the edge it came from
// (vg::refine_on_gradients).
VG_HD inline RefinedSegment refine_segment(const Gradients& g, int x0, int y0, int x1, int y1) {
  RefinedSegment out{0.f, 0.f, 0.f, 0.f, 0};
  RefineWalk w{};
  w.ax = static_cast<float>(x0);
  w.ay = static_cast<float>(y0);
  const float bx = static_cast<float>(x1), by = static_cast<float>(y1);
  const float ex = bx - w.ax, ey = by - w.ay;
  // cv::norm of a Point2f: in doubles, then a float.
  w.len = static_cast<float>(sqrt(static_cast<double>(ex) * ex + static_cast<double>(ey) * ey));
  if (w.len < 2.f) return out;
  w.dx = ex / w.len;
  w.dy = ey / w.len;
  w.nx = -w.dy;
  w.ny = w.dx;
  const int steps = static_cast<int>(w.len / 1.5f);
  w.steps = steps > 3 ? steps : 3;
  constexpr int kMinPoints = 3;
  float px, py, dx, dy;
  if (!refine_fit(g, w, false, 0.f, 0.f, 0.f, 0.f, kMinPoints, px, py, dx, dy)) return out;
  if (!refine_fit(g, w, true, px, py, -dy, dx, kMinPoints, px, py, dx, dy)) return out;
  const float ta = (w.ax - px) * dx + (w.ay - py) * dy, tb = (bx - px) * dx + (by - py) * dy;
  out.x0 = px + ta * dx;
  out.y0 = py + ta * dy;
  out.x1 = px + tb * dx;
  out.y1 = py + tb * dy;
  out.ok = 1;
  return out;
}

}  // namespace vg::cuda_ops
