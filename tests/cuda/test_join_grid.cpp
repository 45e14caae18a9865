// The whole line joiner's kernels (cuda/kernels/line_ops.h: order,
// grouping, merges, the refinement's profiles of join_ops.h, numbering,
// intersections) over their whole grids on the CPU, the threads of each
// kernel in a shuffled order, against vg::LineJoiner: the same lines, to the
// bit, with the same segments, and the same intersections, on rendered pads
// near and far, tilted, with distractors, and on whole-frame searches; and
// the pattern matcher finds the same pads from them.
#include "join_grid.h"
#include "kernels/join_ops.h"
#include "line_plan.h"
#include "scene/scene.h"
#include "vision/landing_detector.h"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <random>
#include <vector>

namespace ops = vg::cuda_ops;

TEST(CudaJoinGrid, ProfilesOffTheImageFindNothing) {
  const cv::Mat gray(40, 40, CV_8U, cv::Scalar(200));
  const ops::EdgeLine line{1.f, 20.f, 0.f, 1.f, -1.f, 0.f, 6};  // a profile reaching 3.5 px left of x = 1
  EXPECT_EQ(ops::edge_peak_at(gray.data, 40, 40, 40, line, 0.f).found, 0);
  const ops::EdgeLine inside{20.f, 20.f, 0.f, 1.f, -1.f, 0.f, 6};  // plain paper: no step
  EXPECT_EQ(ops::edge_peak_at(gray.data, 40, 40, 40, inside, 0.f).found, 0);
}

namespace {


void expect_same_join(const vg::JoinResult& cpu, const vg::JoinResult& grid, const std::string& where) {
  ASSERT_EQ(cpu.lines.size(), grid.lines.size()) << where;
  for (size_t i = 0; i < cpu.lines.size(); ++i) {
    EXPECT_EQ(cpu.lines[i].point, grid.lines[i].point) << where << " line " << i;
    EXPECT_EQ(cpu.lines[i].dir, grid.lines[i].dir) << where << " line " << i;
    EXPECT_EQ(cpu.lines[i].t0, grid.lines[i].t0) << where << " line " << i;
    EXPECT_EQ(cpu.lines[i].t1, grid.lines[i].t1) << where << " line " << i;
    EXPECT_EQ(cpu.lines[i].region, grid.lines[i].region) << where << " line " << i;
    EXPECT_EQ(cpu.lines[i].segments, grid.lines[i].segments) << where << " line " << i;
  }
  ASSERT_EQ(cpu.intersections.size(), grid.intersections.size()) << where;
  for (size_t i = 0; i < cpu.intersections.size(); ++i) {
    const vg::Intersection &a = cpu.intersections[i], &b = grid.intersections[i];
    EXPECT_EQ(a.point, b.point) << where << " intersection " << i;
    EXPECT_EQ(a.line_a, b.line_a) << where << " intersection " << i;
    EXPECT_EQ(a.line_b, b.line_b) << where << " intersection " << i;
    EXPECT_EQ(a.region, b.region) << where << " intersection " << i;
    EXPECT_EQ(a.angle_deg, b.angle_deg) << where << " intersection " << i;
  }
}

}  // namespace

TEST(CudaJoinGrid, TheWholeJoinerOnTheGridIsTheCpus) {
  const vg::LandingParams params;
  const vg::LandingDetector detector(params);
  const vg::SegmentFinder finder(params.segments);
  const vg::PatternMatcher matcher(params.match);
  std::mt19937 rng(7);
  int lines = 0, crossings = 0, merged = 0, pads = 0, frame_searches = 0;
  for (uint32_t seed = 1; seed <= 12; ++seed) {
    cv::Mat gray;
    cv::cvtColor(vg::media::render_scene(vg::cuda::join_scene(seed)).image, gray, cv::COLOR_BGR2GRAY);
    vg::LandingResult r;
    detector.run(gray, r);
    // The rings' segments, and the whole frame's (the close-range search).
    const std::vector<vg::Segment> frame = finder.in_frame(gray);
    frame_searches += frame.empty() ? 0 : 1;
    const std::vector<vg::Segment>* searches[] = {&r.segments, &frame};
    for (const std::vector<vg::Segment>* segments : searches) {
      const std::string where = "seed " + std::to_string(seed) + (segments == &frame ? " (frame)" : " (rings)");
      for (bool refine : {true, false}) {
        vg::JoinParams jp = params.join;
        jp.refine = refine;
        const vg::JoinResult cpu = vg::LineJoiner(jp).run(*segments, r.ellipses, gray);
        vg::cuda::JoinPack pack;
        std::string why;
        ASSERT_TRUE(vg::cuda::pack_join(*segments, r.ellipses, gray.size(), jp, refine, pack, why)) << why;
        vg::JoinResult grid;
        ASSERT_TRUE(vg::cuda::join_on_grid(pack, gray, rng, grid)) << where;
        expect_same_join(cpu, grid, where + (refine ? "" : " unrefined"));
        if (!refine) continue;
        lines += int(cpu.lines.size());
        crossings += int(cpu.intersections.size());
        for (const vg::JoinedLine& l : cpu.lines) merged += l.segments.size() > 1 ? 1 : 0;
        const auto own = matcher.run(cpu.lines, cpu.intersections, r.ellipses, gray);
        const auto fed = matcher.run(grid.lines, grid.intersections, r.ellipses, gray);
        ASSERT_EQ(own.size(), fed.size()) << where;
        for (size_t k = 0; k < own.size(); ++k) EXPECT_EQ(own[k].center, fed[k].center) << where;
        if (segments == &r.segments) pads += int(own.size());
      }
    }
  }
  EXPECT_GT(lines, 100);
  EXPECT_GT(crossings, 200);
  EXPECT_GT(merged, 20) << "lines of several segments, the grouping's and merges' work";
  EXPECT_GE(frame_searches, 3);
  EXPECT_GE(pads, 10);
}

