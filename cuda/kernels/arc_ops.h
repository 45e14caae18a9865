// One thread's work for the rings cut by the frame's edge (issue 4: ellipses
// without findContours), after the labelling of label_ops.h and the areas of
// ring_ops.h. vg::EllipseFinder fits such a ring from its contour's runs off
// the frame's edge (a cut ring's outline runs round its outer edge, along the
// frame, round its inner edge and back): here a run is what an ink component
// that reaches the frame's edge borders of one paper component that reaches
// it too (the ring's outside, or its inside, which the cut opens to the
// edge). Its outline pixels (ink pixels with a 4-neighbour in that paper,
// off the frame's edge rows and columns, the pixels findContours traces)
// give, by atomic adds of exact 64-bit integers, their count, box and the
// sums of x^i y^j (i + j <= 4) about the component's first pixel; one thread
// an arc fits the direct ellipse from those sums (Fitzgibbon's constraint,
// as vg::fit_ellipse_direct) and the ink either side of it; a second pass
// over the outline gives each arc's largest deviation, the twelfths of the
// way round it covers and its squared deviations. The host then applies
// fit_arc's tests and fit_cut's choice (vg::cut_ring_from_arcs).
//
// For the device and the host: tests/cuda/test_rings_grid.cpp runs these over
// whole masks on the CPU against vg::EllipseFinder.
#pragma once

#include <cmath>
#include <cstdint>

#include "label_ops.h"

namespace vg::cuda_ops {

// At most this many paper components that reach the frame's edge an ink
// component's arcs follow (a cut ring borders two: its outside and its
// inside; three when the frame cuts it twice; five when its figure touches
// it and splits its inside, as on the MBZIRC pad); with more, the frame is
// the CPU's (CudaRings::overflowed).
constexpr int kArcsPerComponent = 8;
constexpr int kArcSums = 15;  // x^i y^j, i + j <= 4
constexpr int kNoKey = -1;

VG_HD inline int sum_index(int i, int j) {
  const int d = i + j;
  return d * (d + 1) / 2 + j;
}

// An arc: one ink component's outline along one paper component, as summed
// by the kernels, then its fit and its checks.
struct ArcGroup {
  int root;   // the ink component
  int paper;  // the paper component it borders (kNoKey: unused)
  int count;
  int min_x, min_y, max_x, max_y;
  long long sums[kArcSums];  // about the component's first pixel
  // The fit (valid != 0): centre, full axes (width the shorter) and angle, as cv::fitEllipseDirect gives them.
  float cx, cy, width, height, angle_deg;
  int valid;
  int ink_outside;    // the ink lies outside the fitted ellipse (the arc is a ring's inner edge)
  int max_deviation;  // largest |radius - 1| of the outline, kArcDeviationScale a unit
  int sectors;        // bits: the twelfths of the way round the outline covers
  long long squared;  // sum of deviation^2, kArcSquaredScale a unit
};
constexpr float kArcDeviationScale = 1e5f;
constexpr double kArcSquaredScale = 1e9;

VG_HD inline void arc_reset(ArcGroup& g) {
  g.root = kNoKey;
  g.paper = kNoKey;
  g.count = 0;
  g.min_x = g.min_y = 1 << 30;
  g.max_x = g.max_y = -1;
  for (int k = 0; k < kArcSums; ++k) g.sums[k] = 0;
  g.cx = g.cy = g.width = g.height = g.angle_deg = 0.f;
  g.valid = 0;
  g.ink_outside = 0;
  g.max_deviation = 0;
  g.sectors = 0;
  g.squared = 0;
}

// Whether the root `root` (an ink component's first pixel) gets arcs: it
// reaches the frame's edge and has at least as many pixels as an arc needs
// outline points.
VG_HD inline bool arc_component(const uint8_t* mask, int root, int own, int touches, float min_points) {
  return mask[root] != 0 && touches != 0 && own >= 12 && float(own) >= min_points;
}

// The paper components pixel (x, y) (ink, of a component with arcs) borders
// that reach the frame's edge, each once, into `papers`; their count. None
// for a pixel on the frame's edge rows and columns (the CPU's runs leave
// them out).
VG_HD inline int outline_papers(const uint8_t* mask, const int* paper_labels, const int* touches, int width,
                                int height, int x, int y, int* papers) {
  if (x <= 0 || y <= 0 || x >= width - 1 || y >= height - 1) return 0;
  const long i = static_cast<long>(y) * width + x;
  if (!mask[i]) return 0;
  const long nb[4] = {i + 1, i - 1, i + width, i - width};
  int n = 0;
  for (int k = 0; k < 4; ++k) {
    if (mask[nb[k]]) continue;
    const int p = paper_labels[nb[k]];
    if (p < 0 || !touches[p]) continue;
    bool seen = false;
    for (int q = 0; q < n; ++q) seen = seen || papers[q] == p;
    if (!seen) papers[n++] = p;
  }
  return n;
}

// The arc of component slot `slot` along paper `paper`: its index in the
// slot's kArcsPerComponent, claimed by the first thread to see it.
// `compare_exchange(address, expected, desired)` returns the old value (an
// atomicCAS on the device). -1 when the component borders more papers.
template <class CompareExchange>
VG_HD inline int arc_of(int* keys, int slot, int paper, CompareExchange compare_exchange) {
  for (int k = 0; k < kArcsPerComponent; ++k) {
    int* key = keys + slot * kArcsPerComponent + k;
    const int old = compare_exchange(key, kNoKey, paper);
    if (old == kNoKey || old == paper) return slot * kArcsPerComponent + k;
  }
  return -1;
}

// One outline pixel's terms about its component's first pixel (rx, ry).
VG_HD inline void arc_terms(int x, int y, int rx, int ry, long long* terms) {
  const long long u = x - rx, v = y - ry;
  long long pu[5] = {1, u, u * u, u * u * u, u * u * u * u};
  long long pv[5] = {1, v, v * v, v * v * v, v * v * v * v};
  for (int d = 0; d <= 4; ++d)
    for (int j = 0; j <= d; ++j) terms[sum_index(d - j, j)] = pu[d - j] * pv[j];
}

// ---- The direct fit from the sums ------------------------------------------

struct Mat3 {
  double m[3][3];
};

VG_HD inline double det3(const Mat3& a) {
  return a.m[0][0] * (a.m[1][1] * a.m[2][2] - a.m[1][2] * a.m[2][1]) -
         a.m[0][1] * (a.m[1][0] * a.m[2][2] - a.m[1][2] * a.m[2][0]) +
         a.m[0][2] * (a.m[1][0] * a.m[2][1] - a.m[1][1] * a.m[2][0]);
}

// The inverse by cofactors; false when singular.
VG_HD inline bool inverse3(const Mat3& a, Mat3& out) {
  const double d = det3(a);
  if (!(fabs(d) > 1e-300)) return false;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) {
      const int r1 = (c + 1) % 3, r2 = (c + 2) % 3, c1 = (r + 1) % 3, c2 = (r + 2) % 3;
      out.m[r][c] = (a.m[r1][c1] * a.m[r2][c2] - a.m[r1][c2] * a.m[r2][c1]) / d;
    }
  return true;
}

