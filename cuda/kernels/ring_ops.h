// One thread's work for the ring finder without findContours (issue 4),
// after the labelling of label_ops.h: every component of the mask (ink
// 8-connected, paper 4-connected; a component is named by its root, its
// first pixel in scan order, so ink and paper names never clash) knows the
// component around it (the one holding the pixel above its root), is
// "filled" with everything nested inside it, and is kept as a candidate
// ellipse when its filled region is one: the moments' ellipse, the area
// check (the filled area against that ellipse's), and the boundary check
// (every pixel of its outline near that ellipse). The candidates are then
// paired into rings as vg::EllipseFinder pairs its contours.
//
// For the device and the host: tests/cuda/test_rings_grid.cpp runs these
// over whole masks on the CPU against vg::EllipseFinder.
#pragma once

#include <cmath>
#include <cstdint>

#include "label_ops.h"

namespace vg::cuda_ops {

constexpr int kOutside = -2;  // no component around: the frame's outside

// The component a pixel belongs to (its root), from the two labellings.
VG_HD inline int component_at(const uint8_t* mask, const int* ink_labels, const int* paper_labels, long i) {
  return mask[i] ? ink_labels[i] : paper_labels[i];
}

// The component around the one whose root is `root`: the pixel above a
// component's first pixel is of the other class (were it of the same, it
// would be connected and come first), so it lies in the surrounding
// component. Paper that touches the frame's edge is the outside, and has
// nothing around it.
VG_HD inline int around(const uint8_t* mask, const int* ink_labels, const int* paper_labels, const int* touches_edge,
                        int width, int root) {
  if (root < width) return kOutside;
  if (!mask[root] && touches_edge[root]) return kOutside;
  const int a = component_at(mask, ink_labels, paper_labels, root - width);
  if (!mask[a] && touches_edge[a]) return kOutside;
  return a;
}

// The components pixel i counts in, filled: its own, then each around it out
// to (not including) the outside; at most kMaxDepth (a pad's ring, its
// inside, its figure, a hole in the figure, and a few more). `add(root)` is
// called for each.
constexpr int kMaxDepth = 8;
template <class Add>
VG_HD inline void fill_walk(const uint8_t* mask, const int* ink_labels, const int* paper_labels,
                            const int* touches_edge, int width, long i, Add add) {
  int c = component_at(mask, ink_labels, paper_labels, i);
  if (c == kNoLabel) return;
  if (!mask[c] && touches_edge[c]) return;  // the outside fills nothing
  for (int depth = 0; depth < kMaxDepth && c >= 0; ++depth) {
    add(c);
    c = around(mask, ink_labels, paper_labels, touches_edge, width, c);
  }
}

// The six raw moments of a filled component (m00, m10, m01, m20, m11, m02,
// pixel centres at integer coordinates) as an ellipse: moments_ellipse's.
VG_HD inline bool filled_ellipse(const double* m6, float& cx, float& cy, float& width, float& height,
                                 float& angle_deg) {
  ComponentMoments m;
  m.m00 = m6[0], m.m10 = m6[1], m.m01 = m6[2], m.m20 = m6[3], m.m11 = m6[4], m.m02 = m6[5];
  return moments_ellipse(m, cx, cy, width, height, angle_deg);
}

// A component's first test, from its filled moments alone (one thread a
// root): not on the frame's edge (a ring cut by the frame is left to the
// CPU's arcs), an ellipse of a ring's size and tilt, filling that ellipse to
// within the area tolerance (the area check: m00 against pi a b), a hole no
// smaller than 1.5 min-radius across its minor semi-axis (light specks in a
// dark ground), and ink not a solid blob (a ring's ink is 29% of its filled
// area; more than 70% is a disc or a speck). `own_m00` is the component's
// own pixel count.
struct RingCandidateParams {
  float min_radius, max_radius, max_axis_ratio, area_tolerance;
};
struct RingCandidate {
  float cx, cy, width, height, angle_deg;  // the filled region's ellipse (full axes, as cv::RotatedRect)
  float area_error;                        // |m00 - pi a b| / (pi a b)
  int root, around;                        // its component and the one around it
  int is_hole;
};
VG_HD inline bool ring_candidate(const double* filled_m6, double own_m00, bool is_hole, bool touches_edge,
                                 const RingCandidateParams& p, RingCandidate& out) {
  if (touches_edge) return false;
  float cx, cy, w, h, angle;
  if (!filled_ellipse(filled_m6, cx, cy, w, h, angle)) return false;
  const float a = 0.5f * w, b = 0.5f * h;  // a >= b
  const float mean_r = 0.5f * (a + b);
  if (mean_r < p.min_radius || mean_r > p.max_radius || a > p.max_axis_ratio * b) return false;
  const double ellipse_area = 3.14159265358979323846 * double(a) * double(b);
  const float error = static_cast<float>(fabs(filled_m6[0] - ellipse_area) / ellipse_area);
  if (error > p.area_tolerance) return false;
  if (is_hole && b < 1.5f * p.min_radius) return false;
  if (!is_hole && own_m00 > 0.7 * filled_m6[0]) return false;
  out.cx = cx, out.cy = cy, out.width = w, out.height = h, out.angle_deg = angle;
  out.area_error = error;
  out.is_hole = is_hole ? 1 : 0;
  return true;
}

// Whether pixel (x, y) is on its component's outline: a 4-neighbour lies in
// the component around it (for the outside: off the frame, or paper on the
// frame's edge).
VG_HD inline bool on_outline(const uint8_t* mask, const int* ink_labels, const int* paper_labels,
                             const int* touches_edge, int width, int height, int x, int y, int around_root) {
  const int dx[4] = {1, -1, 0, 0}, dy[4] = {0, 0, 1, -1};
  for (int k = 0; k < 4; ++k) {
    const int nx = x + dx[k], ny = y + dy[k];
    if (nx < 0 || ny < 0 || nx >= width || ny >= height) {
      if (around_root == kOutside) return true;
      continue;
    }
    const long j = static_cast<long>(ny) * width + nx;
    const int c = component_at(mask, ink_labels, paper_labels, j);
    if (c == around_root) return true;
    if (around_root == kOutside && !mask[j] && c >= 0 && touches_edge[c]) return true;
  }
  return false;
}

// An outline pixel's distance from its candidate's ellipse, in radii
// (|normalised radius - 1|), scaled to an int for an atomic max (1e-4 radii
// a unit). The outline's pixel centres lie half a pixel inside the region's
// edge, which the limit allows for (ring_limit).
constexpr float kDeviationScale = 10000.f;
VG_HD inline int outline_deviation(const RingCandidate& c, int x, int y) {
  const float th = c.angle_deg * 0.017453292519943295f, cs = cosf(th), sn = sinf(th);
  const float u = ((float(x) - c.cx) * cs + (float(y) - c.cy) * sn) / (0.5f * c.width);
  const float v = (-(float(x) - c.cx) * sn + (float(y) - c.cy) * cs) / (0.5f * c.height);
  const float d = fabsf(sqrtf(u * u + v * v) - 1.f);
  return static_cast<int>(fminf(d, 100.f) * kDeviationScale);
}

// The largest deviation a candidate's outline may have: the finder's
// boundary tolerance plus 1.5 px over its minor semi-axis (as the CPU's
// moments test: half a pixel for the pixel centres, a pixel for the
// digital outline).
VG_HD inline int ring_limit(const RingCandidate& c, float boundary_tolerance) {
  const float b = 0.5f * (c.width < c.height ? c.width : c.height);
  return static_cast<int>((boundary_tolerance + 1.5f / b) * kDeviationScale);
}

}  // namespace vg::cuda_ops
