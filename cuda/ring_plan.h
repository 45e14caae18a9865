// The ring finder without findContours (cuda/kernels/ring_ops.h): its
// settings from a vg::EllipseFinder, and the rings from its candidates,
// paired as vg::EllipseFinder pairs its contours (a hole with the ink around
// it is one ring; a hole alone is a ring's inner edge, its outer edge from
// the ring's proportions; an ink outline alone is a ring's outer edge).
// Header only, for the host class, the tests and the benchmark.
#pragma once

#include "kernels/ring_ops.h"
#include "vision/ellipse_finder.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace vg::cuda {

inline cuda_ops::RingCandidateParams ring_candidate_params(const EllipseParams& p, int width, int height) {
  const float max_radius = p.max_radius > 0.f ? p.max_radius : 0.5f * float(std::hypot(width, height));
  return {p.min_radius, max_radius, p.max_axis_ratio, p.area_tolerance};
}

// `accepted`: the candidates whose outline passed ring_limit, in the order of
// their roots.
inline std::vector<Ellipse> rings_from_candidates(const std::vector<cuda_ops::RingCandidate>& accepted,
                                                  const EllipseParams& p) {
  constexpr float kRingRatio = 0.84f;  // inner / outer radius (PATTERNS.md)
  auto ellipse_of = [](const cuda_ops::RingCandidate& c) {
    Ellipse e;
    e.center = {c.cx, c.cy};
    e.axes = {c.width, c.height};
    e.angle_deg = c.angle_deg;
    e.area_error = c.area_error;
    return e;
  };
  std::vector<bool> used(accepted.size(), false);
  std::vector<Ellipse> rings;
  std::vector<size_t> ring_of(accepted.size(), size_t(-1));
  for (size_t i = 0; i < accepted.size(); ++i) {
    const cuda_ops::RingCandidate& hole = accepted[i];
    if (!hole.is_hole) continue;
    const auto outer = std::find_if(accepted.begin(), accepted.end(), [&](const cuda_ops::RingCandidate& c) {
      return !c.is_hole && c.root == hole.around;
    });
    if (outer == accepted.end()) continue;
    const size_t o = size_t(outer - accepted.begin());
    Ellipse ring = ellipse_of(*outer);
    const float inner = 0.25f * (hole.width + hole.height);
    const float ratio = inner / ring.mean_radius();
    const float offset = std::hypot(hole.cx - ring.center.x, hole.cy - ring.center.y);
    if (ratio < 0.55f || ratio > 0.97f || offset > 0.15f * ring.mean_radius()) continue;
    used[i] = true;
    if (used[o]) {  // several holes (a cross touching the ring splits it): the largest
      rings[ring_of[o]].inner_radius = std::max(rings[ring_of[o]].inner_radius, inner);
      continue;
    }
    ring.inner_radius = inner;
    ring_of[o] = rings.size();
    rings.push_back(ring);
    used[o] = true;
  }
  const size_t paired = rings.size();
  for (size_t i = 0; i < accepted.size(); ++i) {
    if (used[i]) continue;
    Ellipse e = ellipse_of(accepted[i]);
    if (accepted[i].is_hole) {
      e.inner_radius = e.mean_radius();
      e.axes = {e.axes.width / kRingRatio, e.axes.height / kRingRatio};
    }
    rings.push_back(e);
  }
  std::stable_sort(rings.begin() + long(paired), rings.end(),
                   [](const Ellipse& a, const Ellipse& b) { return a.area_error < b.area_error; });
  if (int(rings.size()) > p.max_ellipses) rings.resize(size_t(p.max_ellipses));
  return rings;
}

}  // namespace vg::cuda
