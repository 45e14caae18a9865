// The ring finder without findContours (cuda/kernels/ring_ops.h, after the
// labelling of label_ops.h, paired by cuda/ring_plan.h) run on the CPU over
// whole masks, the threads in a shuffled order, against vg::EllipseFinder's
// contours: the same rings (centre within 0.5 px, radii within 1 px) on
// rendered pads, nothing on solid or ragged shapes, and the same detections
// when the rest of the chain takes these rings. Needs no GPU.
#include "kernels/arc_ops.h"
#include "kernels/label_ops.h"
#include "label_grid.h"
#include "ring_grid.h"
#include "kernels/ring_ops.h"
#include "vision/geometry.h"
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

using ringtest::nearest;
using ringtest::off_the_frame;
using vg::test::grid_labels;
using vg::test::grid_rings;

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
    // The moments' true edges moved half a pixel to where the contours run
    // (ring_plan.h): the CPU's radii to a quarter of a pixel, and its
    // convention (the width the shorter axis, the angle in [0, 180)).
    EXPECT_NEAR(g->mean_radius(), c->mean_radius(), 0.25f) << "seed " << seed;
    EXPECT_NEAR(g->inner_radius, c->inner_radius, 0.25f) << "seed " << seed;
    EXPECT_LE(g->axes.width, g->axes.height) << "seed " << seed;
    EXPECT_GE(g->angle_deg, 0.f) << "seed " << seed;
    EXPECT_LT(g->angle_deg, 180.f) << "seed " << seed;
    if (c->axes.height > 1.05f * c->axes.width) {  // an angle to compare
      const float d = std::abs(g->angle_deg - c->angle_deg);
      EXPECT_LT(std::min(d, 180.f - d), 2.f) << "seed " << seed;
    }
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
  cv::circle(m, {0, 190}, 30, cv::Scalar(255), 5);                    // cut by the frame: the arcs' part
  const auto rings = grid_rings(m, p, 1, false);
  ASSERT_EQ(rings.size(), 1u);
  EXPECT_LT(cv::norm(rings[0].center - cv::Point2f(80, 100)), 0.3);
  // The stroke's outer and inner edges: 45 + 3 and 45 - 3 px on the major axis.
  EXPECT_NEAR(0.5f * std::max(rings[0].axes.width, rings[0].axes.height), 48.f, 1.f);
  EXPECT_NEAR(rings[0].inner_radius, 0.5f * (42.f + 27.f), 1.5f);
}

// Segments, lines and the pattern rules on the grid's rings instead of the
// contours': the same detections (centre within 0.25 px, heading within 0.5
// degrees) on `seeds` scenes, a pad on at least `min_found`.
static void expect_the_chain_finds_the_same_pads(vg::media::SceneParams (*scene)(uint32_t), uint32_t seeds, int min_found) {
  const vg::EllipseFinder finder;
  int found = 0, same = 0;
  for (uint32_t seed = 1; seed <= seeds; ++seed) {
    const ringtest::Binarized f = ringtest::binarized(scene(seed));
    const auto cpu = ringtest::detections_on(f.gray, finder.run(f.mask));
    same += ringtest::same_detections(ringtest::detections_on(f.gray, grid_rings(f.mask, finder.params(), seed)), cpu,
                                      seed);
    found += !cpu.empty();
  }
  EXPECT_GE(found, min_found);
  EXPECT_GE(same, int(seeds) - 1) << "frames whose detections are the CPU's to 0.25 px and 0.5 degrees";
}

TEST(CudaRingsGrid, TheChainOnTheseRingsFindsTheSamePads) { expect_the_chain_finds_the_same_pads(pad_scene, 14, 12); }

namespace {

// The sums the arc kernels add for `points`, about (rx, ry).
std::vector<long long> sums_of(const std::vector<cv::Point>& points, int rx, int ry) {
  std::vector<long long> sums(ops::kArcSums, 0);
  long long terms[ops::kArcSums];
  for (const cv::Point& q : points) {
    ops::arc_terms(q.x, q.y, rx, ry, terms);
    for (int t = 0; t < ops::kArcSums; ++t) sums[size_t(t)] += terms[t];
  }
  return sums;
}

cv::RotatedRect fit_of_sums(const std::vector<cv::Point>& points, int rx, int ry) {
  const std::vector<long long> sums = sums_of(points, rx, ry);
  cv::RotatedRect r;
  if (!ops::direct_fit_sums(sums.data(), int(points.size()), rx, ry, r.center.x, r.center.y, r.size.width,
                            r.size.height, r.angle))
    return {};
  return r;
}

// A pad larger than the frame or leaving it: its ring cut by the frame's edge.
vg::media::SceneParams close_scene(uint32_t seed) {
  vg::media::SceneParams p = pad_scene(seed);
  p.diameter_px = 380.f + 60.f * float(seed % 6);
  const float r = 0.5f * p.diameter_px;
  // The centre inside the frame, the ring reaching past one or two of its edges.
  const cv::Point2f centres[4] = {{r - 60.f, 240.f}, {640.f - r + 50.f, 200.f}, {320.f, r - 70.f}, {300.f, 260.f}};
  p.center = centres[seed % 4];
  p.tilt_deg = 5.f * float(seed % 7);
  return p;
}


}  // namespace

