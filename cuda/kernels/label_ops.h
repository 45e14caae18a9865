// One thread's work for the ring finder's kernels (issue 4: ellipses without
// findContours): connected-component labelling of the mask by union-find,
// then per-component moments. Written once for the device and the host, like
// binarize_ops.h: the grid tests (tests/cuda/test_label_grid.cpp) run these
// over the whole image on the CPU against OpenCV.
//
// Labelling: every pixel starts as its own root (its index) when it belongs
// to the class being labelled (ink, or background for the holes); each pixel
// then joins the neighbours of its class that come before it (8-connected for
// ink, 4-connected for background, as findContours sees them), always linking
// the larger root under the smaller; a last pass points every pixel at its
// root. The root of a component is its smallest pixel index, whatever order
// the threads run in, so a label is the same on the GPU and the CPU.
#pragma once

#include <cmath>
#include <cstdint>

#ifdef __CUDACC__
#define VG_HD __host__ __device__
#else
#define VG_HD
#endif

namespace vg::cuda_ops {

constexpr int kNoLabel = -1;

// The pixel's start label: its own index when it is of the class, else none.
VG_HD inline int label_init(const uint8_t* mask, int i, bool ink) {
  return ((mask[i] != 0) == ink) ? i : kNoLabel;
}

// The root of i's tree (read-only walk; a concurrent link only shortens it).
VG_HD inline int find_root(const int* labels, int i) {
  while (labels[i] != i) i = labels[i];
  return i;
}

// Links the trees of a and b: the larger root under the smaller. `exchange_min`
// is an atomic min on the device (returns the old value) and a plain one on
// the host; the loop retries when another thread relinked a root meanwhile.
template <class ExchangeMin>
VG_HD inline void union_roots(int* labels, int a, int b, ExchangeMin exchange_min) {
  for (;;) {
    a = find_root(labels, a);
    b = find_root(labels, b);
    if (a == b) return;
    if (a > b) {
      const int t = a;
      a = b;
      b = t;
    }
    // b's root becomes a, unless b was relinked (its label no longer b).
    const int old = exchange_min(&labels[b], a);
    if (old == b) return;
    b = old;  // try again from where b now points
  }
}

// The neighbours pixel (x, y) joins: those before it in scan order that are
// of its class; 8-connected for ink, 4-connected for background.
template <class ExchangeMin>
VG_HD inline void label_merge_at(int* labels, const uint8_t* mask, int width, int height, int x, int y, bool ink,
                                 ExchangeMin exchange_min) {
  const int i = y * width + x;
  if (labels[i] == kNoLabel) return;
  const bool mine = mask[i] != 0;
  auto join = [&](int nx, int ny) {
    if (nx < 0 || ny < 0 || nx >= width || ny >= height) return;
    const int j = ny * width + nx;
    if ((mask[j] != 0) == mine) union_roots(labels, i, j, exchange_min);
  };
  join(x - 1, y);
  join(x, y - 1);
  if (ink) {
    join(x - 1, y - 1);
    join(x + 1, y - 1);
  }
}

// The last pass: every pixel at its root.
VG_HD inline int label_flatten_at(const int* labels, int i) {
  return labels[i] == kNoLabel ? kNoLabel : find_root(labels, i);
}

// A component's raw moments and extent, summed over its pixels (pixel
// centres at integer coordinates, as OpenCV's image moments), and whether it
// touches the frame's edge (a hole that does is no hole: it is the outside).
struct ComponentMoments {
  double m00 = 0, m10 = 0, m01 = 0, m20 = 0, m11 = 0, m02 = 0;
  int min_x = 1 << 30, min_y = 1 << 30, max_x = -1, max_y = -1;
  bool touches_edge = false;
};

// One pixel's terms, for an atomic add (device) or a plain one (host).
struct PixelTerms {
  double m00, m10, m01, m20, m11, m02;
};
VG_HD inline PixelTerms pixel_terms(int x, int y) {
  const double fx = x, fy = y;
  return {1.0, fx, fy, fx * fx, fx * fy, fy * fy};
}

VG_HD inline bool on_edge(int x, int y, int width, int height) {
  return x == 0 || y == 0 || x == width - 1 || y == height - 1;
}

// The ellipse with a filled region's moments: centre, full axis lengths and
// the width axis's angle in degrees (as cv::RotatedRect), from the central
// second moments (semi-axes twice the square roots of the covariance's
// eigenvalues). False for fewer than 3 pixels or a degenerate region.
VG_HD inline bool moments_ellipse(const ComponentMoments& m, float& cx, float& cy, float& width, float& height,
                                  float& angle_deg) {
  if (m.m00 < 3) return false;
  const double x = m.m10 / m.m00, y = m.m01 / m.m00;
  const double cxx = m.m20 / m.m00 - x * x, cyy = m.m02 / m.m00 - y * y, cxy = m.m11 / m.m00 - x * y;
  const double half_trace = 0.5 * (cxx + cyy);
  const double d = 0.25 * (cxx - cyy) * (cxx - cyy) + cxy * cxy;
  const double spread = d > 0 ? sqrt(d) : 0.0;
  const double l1 = half_trace + spread, l2 = half_trace - spread;
  if (!(l2 > 0)) return false;
  cx = static_cast<float>(x);
  cy = static_cast<float>(y);
  width = static_cast<float>(4.0 * sqrt(l1));
  height = static_cast<float>(4.0 * sqrt(l2));
  angle_deg = static_cast<float>(0.5 * atan2(2.0 * cxy, cxx - cyy) * 57.29577951308232);
  return true;
}

}  // namespace vg::cuda_ops
