// The pattern matcher's line rules as the device runs them
// (cuda/kernels/match_ops.h, one thread a region) over the whole grid on
// the CPU, against vg::line_rule_detections (pattern_matcher.cpp's
// RegionMatcher): every region's detections the same to the bit (pattern,
// centre, heading, score, intersections), on rendered pads near, far,
// tilted, cut by the frame's edge and larger than it, both patterns, with
// distractors, from the rings' and the whole frame's lines; and the whole
// matcher fed them finds exactly its own detections.
#include "join_grid.h"
#include "match_grid.h"
#include "scene/scene.h"
#include "vision/landing_detector.h"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <random>
#include <string>
#include <vector>

namespace {

vg::media::SceneParams match_scene(uint32_t seed) {
  vg::media::SceneParams p;
  p.pattern = seed % 2 ? vg::Pattern::Triangles : vg::Pattern::Cross;
  p.diameter_px = seed >= 13 ? 500.f + 90.f * float(seed % 4) : 24.f + 26.f * float(seed);
  p.center = {300.4f + 9.f * float(seed % 5), 230.6f - 7.f * float(seed % 3)};
  if (seed == 12) p.center = {600.f, 240.f};  // a ring the frame's edge cuts
  p.rotation_deg = 37.f * float(seed);
  p.tilt_deg = 7.f * float(seed % 7);
  p.tilt_axis_deg = 25.f + 10.f * float(seed);
  p.noise_sigma = 3.f;
  p.blur_sigma = 0.3f * float(seed % 3);
  p.distractors = 4;
  p.seed = seed;
  return p;
}

void expect_same(const std::vector<vg::Detection>& cpu, const std::vector<vg::Detection>& grid, const std::string& where) {
  ASSERT_EQ(cpu.size(), grid.size()) << where;
  for (size_t k = 0; k < cpu.size(); ++k) {
    EXPECT_EQ(cpu[k].pattern, grid[k].pattern) << where;
    EXPECT_EQ(cpu[k].center, grid[k].center) << where;
    EXPECT_EQ(cpu[k].heading_deg, grid[k].heading_deg) << where;
    EXPECT_EQ(cpu[k].score, grid[k].score) << where;
    EXPECT_EQ(cpu[k].region, grid[k].region) << where;
    EXPECT_EQ(cpu[k].intersections, grid[k].intersections) << where;
  }
}

}  // namespace

TEST(CudaMatchGrid, EveryRegionsLineRulesAreTheCpus) {
  const vg::LandingParams params;
  const vg::LandingDetector detector(params);
  const vg::SegmentFinder finder(params.segments);
  const vg::LineJoiner joiner(params.join);
  const vg::PatternMatcher matcher(params.match);
  std::mt19937 rng(11);
  int crosses = 0, triangles = 0, frame_found = 0, regions = 0;
  for (uint32_t seed = 1; seed <= 16; ++seed) {
    cv::Mat gray;
    cv::cvtColor(vg::media::render_scene(match_scene(seed)).image, gray, cv::COLOR_BGR2GRAY);
    vg::LandingResult r;
    detector.run(gray, r);
    const std::vector<vg::Segment> frame = finder.in_frame(gray);
    std::vector<vg::Segment> both = r.segments;
    both.insert(both.end(), frame.begin(), frame.end());
    const vg::JoinResult joined = joiner.run(both, r.ellipses, gray);
    const std::string where = "seed " + std::to_string(seed);
    const auto cpu = vg::line_rule_detections(params.match, joined.lines, joined.intersections, r.ellipses, gray);
    vg::cuda::MatchPack pack;
    vg::cuda::pack_match(joined.lines, joined.intersections, r.ellipses, gray.size(), params.match, pack);
    const auto grid = vg::cuda::match_on_grid(pack, gray, rng);
    ASSERT_EQ(cpu.size(), grid.size()) << where;
    for (size_t e = 0; e < cpu.size(); ++e) {
      expect_same(cpu[e], grid[e], where + " region " + std::to_string(e));
      for (const vg::Detection& d : cpu[e]) (d.pattern == vg::Pattern::Cross ? crosses : triangles) += 1;
      if (e + 1 == cpu.size()) frame_found += int(cpu[e].size());
    }
    regions += int(cpu.size());
    const auto own = matcher.run(joined.lines, joined.intersections, r.ellipses, gray);
    const auto fed = matcher.run(joined.lines, joined.intersections, r.ellipses, gray, {}, {}, [&] { return grid; });
    expect_same(own, fed, where + " (the whole matcher)");
  }
  EXPECT_GT(regions, 30);
  EXPECT_GE(crosses, 6);
  EXPECT_GE(triangles, 6);
  EXPECT_GE(frame_found, 2) << "close-range pads found from the whole frame's lines";
}

TEST(CudaMatchGrid, NoLinesFindNothing) {
  const cv::Mat gray(48, 64, CV_8U, cv::Scalar(200));
  vg::Ellipse ring;
  ring.center = {32.f, 24.f};
  ring.axes = {30.f, 30.f};
  vg::cuda::MatchPack pack;
  vg::cuda::pack_match({}, {}, {ring}, gray.size(), {}, pack);
  std::mt19937 rng(1);
  const auto grid = vg::cuda::match_on_grid(pack, gray, rng);
  ASSERT_EQ(grid.size(), 2u);
  EXPECT_TRUE(grid[0].empty());
  EXPECT_TRUE(grid[1].empty());
}

TEST(CudaMatchGrid, AnAnswerThatDoesNotHoldTogetherIsRefused) {
  const cv::Mat gray(48, 64, CV_8U, cv::Scalar(200));
  vg::cuda::MatchPack pack;
  vg::cuda::pack_match({}, {{{20.f, 20.f}, 0, 1, vg::kFrameRegion, 90.f}}, {}, gray.size(), {}, pack);
  vg::cuda_ops::MatchAnswer answer{};
  answer.count = 1;
  answer.found[0] = {1, 20.f, 20.f, 0.8f, 1, 90.f, {0, 0, 0, 0}, 1};
  std::vector<std::vector<vg::Detection>> out;
  std::string why;
  ASSERT_TRUE(vg::cuda::unpack_match(pack, &answer, out, &why)) << why;
  ASSERT_EQ(out.size(), 1u);
  ASSERT_EQ(out[0].size(), 1u);
  EXPECT_EQ(out[0][0].pattern, vg::Pattern::Triangles);
  EXPECT_EQ(*out[0][0].heading_deg, 90.f);
  answer.found[0].ix[0] = 5;  // no such intersection
  EXPECT_FALSE(vg::cuda::unpack_match(pack, &answer, out, &why));
  EXPECT_NE(why.find("intersection"), std::string::npos) << why;
  EXPECT_TRUE(out.empty());
  answer.found[0].ix[0] = 0;
  answer.found[0].x = std::nanf("");
  EXPECT_FALSE(vg::cuda::unpack_match(pack, &answer, out, &why));
  answer.found[0].x = 20.f;
  answer.count = 3;
  EXPECT_FALSE(vg::cuda::unpack_match(pack, &answer, out, &why));
}
