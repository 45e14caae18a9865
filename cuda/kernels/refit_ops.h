// One thread's work for a tracked frame's ring refit on the device, for the
// device and the host: one ray's walk on the mask from the predicted centre
// (vg::EllipseFinder::refit_walk, ellipse_finder.cpp, operation for
// operation): the ink nearest 0.92 of the ray's reach within its search,
// then out to the paper beyond (the ring's outer edge) and in to the paper
// inside (its inner edge), at half-pixel steps. The rays (their directions
// and reaches) come from the host (EllipseFinder::refit_rays), so that on
// the host this gives the CPU's edge points to the bit
// (tests/cuda/test_refit_grid.cpp). Then the fit through them
// (EllipseFinder::refit_from_hits, one thread: refit_fit_at) and, for the
// segment stage's patch of the refitted ring, its plan
// (SegmentFinder::ring_patches: tracked_patch_plan_at), so that a tracked
// frame's ring and its patch need no wait between the ellipse and the
// segment stages.
#pragma once

#include <cmath>
#include <cstdint>

#include "arc_ops.h"  // the direct fit
#include "label_ops.h"  // VG_HD
#include "patch_ops.h"  // PatchPlan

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

// ---- The fit through the hits (EllipseFinder::refit_from_hits) -------------

constexpr int kRefitRays = 72;  // EllipseFinder::kRefitRays

// The refitted ring (vg::Ellipse's fields), ok = 0 when the refit failed.
struct RefitFitOut {
  int ok;
  float cx, cy, width, height, angle_deg, area_error, inner_radius;
};

// vg::fit_ellipse_direct's answer through the hits' outer (or inner) edge
// points, in the hits' order: their mean, their spread (the mean absolute
// deviation) as the scale, the sums of x^i y^j in doubles as the CPU adds
// them (direct_fit's loops), then the fit's common part
// (direct_fit_moments). Only the 3 x 3 inverse and the cubic's roots are
// computed otherwise than with OpenCV's: the same ellipse to about 1e-5 px.
VG_HD inline bool refit_direct_fit(const RefitHitOut* hits, int count, bool inner, float& cx, float& cy,
                                   float& width, float& height, float& angle_deg) {
  auto use = [&](int k) { return hits[k].outer == 1 && (!inner || hits[k].inner == 1); };
  auto px = [&](int k) { return inner ? hits[k].ix : hits[k].ox; };
  auto py = [&](int k) { return inner ? hits[k].iy : hits[k].oy; };
  int n = 0;
  double mx = 0, my = 0;
  for (int k = 0; k < count; ++k)
    if (use(k)) mx += double(px(k)), my += double(py(k)), ++n;
  if (n < 5) return false;
  mx /= double(n), my /= double(n);
  double spread = 0;
  for (int k = 0; k < count; ++k)
    if (use(k)) spread += fabs(double(px(k)) - mx) + fabs(double(py(k)) - my);
  const double scale = spread > 0 ? 0.5 * spread / double(n) : 1.0;
  double s[5][5] = {};
  for (int k = 0; k < count; ++k) {
    if (!use(k)) continue;
    const double x = (double(px(k)) - mx) / scale, y = (double(py(k)) - my) / scale;
    const double xx = x * x, yy = y * y;
    s[0][0] += 1, s[1][0] += x, s[0][1] += y;
    s[2][0] += xx, s[1][1] += x * y, s[0][2] += yy;
    s[3][0] += xx * x, s[2][1] += xx * y, s[1][2] += x * yy, s[0][3] += yy * y;
    s[4][0] += xx * xx, s[3][1] += xx * x * y, s[2][2] += xx * yy, s[1][3] += x * yy * y, s[0][4] += yy * yy;
  }
  return direct_fit_moments(s, mx, my, scale, 0.0, 0.0, cx, cy, width, height, angle_deg);
}