// The real roots of x^3 + b x^2 + c x + d; their count.
VG_HD inline int real_cubic_roots(double b, double c, double d, double* roots) {
  const double q = (b * b - 3 * c) / 9, r = (2 * b * b * b - 9 * b * c + 27 * d) / 54;
  const double q3 = q * q * q;
  if (r * r < q3) {
    const double t = acos(fmax(-1.0, fmin(1.0, r / sqrt(q3)))), s = -2 * sqrt(q);
    roots[0] = s * cos(t / 3) - b / 3;
    roots[1] = s * cos((t + 2 * 3.14159265358979323846) / 3) - b / 3;
    roots[2] = s * cos((t - 2 * 3.14159265358979323846) / 3) - b / 3;
    return 3;
  }
  const double a = -copysign(cbrt(fabs(r) + sqrt(r * r - q3)), r);
  const double e = a != 0 ? q / a : 0.0;
  roots[0] = a + e - b / 3;
  return 1;
}

// The direct fit's common part: from s[i][j], the sums of x^i y^j of the
// points centred on (mx, my) and divided by `scale`, to the ellipse about
// (rx, ry) in cv::fitEllipseDirect's form. False when they fit no ellipse.
VG_HD inline bool direct_fit_moments(const double (&s)[5][5], double mx, double my, double scale, double rx,
                                     double ry, float& cx, float& cy, float& width, float& height,
                                     float& angle_deg) {
  const int qi[3][2] = {{2, 0}, {1, 1}, {0, 2}}, li[3][2] = {{1, 0}, {0, 1}, {0, 0}};
  Mat3 s1, s2, s3;
  for (int r = 0; r < 3; ++r)
    for (int k = 0; k < 3; ++k) {
      s1.m[r][k] = s[qi[r][0] + qi[k][0]][qi[r][1] + qi[k][1]];
      s2.m[r][k] = s[qi[r][0] + li[k][0]][qi[r][1] + li[k][1]];
      s3.m[r][k] = s[li[r][0] + li[k][0]][li[r][1] + li[k][1]];
    }
  Mat3 s3i;
  if (!inverse3(s3, s3i)) return false;
  Mat3 t, m;  // t = -s3^-1 s2^T, m = s1 + s2 t
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) {
      double v = 0;
      for (int k = 0; k < 3; ++k) v += s3i.m[r][k] * s2.m[c][k];
      t.m[r][c] = -v;
    }
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) {
      double v = s1.m[r][c];
      for (int k = 0; k < 3; ++k) v += s2.m[r][k] * t.m[k][c];
      m.m[r][c] = v;
    }
  Mat3 e;  // the constraint's inverse applied: rows (m2 / 2, -m1, m0 / 2)
  for (int k = 0; k < 3; ++k) e.m[0][k] = 0.5 * m.m[2][k], e.m[1][k] = -m.m[1][k], e.m[2][k] = 0.5 * m.m[0][k];
  const double tr = e.m[0][0] + e.m[1][1] + e.m[2][2];
  const double minors = e.m[0][0] * e.m[1][1] - e.m[0][1] * e.m[1][0] + e.m[0][0] * e.m[2][2] -
                        e.m[0][2] * e.m[2][0] + e.m[1][1] * e.m[2][2] - e.m[1][2] * e.m[2][1];
  double roots[3];
  const int count = real_cubic_roots(-tr, minors, -det3(e), roots);
  double best[3] = {0, 0, 0}, best_c = 0;
  for (int k = 0; k < count; ++k) {
    double a[3][3];
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) a[r][c] = e.m[r][c] - (r == c ? roots[k] : 0.0);
    // The null vector: the longest cross product of two rows.
    double v[3] = {0, 0, 0}, len2 = -1;
    const int pairs[3][2] = {{0, 1}, {0, 2}, {1, 2}};
    for (const auto& pr : pairs) {
      const double* p = a[pr[0]];
      const double* q = a[pr[1]];
      const double w[3] = {p[1] * q[2] - p[2] * q[1], p[2] * q[0] - p[0] * q[2], p[0] * q[1] - p[1] * q[0]};
      const double l2 = w[0] * w[0] + w[1] * w[1] + w[2] * w[2];
      if (l2 > len2) len2 = l2, v[0] = w[0], v[1] = w[1], v[2] = w[2];
    }
    const double len = sqrt(len2);
    if (!(len > 0)) continue;
    for (double& x : v) x /= len;
    const double c = 4 * v[0] * v[2] - v[1] * v[1];
    if (c > best_c) best_c = c, best[0] = v[0], best[1] = v[1], best[2] = v[2];
  }
  if (!(best_c > 0)) return false;
  double lin[3];
  for (int r = 0; r < 3; ++r) lin[r] = t.m[r][0] * best[0] + t.m[r][1] * best[1] + t.m[r][2] * best[2];
  const double A = best[0], B = best[1], C = best[2], D = lin[0], E = lin[1], F = lin[2];
  const double den = 4 * A * C - B * B;
  const double x0 = (B * E - 2 * C * D) / den, y0 = (B * D - 2 * A * E) / den;
  const double f0 = A * x0 * x0 + B * x0 * y0 + C * y0 * y0 + D * x0 + E * y0 + F;
  const double half = 0.5 * (A + C), root = sqrt(0.25 * (A - C) * (A - C) + 0.25 * B * B);
  const double l1 = half - root, l2 = half + root;
  if (!(-f0 / l1 > 0) || !(-f0 / l2 > 0)) return false;
  const double theta = 0.5 * atan2(B, A - C);
  const double angle = fmod(theta * 57.29577951308232 + 360.0, 180.0);
  const double a1 = sqrt(-f0 / l1) * scale, a2 = sqrt(-f0 / l2) * scale;
  cx = static_cast<float>(x0 * scale + mx + rx);
  cy = static_cast<float>(y0 * scale + my + ry);
  width = static_cast<float>(2 * a2);
  height = static_cast<float>(2 * a1);
  angle_deg = static_cast<float>(angle);
  return true;
}

