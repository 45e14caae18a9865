// One thread's work for the line joiner's refinement profiles (a kernel of
// the whole joiner, line_ops.h), for the device and the host: one sample's
// edge across a joined line -- the profile across it, its strongest step and
// that step's sub-pixel place -- as vg::edge_peak makes it
// (line_joiner.cpp), operation for operation. The grid tests
// (tests/cuda/test_join_grid.cpp) run it on the CPU.
#pragma once

#include <cmath>
#include <cstdint>

#include "figure_ops.h"  // figure_bilinear: vg::bilinear

namespace vg::cuda_ops {

constexpr float kEdgeStep = 0.5f;  // vg::kEdgeStep
constexpr int kMaxEdgeHalf = 12;   // vg::kMaxEdgeHalf

// A joined line as its edge search sees it.
struct EdgeLine {
  float px, py;  // its point
  float dx, dy;  // its direction (unit)
  float nx, ny;  // across it (vg::EdgeSearch::normal)
  int half;      // the profile's reach each side, in steps (at most kMaxEdgeHalf)
};

// The sample's peak: found (1) or not (0), where, and the step's sign.
struct EdgePeak {
  int found;
  float x, y, sign;
};

VG_HD inline EdgePeak edge_peak_at(const uint8_t* gray, int stride, int width, int height, const EdgeLine& l, float t) {
  EdgePeak out{0, 0.f, 0.f, 0.f};
  const int half = l.half;
  if (half > kMaxEdgeHalf || half < 1) return out;
  float profile[2 * kMaxEdgeHalf + 3];
  const float px = l.px + t * l.dx, py = l.py + t * l.dy;
  for (int k = -half - 1; k <= half + 1; ++k) {
    const float s = static_cast<float>(k) * kEdgeStep;
    const float v = figure_bilinear(gray, stride, width, height, px + s * l.nx, py + s * l.ny);
    if (v < 0.f) return out;
    profile[k + half + 1] = v;
  }
  float best = 0.f;
  int best_k = 0;
  for (int k = -half; k <= half; ++k) {
    const float d = profile[k + half + 2] - profile[k + half];
    if (fabsf(d) > fabsf(best)) best = d, best_k = k;
  }
  if (best_k == -half || best_k == half || fabsf(best) < 4.f) return out;
  const float dl = fabsf(profile[best_k - 1 + half + 2] - profile[best_k - 1 + half]);
  const float dc = fabsf(profile[best_k + half + 2] - profile[best_k + half]);
  const float dr = fabsf(profile[best_k + 1 + half + 2] - profile[best_k + 1 + half]);
  const float den = dl - 2.f * dc + dr;
  const float off = den < 0.f ? 0.5f * (dl - dr) / den : 0.f;
  const float s = (static_cast<float>(best_k) + off) * kEdgeStep;
  out.found = 1;
  out.x = px + s * l.nx;
  out.y = py + s * l.ny;
  out.sign = best > 0.f ? 1.f : -1.f;
  return out;
}

}  // namespace vg::cuda_ops