// EllipseFinder::refit_from_hits, operation for operation after the fit:
// the ring through the outer edge points when enough rays found it, near
// the prediction and every point on it (the contour fit's boundary test);
// its hole's radius from the inner points when they fit a hole of a ring's
// proportions.
VG_HD inline RefitFitOut refit_fit_at(const RefitHitOut* hits, int count, float pcx, float pcy, float pwidth,
                                      float pheight, float boundary_tolerance) {
  RefitFitOut out{0, 0.f, 0.f, 0.f, 0.f, 0.f, 0.f, 0.f};
  const float a = 0.5f * pwidth, b = 0.5f * pheight;
  if (!(a > 2.f && b > 2.f) || count != kRefitRays) return out;
  int outer = 0, inner = 0;
  for (int k = 0; k < count; ++k)
    if (hits[k].outer == 1) outer += 1, inner += hits[k].inner == 1;
  const int least = int(0.6 * kRefitRays);  // size_t(0.6 * kRays): 43
  if (outer < least || outer < 6) return out;
  float cx, cy, w, h, angle;
  if (!refit_direct_fit(hits, count, false, cx, cy, w, h, angle)) return out;
  const float fa = 0.5f * w, fb = 0.5f * h;
  const float mean = 0.5f * (fa + fb), predicted_mean = 0.5f * (a + b);
  if (!(mean > 0.75f * predicted_mean && mean < 1.25f * predicted_mean)) return out;
  // cv::norm of a Point2f difference: the float difference, in doubles.
  auto norm = [](float dx, float dy) { return sqrt(double(dx) * dx + double(dy) * dy); };
  if (norm(cx - pcx, cy - pcy) > 0.3f * predicted_mean) return out;
  // on_ellipse (ellipse_finder.cpp): every point within the limit.
  const float limit = boundary_tolerance + 1.0f / fminf(fa, fb);
  const float th = angle * float(3.14159265358979323846) / 180.f, c = cosf(th), sn = sinf(th);
  double squared = 0;
  for (int k = 0; k < count; ++k) {
    if (hits[k].outer != 1) continue;
    const float x = hits[k].ox - cx, y = hits[k].oy - cy;
    const float u = (x * c + y * sn) / fa, v = (-x * sn + y * c) / fb;
    const float dev = sqrtf(u * u + v * v) - 1.f;
    if (fabsf(dev) > limit) return out;
    squared += double(dev) * dev;
  }
  out.ok = 1;
  out.cx = cx, out.cy = cy, out.width = w, out.height = h, out.angle_deg = angle;
  out.area_error = float(sqrt(squared / double(outer)));
  float icx, icy, iw, ih, iangle;
  if (inner >= least && refit_direct_fit(hits, count, true, icx, icy, iw, ih, iangle)) {
    const float r = 0.25f * (iw + ih);
    if (r > 0.55f * mean && r < 0.97f * mean && norm(icx - cx, icy - cy) < 0.15f * mean) out.inner_radius = r;
  }
  return out;
}

// ---- The refitted ring's patch (SegmentFinder::ring_patches) ---------------

// The patch's settings (vg::SegmentParams: normalized_radius, region_radius;
// SegmentFinder::patch_half).
struct TrackedPatchParams {
  int normalized_radius;
  float region_radius;
  int half;
};

// The ring's patch plan as ring_patches makes it: the disc's radius (the
// one cv::circle fills), and the affine map from the patch to the image in
// doubles (only cos and sin may round otherwise than the host's). The disc
// itself is the host's table's (disc_pixels from it too).
VG_HD inline int tracked_patch_plan_at(const RefitFitOut& e, const TrackedPatchParams& p, PatchPlan& plan) {
  const int rn = p.normalized_radius, half = p.half;
  float reach = p.region_radius;
  const float mean_radius = 0.25f * (e.width + e.height);
  if (e.inner_radius > 0.f) reach = fminf(reach, 0.92f * e.inner_radius / mean_radius);
  const int radius = int(float(rn) * reach);
  const double th = double(e.angle_deg) * 3.14159265358979323846 / 180.0;
  const double a = 0.5 * double(e.width) / rn, b = 0.5 * double(e.height) / rn;
  const double c = cos(th), s = sin(th);
  plan.m[0] = c * a, plan.m[1] = -s * b, plan.m[2] = 0;
  plan.m[3] = s * a, plan.m[4] = c * b, plan.m[5] = 0;
  plan.m[2] = double(e.cx) - (plan.m[0] * half + plan.m[1] * half);
  plan.m[5] = double(e.cy) - (plan.m[3] * half + plan.m[4] * half);
  return radius;
}

}  // namespace vg::cuda_ops
