// The ring finder without findContours (cuda/kernels/ring_ops.h): its
// settings from a vg::EllipseFinder, and the rings from its candidates,
// paired as vg::EllipseFinder pairs its contours (a hole with the ink around
// it is one ring; a hole alone is a ring's inner edge, its outer edge from
// the ring's proportions; an ink outline alone is a ring's outer edge).
// Header only, for the host class, the tests and the benchmark.
#pragma once

#include "kernels/arc_ops.h"
#include "kernels/refit_ops.h"
#include "kernels/ring_ops.h"
#include "vision/ellipse_finder.h"

#include <opencv2/core.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

namespace vg::cuda {

// A tracked frame's ring as the device refitted it (refit_fit_at; ok == 1).
inline Ellipse refit_ellipse(const cuda_ops::RefitFitOut& fit) {
  Ellipse e;
  e.center = {fit.cx, fit.cy};
  e.axes = {fit.width, fit.height};
  e.angle_deg = fit.angle_deg;
  e.area_error = fit.area_error;
  e.inner_radius = fit.inner_radius;
  return e;
}

inline cuda_ops::RingCandidateParams ring_candidate_params(const EllipseParams& p, int width, int height) {
  const float max_radius = p.max_radius > 0.f ? p.max_radius : 0.5f * float(std::hypot(width, height));
  return {p.min_radius, max_radius, p.max_axis_ratio, p.area_tolerance};
}

inline cuda_ops::ArcParams arc_params(const EllipseParams& p) {
  return {2.f * 3.14159265358979323846f * p.min_radius * 0.6f, 4.f * p.min_radius};
}

// A ring cut by the frame's edge, made from the arcs of the ink component
// `root`.
struct CutRing {
  int root;
  Ellipse ring;
};

// The cut rings from the fitted arcs (in any order): each component's arcs
// that pass fit_arc's tests (accept_arc), made into its ring as
// vg::EllipseFinder makes it (cut_ring_from_arcs); in the order of their roots.
inline std::vector<CutRing> cut_rings_from_arcs(std::vector<cuda_ops::ArcGroup> fitted, const EllipseParams& p,
                                                float max_radius) {
  std::sort(fitted.begin(), fitted.end(), [](const cuda_ops::ArcGroup& a, const cuda_ops::ArcGroup& b) {
    return a.root != b.root ? a.root < b.root : a.paper < b.paper;
  });
  std::vector<CutRing> out;
  for (size_t first = 0; first < fitted.size();) {
    size_t last = first;
    while (last < fitted.size() && fitted[last].root == fitted[first].root) ++last;
    std::vector<CutArc> arcs;
    std::vector<bool> ink_outside;
    for (size_t k = first; k < last; ++k) {
      const cuda_ops::ArcGroup& g = fitted[k];
      const cv::RotatedRect fit({g.cx, g.cy}, {g.width, g.height}, g.angle_deg);
      int sectors = 0;
      for (int bit = 0; bit < 12; ++bit) sectors += (g.sectors >> bit) & 1;
      if (auto arc = accept_arc(fit, float(g.max_deviation) / cuda_ops::kArcDeviationScale, sectors,
                                double(g.squared) / cuda_ops::kArcSquaredScale, g.count, p, max_radius)) {
        arcs.push_back(*arc);
        ink_outside.push_back(g.ink_outside != 0);
      }
    }
    if (auto ring = cut_ring_from_arcs(arcs, [&](size_t k) { return bool(ink_outside[k]); }))
      out.push_back({fitted[first].root, *ring});
    first = last;
  }
  return out;
}

// `accepted`: the candidates whose outline passed ring_limit, in the order of
// their roots; `cut`: the rings cut by the frame's edge (cut_rings_from_arcs),
// which a hole inside them pairs with as with a whole ring's outer edge.
inline std::vector<Ellipse> rings_from_candidates(const std::vector<cuda_ops::RingCandidate>& candidates,
                                                  const EllipseParams& p, const std::vector<CutRing>& cut = {}) {
  auto ellipse_of = [](const cuda_ops::RingCandidate& c) {
    Ellipse e;
    e.center = {c.cx, c.cy};
    e.area_error = c.area_error;
    // As the CPU's fits give an ellipse (fit_ellipse_direct, cv::fitEllipse):
    // the width the shorter axis, the angle its direction in [0, 180). The
    // same ellipse either way, but the rings' search resamples each ring
    // along its axes: written the other way, its patch is turned a quarter,
    // and Hough sees its figure's edges on another grid.
    float w = c.width, h = c.height, angle = c.angle_deg;
    // The filled region's moments give its true edge; the CPU's contour runs
    // through the edge pixels' centres, half a pixel inside an ink region's
    // outer edge and half a pixel outside a hole (its ink border). Moved
    // there, the ring is the CPU's size (within a few hundredths of a pixel
    // on the benchmark sets' pads), and so is what the rings' search and the
    // figure comparison see inside it.
    const float edge = c.is_hole ? 1.f : -1.f;  // full axes: half a pixel a side
    w += edge;
    h += edge;
    if (w > h) {
      std::swap(w, h);
      angle += 90.f;
    }
    angle = std::fmod(angle, 180.f);
    if (angle < 0.f) angle += 180.f;
    e.axes = {w, h};
    e.angle_deg = angle;
    return e;
  };
  // The kernels tested the radius on the moments' edges: an ink region just
  // over min_radius there may be under it at the contour's, which the CPU's
  // fit refuses.
  std::vector<cuda_ops::RingCandidate> accepted;
  accepted.reserve(candidates.size());
  for (const cuda_ops::RingCandidate& c : candidates)
    if (c.is_hole || ellipse_of(c).mean_radius() >= p.min_radius) accepted.push_back(c);
  std::vector<bool> used(accepted.size() + cut.size(), false);
  std::vector<Ellipse> rings;
  std::vector<size_t> ring_of(accepted.size() + cut.size(), size_t(-1));
  for (size_t i = 0; i < accepted.size(); ++i) {
    const cuda_ops::RingCandidate& hole = accepted[i];
    if (!hole.is_hole) continue;
    // Its outer edge: a whole ring's (entries 0..), or a cut one's (after them).
    size_t o = size_t(-1);
    Ellipse ring;
    const auto outer = std::find_if(accepted.begin(), accepted.end(), [&](const cuda_ops::RingCandidate& c) {
      return !c.is_hole && c.root == hole.around;
    });
    const auto cut_outer =
        std::find_if(cut.begin(), cut.end(), [&](const CutRing& c) { return c.root == hole.around; });
    if (outer != accepted.end()) {
      o = size_t(outer - accepted.begin());
      ring = ellipse_of(*outer);
    } else if (cut_outer != cut.end()) {
      o = accepted.size() + size_t(cut_outer - cut.begin());
      ring = cut_outer->ring;
    } else {
      continue;
    }
    const float inner = ellipse_of(hole).mean_radius();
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
  for (size_t i = 0; i < cut.size(); ++i)
    if (!used[accepted.size() + i]) rings.push_back(cut[i].ring);
  std::stable_sort(rings.begin() + long(paired), rings.end(),
                   [](const Ellipse& a, const Ellipse& b) { return a.area_error < b.area_error; });
  if (int(rings.size()) > p.max_ellipses) rings.resize(size_t(p.max_ellipses));
  return rings;
}

}  // namespace vg::cuda
