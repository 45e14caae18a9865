// The CUDA ring finder's kernels (cuda/kernels/ring_ops.h and arc_ops.h,
// after the labelling of label_ops.h, paired by cuda/ring_plan.h) run on the
// CPU over a whole mask, every kernel's threads in a given shuffled order:
// the rings vgcudaellipsefinder finds in a mask, without a GPU. Shared by the
// ring finder's grid test and the quality benchmark's --cuda-rings.
#pragma once

#include "kernels/arc_ops.h"
#include "kernels/label_ops.h"
#include "kernels/ring_ops.h"
#include "label_grid.h"
#include "ring_plan.h"
#include "vision/ellipse_finder.h"

#include <opencv2/core.hpp>

#include <algorithm>
#include <cstdint>
#include <vector>

namespace vg::test {

namespace ring_grid_detail {
namespace ops = vg::cuda_ops;
inline int host_compare_exchange(int* address, int expected, int desired) {
  const int old = *address;
  if (old == expected) *address = desired;
  return old;
}

// The arc kernels' per-thread functions over the grid (kernels/arc_kernels.cu),
// the threads in `order`; the fitted arcs in the order the compaction's
// threads (shuffled too) append them.
inline std::vector<ops::ArcGroup> grid_arcs(const cv::Mat& mask, const std::vector<int>& ink, const std::vector<int>& paper,
                                     const std::vector<int>& own, const std::vector<int>& touches,
                                     const std::vector<int>& order, const ops::ArcParams& params, uint32_t seed) {
  const int w = mask.cols, h = mask.rows, n = w * h;
  const uint8_t* m = mask.data;
  constexpr int K = ops::kArcsPerComponent;
  std::vector<int> slot_of(size_t(n), -1), roots;
  for (int r : order) {  // the slots kernel, one thread a root
    if (!m[r] || ink[size_t(r)] != r || !ops::arc_component(m, r, own[size_t(r)], touches[size_t(r)], params.min_points))
      continue;
    slot_of[size_t(r)] = int(roots.size());
    roots.push_back(r);
  }
  std::vector<ops::ArcGroup> groups(roots.size() * K);
  for (ops::ArcGroup& g : groups) ops::arc_reset(g);
  std::vector<int> keys(groups.size(), ops::kNoKey);
  for (int i : order) {  // the sums kernel
    if (!m[i] || slot_of[size_t(ink[size_t(i)])] < 0) continue;
    const int root = ink[size_t(i)], slot = slot_of[size_t(root)], x = i % w, y = i / w;
    int papers[4];
    const int count = ops::outline_papers(m, paper.data(), touches.data(), w, h, x, y, papers);
    long long terms[ops::kArcSums];
    ops::arc_terms(x, y, root % w, root / w, terms);
    for (int q = 0; q < count; ++q) {
      const int k = ops::arc_of(keys.data(), slot, papers[q], host_compare_exchange);
      if (k < 0) continue;
      ops::ArcGroup& g = groups[size_t(k)];
      ++g.count;
      g.min_x = std::min(g.min_x, x), g.min_y = std::min(g.min_y, y);
      g.max_x = std::max(g.max_x, x), g.max_y = std::max(g.max_y, y);
      for (int t = 0; t < ops::kArcSums; ++t) g.sums[t] += terms[t];
    }
  }
  for (size_t k = 0; k < groups.size(); ++k) {  // the fit kernel
    groups[k].paper = keys[k];
    groups[k].root = roots[k / K];
    ops::arc_fit(groups[k], m, w, h, params);
  }
  for (int i : order) {  // the points kernel
    if (!m[i] || slot_of[size_t(ink[size_t(i)])] < 0) continue;
    const int slot = slot_of[size_t(ink[size_t(i)])], x = i % w, y = i / w;
    int papers[4];
    const int count = ops::outline_papers(m, paper.data(), touches.data(), w, h, x, y, papers);
    for (int q = 0; q < count; ++q)
      for (int k = slot * K; k < (slot + 1) * K; ++k) {
        ops::ArcGroup& g = groups[size_t(k)];
        if (g.paper != papers[q]) continue;
        if (g.valid) {
          const ops::ArcPoint p = ops::arc_point(g, x, y);
          g.max_deviation = std::max(g.max_deviation, p.deviation);
          g.sectors |= 1 << p.sector;
          g.squared += p.squared;
        }
        break;
      }
  }
  std::vector<ops::ArcGroup> fitted;  // the compaction kernel
  for (int k : vg::test::thread_order(int(groups.size()), seed + 7))
    if (groups[size_t(k)].valid) fitted.push_back(groups[size_t(k)]);
  return fitted;
}

}  // namespace ring_grid_detail

namespace ops = vg::cuda_ops;

// Every kernel's per-thread function over the grid, in the kernels' order;
// with `cut`, the rings cut by the frame's edge too (the arc kernels).
inline std::vector<vg::Ellipse> grid_rings(const cv::Mat& mask, const vg::EllipseParams& p, uint32_t seed = 1,
                                    bool cut = true) {
  const int w = mask.cols, h = mask.rows, n = w * h;
  const std::vector<int> order = vg::test::thread_order(n, seed);
  const std::vector<int> ink = grid_labels(mask, true, order), paper = grid_labels(mask, false, order);
  const uint8_t* m = mask.data;
  std::vector<int> touches(static_cast<size_t>(n), 0), own(static_cast<size_t>(n), 0);
  std::vector<double> filled(static_cast<size_t>(n) * 6, 0.0);
  for (int i : order) {  // the moments kernel: own area and edge flags
    const int c = ops::component_at(m, ink.data(), paper.data(), i);
    own[size_t(c)] += 1;
    if (ops::on_edge(i % w, i / w, w, h)) touches[size_t(c)] = 1;
  }
  for (int i : order) {  // the fill kernel
    const ops::PixelTerms t = ops::pixel_terms(i % w, i / w);
    ops::fill_walk(m, ink.data(), paper.data(), touches.data(), w, i, [&](int root) {
      double* f = &filled[size_t(root) * 6];
      f[0] += t.m00, f[1] += t.m10, f[2] += t.m01, f[3] += t.m20, f[4] += t.m11, f[5] += t.m02;
    });
  }
  const ops::RingCandidateParams params = vg::cuda::ring_candidate_params(p, w, h);
  std::vector<ops::RingCandidate> candidates;
  std::vector<int> candidate_of(static_cast<size_t>(n), -1);
  for (int r = 0; r < n; ++r) {  // the candidate kernel, one thread a root (compacted in root order)
    if (ops::component_at(m, ink.data(), paper.data(), r) != r) continue;
    ops::RingCandidate c;
    if (!ops::ring_candidate(&filled[size_t(r) * 6], own[size_t(r)], m[r] == 0, touches[size_t(r)] != 0, params, c))
      continue;
    c.root = r;
    c.around = ops::around(m, ink.data(), paper.data(), touches.data(), w, r);
    candidate_of[size_t(r)] = int(candidates.size());
    candidates.push_back(c);
  }
  std::vector<int> deviation(candidates.size(), 0);
  for (int i : order) {  // the outline kernel: the largest deviation, by atomic max
    const int k = candidate_of[size_t(ops::component_at(m, ink.data(), paper.data(), i))];
    if (k < 0) continue;
    const ops::RingCandidate& c = candidates[size_t(k)];
    if (!ops::on_outline(m, ink.data(), paper.data(), touches.data(), w, h, i % w, i / w, c.around)) continue;
    deviation[size_t(k)] = std::max(deviation[size_t(k)], ops::outline_deviation(c, i % w, i / w));
  }
  std::vector<ops::RingCandidate> accepted;
  for (size_t k = 0; k < candidates.size(); ++k)
    if (deviation[k] <= ops::ring_limit(candidates[k], p.boundary_tolerance)) accepted.push_back(candidates[k]);
  std::vector<vg::cuda::CutRing> cut_rings;
  if (cut) {
    const vg::EllipseFinder finder(p);
    cut_rings = vg::cuda::cut_rings_from_arcs(
        ring_grid_detail::grid_arcs(mask, ink, paper, own, touches, order, vg::cuda::arc_params(p), seed), p,
        finder.max_radius_for(mask.size()));
  }
  return vg::cuda::rings_from_candidates(accepted, p, cut_rings);
}

}  // namespace vg::test
