// The segment finder's frame-search kernels (cuda/kernels/edge_ops.h) over
// whole frames on the CPU against vg::SegmentFinder::frame_edges: the
// gradients and the edges pixel for pixel, with and without a region of
// interest, at the frame sizes the fallback sees; then the same segments.
#include "edges_grid.h"
#include "scene/scene.h"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

namespace {

cv::Mat scene_gray(uint32_t seed, cv::Size size, bool pad) {
  vg::media::SceneParams p;
  p.frame = size;
  p.pattern = pad ? std::optional<vg::Pattern>(vg::Pattern::Cross) : std::nullopt;
  p.diameter_px = 1.2f * float(size.height);  // close range: the fallback's own case
  p.center = {0.5f * size.width, 0.5f * size.height};
  p.rotation_deg = 17.f * float(seed);
  p.noise_sigma = 3.f;
  p.distractors = 4;
  p.seed = seed;
  cv::Mat g;
  cv::cvtColor(vg::media::render_scene(p).image, g, cv::COLOR_BGR2GRAY);
  return g;
}

int differing(const cv::Mat& a, const cv::Mat& b) {
  cv::Mat d;
  cv::compare(a, b, d, cv::CMP_NE);
  return cv::countNonZero(d);
}

}  // namespace

TEST(EdgesGrid, FrameEdgesAreTheSegmentFindersPixelForPixel) {
  const vg::RegionPolygon trapezoid = vg::road_trapezoid({0.5f, 0.55f}, 0.9f, 0.6f);
  for (cv::Size size : {cv::Size(640, 480), cv::Size(1280, 720), cv::Size(200, 150)}) {
    for (uint32_t seed : {1u, 2u}) {
      for (bool roi : {false, true}) {
        const vg::SegmentFinder finder({}, roi ? trapezoid : vg::RegionPolygon{});
        const cv::Mat gray = scene_gray(seed, size, seed == 1);
        const auto cpu = finder.frame_edges(gray);
        const auto grid = vgtest::grid_frame_edges(finder, gray);
        ASSERT_EQ(grid.factor, cpu.factor);
        ASSERT_EQ(grid.edges.size(), cpu.edges.size()) << size;
        EXPECT_EQ(differing(grid.dx, cpu.dx), 0) << size << " seed " << seed;
        EXPECT_EQ(differing(grid.dy, cpu.dy), 0) << size << " seed " << seed;
        EXPECT_EQ(differing(grid.edges, cpu.edges), 0) << size << " seed " << seed << " roi " << roi;
        if (seed == 1 && !roi) {
          EXPECT_GT(cv::countNonZero(cpu.edges), 100) << size;
        }
      }
    }
  }
}

TEST(EdgesGrid, TheSameSegmentsFromEitherEdges) {
  const vg::SegmentFinder finder;
  const cv::Mat gray = scene_gray(3, {640, 480}, true);
  auto cpu = finder.frame_edges(gray);
  auto grid = vgtest::grid_frame_edges(finder, gray);
  const auto a = finder.segments_from_edges(cpu);
  const auto b = finder.segments_from_edges(grid);
  ASSERT_EQ(a.size(), b.size());
  ASSERT_GT(a.size(), 3u);
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].a, b[i].a);
    EXPECT_EQ(a[i].b, b[i].b);
  }
}

TEST(EdgesGrid, TinyFramesAndThresholdsGivenInEitherOrder) {
  // Borders reach two pixels past a frame of two (cv::borderInterpolate's
  // reflection, repeated); Canny takes its thresholds in either order.
  cv::Mat noise(97, 131, CV_8U);
  cv::randu(noise, 0, 256);
  for (cv::Size size : {cv::Size(2, 3), cv::Size(3, 2), cv::Size(4, 4), cv::Size(5, 2)}) {
    const vg::SegmentFinder finder;
    const cv::Mat gray = noise(cv::Rect({0, 0}, size)).clone();
    const auto cpu = finder.frame_edges(gray);
    const auto grid = vgtest::grid_frame_edges(finder, gray);
    EXPECT_EQ(differing(grid.dx, cpu.dx), 0) << size;
    EXPECT_EQ(differing(grid.dy, cpu.dy), 0) << size;
    EXPECT_EQ(differing(grid.edges, cpu.edges), 0) << size;
  }
  vg::SegmentParams reversed;
  reversed.canny_low = 200;
  reversed.canny_high = 80;
  const vg::SegmentFinder finder(reversed);
  const cv::Mat gray = scene_gray(4, {640, 480}, true);
  const auto cpu = finder.frame_edges(gray);
  const auto grid = vgtest::grid_frame_edges(finder, gray);
  EXPECT_GT(cv::countNonZero(cpu.edges), 50);
  EXPECT_EQ(differing(grid.edges, cpu.edges), 0);
}
