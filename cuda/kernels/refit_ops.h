// One thread's work for a tracked frame's ring refit on the device, for the
// device and the host: one ray's walk on the mask from the predicted centre
// (vg::EllipseFinder::refit_walk, ellipse_finder.cpp, operation for
// operation): the ink nearest 0.92 of the ray's reach within its search,
// then out to the paper beyond (the ring's outer edge) and in to the paper
// inside (its inner edge), at half-pixel steps. The rays (their directions
// and reaches) come from the host (EllipseFinder::refit_rays), so that on
// the host this gives the CPU's edge points to the bit
// (tests/cuda/test_refit_grid.cpp); the fit through them stays on the host
// (EllipseFinder::refit_from_hits).
#pragma once

#include <cmath>
#include <cstdint>

#include "label_ops.h"  // VG_HD

namespace vg::cuda_ops {

struct RefitRayIn {
  float dx, dy;  // unit
  float reach;   // px to the predicted ellipse
};

struct RefitHitOut {
  int outer, inner;  // found (1) or not (0)
  float ox, oy, ix, iy;
};

// The mask's pixel nearest (x, y): 1 ink, 0 paper, -1 off the mask.
VG_HD inline int refit_ink(const uint8_t* mask, int stride, int width, int height, float x, float y) {
  const long xi = lroundf(x), yi = lroundf(y);
  if (xi < 0 || yi < 0 || xi >= width || yi >= height) return -1;
  return mask[yi * stride + xi] ? 1 : 0;
}

VG_HD inline RefitHitOut refit_walk_at(const uint8_t* mask, int stride, int width, int height, float cx, float cy,
                                       const RefitRayIn& ray) {
  RefitHitOut hit{0, 0, 0.f, 0.f, 0.f, 0.f};
  const float reach = ray.reach, step = 0.5f;
  // center + r * dir, as cv::Point2f's operators make it.
  auto ink_at = [&](float r) { return refit_ink(mask, stride, width, height, cx + ray.dx * r, cy + ray.dy * r); };
  float start = -1.f;
  bool off = false;
  for (float d = 0.f; d <= 0.4f * reach && start < 0.f && !off; d += step) {
    const float rs[2] = {0.92f * reach + d, 0.92f * reach - d};
    for (int k = 0; k < 2; ++k) {
      const float r = rs[k];
      if (r < 0.65f * reach || r > 1.35f * reach) continue;
      const int here = ink_at(r);
      if (here < 0) {
        off = true;
        break;
      }
      if (here == 1) {
        start = r;
        break;
      }
    }
  }
  if (off || start < 0.f) return hit;
  float outer_r = -1.f, inner_r = -1.f;
  for (float r = start + step; r <= 1.35f * reach; r += step) {
    const int here = ink_at(r);
    if (here < 0) break;
    if (here == 0) {
      outer_r = r - 0.5f * step;
      break;
    }
  }
  if (outer_r < 0.f) return hit;
  for (float r = start - step; r >= 0.5f * reach; r -= step) {
    const int here = ink_at(r);
    if (here < 0) break;
    if (here == 0) {
      inner_r = r + 0.5f * step;
      break;
    }
  }
  hit.outer = 1;
  hit.ox = cx + ray.dx * outer_r;
  hit.oy = cy + ray.dy * outer_r;
  if (inner_r > 0.f) {
    hit.inner = 1;
    hit.ix = cx + ray.dx * inner_r;
    hit.iy = cy + ray.dy * inner_r;
  }
  return hit;
}

}  // namespace vg::cuda_ops
