// The ring finder without findContours (cuda/kernels/ring_ops.h, after the
// labelling of label_ops.h, paired by cuda/ring_plan.h) run on the CPU over
// whole masks, the threads in a shuffled order, against vg::EllipseFinder's
// contours: the same rings (centre within 0.5 px, radii within 1 px) on
// rendered pads, nothing on solid or ragged shapes, and the same detections
// when the rest of the chain takes these rings. Needs no GPU.
#include "kernels/label_ops.h"
#include "label_grid.h"
#include "kernels/ring_ops.h"
#include "ring_chain.h"
#include "ring_plan.h"
#include "scene/scene.h"
#include "vision/landing_detector.h"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <numeric>
#include <random>
#include <vector>

namespace ops = vg::cuda_ops;

namespace {

using vg::test::grid_labels;

// Every kernel's per-thread function over the grid, in the kernels' order.
std::vector<vg::Ellipse> grid_rings(const cv::Mat& mask, const vg::EllipseParams& p, uint32_t seed = 1) {
  const int w = mask.cols, h = mask.rows, n = w * h;
  const std::vector<int> order = vg::test::thread_order(n, seed);
  const std::vector<int> ink = grid_labels(mask, true, order), paper = grid_labels(mask, false, order);
  const uint8_t* m = mask.data;
  std::vector<int> touches(static_cast<size_t>(n), 0);
  std::vector<double> own(static_cast<size_t>(n), 0.0), filled(static_cast<size_t>(n) * 6, 0.0);
  for (int i : order) {  // the moments kernel: own area and edge flags
    const int c = ops::component_at(m, ink.data(), paper.data(), i);
    own[size_t(c)] += 1.0;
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
  return vg::cuda::rings_from_candidates(accepted, p);
}

vg::media::SceneParams pad_scene(uint32_t seed) {
  vg::media::SceneParams p;
  p.pattern = seed % 2 ? vg::Pattern::Cross : vg::Pattern::Triangles;
  p.diameter_px = 40.f + 37.f * float(seed % 7);
  p.center = {300.f + 6.f * float(seed % 5), 230.f - 5.f * float(seed % 4)};
  p.rotation_deg = 41.f * float(seed);
  p.tilt_deg = 6.f * float(seed % 8);
  p.tilt_axis_deg = 17.f * float(seed);
  p.noise_sigma = 3.f;
  p.distractors = 4;
  p.background = vg::media::Background(seed % 4);
  p.seed = seed;
  return p;
}

const vg::Ellipse* nearest(const std::vector<vg::Ellipse>& rings, cv::Point2f c) {
  const vg::Ellipse* best = nullptr;
  for (const vg::Ellipse& e : rings)
    if (!best || cv::norm(e.center - c) < cv::norm(best->center - c)) best = &e;
  return best;
}

}  // namespace

TEST(CudaRingsGrid, APadsRingIsTheEllipseFindersRing) {
  const vg::EllipseFinder finder;
  int compared = 0;
  for (uint32_t seed = 1; seed <= 14; ++seed) {
    const ringtest::Binarized f = ringtest::binarized(pad_scene(seed));
    const vg::media::Scene& scene = f.scene;
    const auto cpu = finder.run(f.mask);  // the contours' rings (no small-ring search)
    const auto grid = grid_rings(f.mask, finder.params(), seed);
    const vg::Ellipse* c = nearest(cpu, scene.truth.center);
    if (!c || cv::norm(c->center - scene.truth.center) > 0.2 * scene.truth.radius_px) continue;
    ++compared;
    const vg::Ellipse* g = nearest(grid, c->center);
    ASSERT_TRUE(g) << "seed " << seed;
    EXPECT_LT(cv::norm(g->center - c->center), 0.5) << "seed " << seed;
    EXPECT_NEAR(g->mean_radius(), c->mean_radius(), 1.f) << "seed " << seed;
    EXPECT_NEAR(g->inner_radius, c->inner_radius, 1.f) << "seed " << seed;
  }
  EXPECT_GE(compared, 12);  // the CPU found nearly every pad's ring
}

TEST(CudaRingsGrid, LabelsInAnyOrderGiveTheSameRings) {
  const cv::Mat mask = ringtest::binarized(pad_scene(3)).mask;
  const vg::EllipseParams p;
  const auto a = grid_rings(mask, p, 1), c = grid_rings(mask, p, 99);
  ASSERT_EQ(a.size(), c.size());
  ASSERT_FALSE(a.empty());
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].center, c[i].center);
    EXPECT_EQ(a[i].axes, c[i].axes);
  }
}

TEST(CudaRingsGrid, DrawnShapes) {
  const vg::EllipseParams p;
  cv::Mat m = cv::Mat::zeros(200, 300, CV_8U);
  cv::ellipse(m, {{80, 100}, {90, 60}, 25}, cv::Scalar(255), 6);   // a ring, tilted
  cv::circle(m, {200, 60}, 25, cv::Scalar(255), cv::FILLED);         // a disc: no ring
  cv::rectangle(m, {170, 120}, {240, 180}, cv::Scalar(255), 5);      // a square outline: no ring
  cv::circle(m, {0, 190}, 30, cv::Scalar(255), 5);                    // cut by the frame: left to the CPU
  const auto rings = grid_rings(m, p);
  ASSERT_EQ(rings.size(), 1u);
  EXPECT_LT(cv::norm(rings[0].center - cv::Point2f(80, 100)), 0.3);
  // The stroke's outer and inner edges: 45 + 3 and 45 - 3 px on the major axis.
  EXPECT_NEAR(0.5f * std::max(rings[0].axes.width, rings[0].axes.height), 48.f, 1.f);
  EXPECT_NEAR(rings[0].inner_radius, 0.5f * (42.f + 27.f), 1.5f);
}

TEST(CudaRingsGrid, TheChainOnTheseRingsFindsTheSamePads) {
  // Segments, lines and the pattern rules on the grid's rings instead of the
  // contours': the same detections (centre within 0.25 px, heading within
  // 0.5 degrees).
  const vg::EllipseFinder finder;
  int found = 0;
  for (uint32_t seed = 1; seed <= 14; ++seed) {
    const ringtest::Binarized f = ringtest::binarized(pad_scene(seed));
    const auto cpu = ringtest::detections_on(f.gray, finder.run(f.mask));
    const auto grid = ringtest::detections_on(f.gray, grid_rings(f.mask, finder.params(), seed));
    ASSERT_EQ(grid.size(), cpu.size()) << "seed " << seed;
    for (size_t i = 0; i < cpu.size(); ++i) {
      EXPECT_EQ(grid[i].pattern, cpu[i].pattern) << "seed " << seed;
      EXPECT_LT(cv::norm(grid[i].center - cpu[i].center), 0.25) << "seed " << seed;
      if (cpu[i].heading_deg && grid[i].heading_deg) {
        const float d = std::fmod(std::abs(*grid[i].heading_deg - *cpu[i].heading_deg), 360.f);
        EXPECT_LT(std::min(d, 360.f - d), 0.5f) << "seed " << seed;
      }
    }
    found += !cpu.empty();
  }
  EXPECT_GE(found, 12);
}