TEST(CudaJoinGrid, TheDeviceRefusesWhatItCannotJoin) {
  std::vector<vg::Segment> segments(2);
  segments[0] = {{0.f, 0.f}, {10.f, 0.f}, 3};  // region 3 of two ellipses
  const std::vector<vg::Ellipse> ellipses(2);
  vg::cuda::JoinPack pack;
  std::string why;
  EXPECT_FALSE(vg::cuda::pack_join(segments, ellipses, {64, 48}, {}, true, pack, why));
  EXPECT_NE(why.find("region 3"), std::string::npos) << why;
  segments.assign(size_t(vg::cuda_ops::kMaxJoinSegments) + 1, vg::Segment{{0.f, 0.f}, {10.f, 0.f}, vg::kFrameRegion});
  EXPECT_FALSE(vg::cuda::pack_join(segments, ellipses, {64, 48}, {}, true, pack, why));
  EXPECT_NE(why.find("more than the device joins"), std::string::npos) << why;
}

TEST(CudaJoinGrid, AnEmptyFrameJoinsToNothing) {
  const cv::Mat gray(48, 64, CV_8U, cv::Scalar(200));
  vg::cuda::JoinPack pack;
  std::string why;
  ASSERT_TRUE(vg::cuda::pack_join({}, {}, gray.size(), {}, true, pack, why)) << why;
  std::mt19937 rng(1);
  vg::JoinResult grid;
  grid.lines.resize(3);  // cleared by the join
  ASSERT_TRUE(vg::cuda::join_on_grid(pack, gray, rng, grid));
  EXPECT_TRUE(grid.lines.empty());
  EXPECT_TRUE(grid.intersections.empty());
}

TEST(CudaJoinGrid, AnAnswerThatDoesNotHoldTogetherIsRefused) {
  // Two segments on one line, as the device would give them back...
  const std::vector<vg::Segment> segments{{{0.f, 10.f}, {20.f, 10.f}, vg::kFrameRegion},
                                          {{24.f, 10.f}, {40.f, 10.f}, vg::kFrameRegion}};
  vg::cuda::JoinPack pack;
  std::string why;
  ASSERT_TRUE(vg::cuda::pack_join(segments, {}, {64, 48}, {}, false, pack, why)) << why;
  std::mt19937 rng(3);
  vg::JoinResult good;
  ASSERT_TRUE(vg::cuda::join_on_grid(pack, cv::Mat(), rng, good));
  ASSERT_EQ(good.lines.size(), 1u);
  EXPECT_EQ(good.lines[0].segments, (std::vector<int>{0, 1}));
  vg::cuda_ops::JoinLine line{0.f, 10.f, 1.f, 0.f, 0.f, 40.f, pack.frame_slot, 0, 1, 1, 0, -1, 0};
  vg::JoinResult out;
  // ...with a segment list that loops,
  int looped[2] = {1, 0};
  EXPECT_FALSE(vg::cuda::unpack_join(pack, {{1, 0, 0, 0}, looped, &line, nullptr}, out, &why));
  EXPECT_NE(why.find("does not hold together"), std::string::npos) << why;
  // ...one that runs off the segments,
  int off[2] = {7, -1};
  EXPECT_FALSE(vg::cuda::unpack_join(pack, {{1, 0, 0, 0}, off, &line, nullptr}, out, &why));
  // ...more lines than segments, or a line past its samples: refused, with the reason.
  int fine[2] = {1, -1};
  EXPECT_TRUE(vg::cuda::unpack_join(pack, {{1, 0, 0, 0}, fine, &line, nullptr}, out, &why));
  EXPECT_FALSE(vg::cuda::unpack_join(pack, {{3, 0, 0, 0}, fine, &line, nullptr}, out, &why));
  EXPECT_FALSE(vg::cuda::unpack_join(pack, {{1, 0, 1, 0}, fine, &line, nullptr}, out, &why));
  EXPECT_NE(why.find("edge samples"), std::string::npos) << why;
  EXPECT_TRUE(out.lines.empty());
}