// The direct least-squares ellipse through `n` points with the sums of
// x^i y^j (sum_index order) about (rx, ry): Fitzgibbon's fit in Halir and
// Flusser's form (the linear part eliminated, a 3 x 3 eigenproblem whose one
// eigenvector with 4AC - B^2 > 0 is the ellipse), on the points centred on
// their mean and scaled by their spread. The answer in cv::fitEllipseDirect's
// form: width the shorter full axis, `angle_deg` its direction in [0, 180).
// False when the points fit no ellipse.
VG_HD inline bool direct_fit_sums(const long long* sums, int n, int rx, int ry, float& cx, float& cy, float& width,
                                  float& height, float& angle_deg) {
  if (n < 5) return false;
  const double N = n;
  const double mx = double(sums[sum_index(1, 0)]) / N, my = double(sums[sum_index(0, 1)]) / N;
  const double vxx = double(sums[sum_index(2, 0)]) / N - mx * mx, vyy = double(sums[sum_index(0, 2)]) / N - my * my;
  const double var = 0.5 * (vxx + vyy);
  if (!(var > 0)) return false;
  const double scale = sqrt(var);
  // s[i][j]: sums of ((x - mx) / scale)^i ((y - my) / scale)^j, by the binomial
  // theorem from the raw sums.
  const double binom[5][5] = {{1, 0, 0, 0, 0}, {1, 1, 0, 0, 0}, {1, 2, 1, 0, 0}, {1, 3, 3, 1, 0}, {1, 4, 6, 4, 1}};
  double pmx[5] = {1, -mx, mx * mx, -mx * mx * mx, mx * mx * mx * mx};
  double pmy[5] = {1, -my, my * my, -my * my * my, my * my * my * my};
  double s[5][5];
  for (int i = 0; i <= 4; ++i)
    for (int j = 0; i + j <= 4; ++j) {
      double total = 0;
      for (int a = 0; a <= i; ++a)
        for (int b = 0; b <= j; ++b)
          total += binom[i][a] * binom[j][b] * pmx[i - a] * pmy[j - b] * double(sums[sum_index(a, b)]);
      double sc = 1;
      for (int k = 0; k < i + j; ++k) sc *= scale;
      s[i][j] = total / sc;
    }
  return direct_fit_moments(s, mx, my, scale, rx, ry, cx, cy, width, height, angle_deg);
}