TEST(CudaRingsGrid, TheDirectFitFromSumsIsTheDirectFit) {
  // vg::fit_ellipse_direct's answer (the same fit, scaled otherwise) on
  // closed outlines and on arcs of a half and a third of the way round,
  // which the ring finder fits for its cut rings.
  for (int k = 0; k < 8; ++k) {
    cv::Mat m = cv::Mat::zeros(480, 640, CV_8U);
    const cv::RotatedRect truth({320.f + 7.3f * float(k), 240.f - 3.1f * float(k)},
                                {60.f + 25.f * float(k), 40.f + 20.f * float(k)}, 13.f * float(k));
    cv::ellipse(m, truth, cv::Scalar(255), cv::FILLED);
    std::vector<std::vector<cv::Point>> contours;
    cv::findContours(m, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
    ASSERT_EQ(contours.size(), 1u);
    const std::vector<cv::Point>& c = contours[0];
    for (size_t part : {1u, 2u, 3u}) {
      const std::vector<cv::Point> points(c.begin(), c.begin() + long(c.size() / part));
      const cv::RotatedRect ours = vg::fit_ellipse_direct(points);
      const cv::RotatedRect sums = fit_of_sums(points, points[0].x, points[0].y);
      ASSERT_GT(ours.size.width, 0.f);
      EXPECT_LT(cv::norm(ours.center - sums.center), 1e-3) << k << " 1/" << part;
      EXPECT_NEAR(sums.size.width, ours.size.width, 1e-4f * ours.size.width) << k << " 1/" << part;
      EXPECT_NEAR(sums.size.height, ours.size.height, 1e-4f * ours.size.height) << k << " 1/" << part;
      const float d = std::fmod(std::abs(sums.angle - ours.angle), 180.f);
      if (std::abs(ours.size.width - ours.size.height) > 2.f) {
        EXPECT_LT(std::min(d, 180.f - d), 0.01f) << k << " 1/" << part;
      }
    }
  }
  // Collinear points fit no ellipse.
  std::vector<cv::Point> line;
  for (int x = 0; x < 40; ++x) line.emplace_back(x, 2 * x + 1);
  EXPECT_EQ(fit_of_sums(line, 0, 1).size.width, 0.f);
}

TEST(CudaRingsGrid, RingsCutByTheFrameAreTheEllipseFindersCutRings) {
  // A pad larger than the frame or leaving it: the ring the CPU fits from
  // its contour's runs off the frame's edge, fitted here from the outline
  // along each paper component on the edge: the same rings off the frame,
  // centre and outer radius within a pixel. Their inner radius too, but
  // where the CPU pairs the ring with a hole whose contour runs along the
  // frame's edge (it fits that hole's runs as arcs; here it is a whole hole
  // or none): at most one such in these scenes.
  const vg::EllipseFinder finder;
  int compared = 0, other_inner = 0;
  for (uint32_t seed = 1; seed <= 16; ++seed) {
    const ringtest::Binarized f = ringtest::binarized(close_scene(seed));
    const auto cpu = finder.run(f.mask), grid = grid_rings(f.mask, finder.params(), seed);
    int cpu_cut = 0, grid_cut = 0;
    for (const vg::Ellipse& g : grid) grid_cut += off_the_frame(g, f.mask.size());
    for (const vg::Ellipse& c : cpu) {
      if (!off_the_frame(c, f.mask.size())) continue;
      ++cpu_cut;
      ++compared;
      const vg::Ellipse* g = nearest(grid, c.center);
      ASSERT_TRUE(g) << "seed " << seed;
      EXPECT_LT(cv::norm(g->center - c.center), 1.0) << "seed " << seed;
      EXPECT_NEAR(g->mean_radius(), c.mean_radius(), 1.f) << "seed " << seed;
      other_inner += std::abs(g->inner_radius - c.inner_radius) > 1.f;
    }
    EXPECT_EQ(grid_cut, cpu_cut) << "seed " << seed;
  }
  EXPECT_GE(compared, 10);
  EXPECT_LE(other_inner, 1);
}

TEST(CudaRingsGrid, TheChainOnCutRingsFindsTheSamePads) { expect_the_chain_finds_the_same_pads(close_scene, 16, 12); }

TEST(CudaRingsGrid, ADrawnRingCutByTheFrameIsTheCpusRing) {
  const vg::EllipseParams p;
  cv::Mat m = cv::Mat::zeros(200, 300, CV_8U);
  cv::circle(m, {0, 100}, 60, cv::Scalar(255), 6);     // half a ring
  cv::circle(m, {280, 20}, 45, cv::Scalar(255), 5);    // a corner's quarter
  cv::circle(m, {150, 199}, 40, cv::Scalar(255), 12);  // half a thick ring
  const auto cpu = vg::EllipseFinder(p).run(m), grid = grid_rings(m, p);
  ASSERT_EQ(grid.size(), cpu.size());
  ASSERT_FALSE(cpu.empty());
  for (const vg::Ellipse& c : cpu) {
    const vg::Ellipse* g = nearest(grid, c.center);
    EXPECT_LT(cv::norm(g->center - c.center), 1.0);
    EXPECT_NEAR(g->mean_radius(), c.mean_radius(), 1.f);
    EXPECT_NEAR(g->inner_radius, c.inner_radius, 1.f);
  }
}