// ---- One thread an arc: the tests on its points, the fit, the ink ----------

struct ArcParams {
  float min_points;  // fewer outline points (or fewer than 12): no arc (0.6 of the smallest ring's circumference)
  float min_box;     // its box's larger side at least this (4 min-radius)
};

// Whether the mask is ink at (x, y) (false off the frame).
VG_HD inline bool ink_at(const uint8_t* mask, int width, int height, int x, int y) {
  return x >= 0 && y >= 0 && x < width && y < height && mask[static_cast<long>(y) * width + x] != 0;
}

// The arc's fit when its points can be one (fit_arc's count and box tests),
// and whether the ink lies outside it (ink_outside's 48 points either side).
VG_HD inline void arc_fit(ArcGroup& g, const uint8_t* mask, int width, int height, const ArcParams& p) {
  g.valid = 0;
  if (g.paper == kNoKey || g.count < 12 || float(g.count) < p.min_points) return;
  const int bw = g.max_x - g.min_x + 1, bh = g.max_y - g.min_y + 1;
  if (float(bw > bh ? bw : bh) < p.min_box || float(g.count) > 2.5f * float(bw + bh)) return;
  const int rx = g.root % width, ry = g.root / width;
  if (!direct_fit_sums(g.sums, g.count, rx, ry, g.cx, g.cy, g.width, g.height, g.angle_deg)) return;
  if (!(g.width > 0.f && g.height > 0.f && g.width + g.height < 3.0e38f)) return;  // not NaN or infinite
  g.valid = 1;
  const float th = g.angle_deg * 3.14159265358979323846f / 180.f, c = cosf(th), s = sinf(th);  // as the CPU's
  int inside = 0, outside = 0;
  for (int k = 0; k < 48; ++k) {
    const float t = float(k) * 3.14159265358979323846f / 24.f;
    for (int side = 0; side < 2; ++side) {
      const float f = side == 0 ? 0.94f : 1.06f;
      const float u = f * 0.5f * g.width * cosf(t), v = f * 0.5f * g.height * sinf(t);
      const int x = static_cast<int>(lroundf(g.cx + u * c - v * s)), y = static_cast<int>(lroundf(g.cy + u * s + v * c));
      if (x < 0 || y < 0 || x >= width || y >= height) continue;
      if (ink_at(mask, width, height, x, y)) ++(side == 0 ? inside : outside);
    }
  }
  g.ink_outside = outside > 2 * inside ? 1 : 0;
}

// One outline point's deviation from its arc's fit, its sector and its
// squared deviation, as fit_arc measures them.
struct ArcPoint {
  int deviation;  // kArcDeviationScale a unit
  int sector;     // 0..11
  long long squared;
};
VG_HD inline ArcPoint arc_point(const ArcGroup& g, int x, int y) {
  const float a = 0.5f * g.width, b = 0.5f * g.height;
  const float th = g.angle_deg * 3.14159265358979323846f / 180.f, c = cosf(th), s = sinf(th);
  const float px = float(x) - g.cx, py = float(y) - g.cy;
  const float u = (px * c + py * s) / a, v = (-px * s + py * c) / b;
  const float dev = sqrtf(u * u + v * v) - 1.f;
  ArcPoint out;
  out.deviation = static_cast<int>(fminf(fabsf(dev), 100.f) * kArcDeviationScale);
  out.sector = static_cast<int>((atan2f(v, u) + 3.14159265358979323846f) / (2.f * 3.14159265358979323846f) * 12.f) % 12;
  out.squared = static_cast<long long>(double(dev) * double(dev) * kArcSquaredScale + 0.5);
  return out;
}

}  // namespace vg::cuda_ops
