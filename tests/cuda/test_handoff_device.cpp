// The lines left on a GPU from the joiner to the matcher (issue 4):
// cuda_join.h's launch, its answer read where it lies by cuda_match.h's
// run_joined, against the rules on the same lines the host's way (collected,
// into the meta, read back: handoff_host.h) on the same device: the same
// detections, to the bit. The matcher's one wait lands the joiner's copy
// back too (collecting it then waits for nothing), and frames in flight at
// once each keep their own answer. Skips, saying so, without a device.
#include "cuda_join.h"
#include "cuda_match.h"
#include "handoff_host.h"
#include "scene/scene.h"
#include "vision/landing_detector.h"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <memory>
#include <vector>

namespace {

struct Frame {
  cv::Mat gray;
  vg::LandingResult r;
  std::vector<vg::Segment> frame_segments;
};

Frame make_frame(uint32_t seed) {
  vg::media::SceneParams p;
  p.frame = seed % 2 ? cv::Size(640, 480) : cv::Size(1920, 1080);
  p.pattern = seed % 3 ? vg::Pattern::Triangles : vg::Pattern::Cross;
  p.diameter_px = seed >= 7 ? 1.4f * float(p.frame.height) : 0.15f * float(p.frame.height) * float(1 + seed % 4);
  p.center = {0.45f * p.frame.width, 0.55f * p.frame.height};
  p.rotation_deg = 31.f * float(seed);
  p.noise_sigma = 3.f;
  p.distractors = 4;
  p.seed = seed;
  Frame f;
  cv::cvtColor(vg::media::render_scene(p).image, f.gray, cv::COLOR_BGR2GRAY);
  const vg::LandingParams params;
  vg::LandingDetector(params).run(f.gray, f.r);
  f.frame_segments = vg::SegmentFinder(params.segments).in_frame(f.gray);
  return f;
}

void expect_same(const std::vector<std::vector<vg::Detection>>& a, const std::vector<std::vector<vg::Detection>>& b,
                 const std::string& where) {
  ASSERT_EQ(a.size(), b.size()) << where;
  for (size_t r = 0; r < a.size(); ++r) {
    ASSERT_EQ(a[r].size(), b[r].size()) << where << " region " << r;
    for (size_t k = 0; k < a[r].size(); ++k) {
      EXPECT_EQ(a[r][k].center, b[r][k].center) << where;
      EXPECT_EQ(a[r][k].heading_deg, b[r][k].heading_deg) << where;
      EXPECT_EQ(a[r][k].score, b[r][k].score) << where;
      EXPECT_EQ(a[r][k].intersections, b[r][k].intersections) << where;
    }
  }
}

}  // namespace

TEST(CudaHandoff, TheRulesOnTheJoinersLinesWhereTheyLieAreTheRulesOnTheMetasLines) {
  if (const std::string missing = vg::cuda::device_missing(); !missing.empty())
    GTEST_SKIP() << "no CUDA device: skipped (" << missing << ")";
  gst_init(nullptr, nullptr);
  const vg::LandingParams params;
  vg::cuda::CudaLineJoiner joiner;
  vg::cuda::CudaLineRules rules;
  int found = 0;
  for (uint32_t seed = 1; seed <= 8; ++seed) {
    const Frame f = make_frame(seed);
    const std::vector<vg::Segment>* searches[] = {&f.r.segments, &f.frame_segments};
    for (const std::vector<vg::Segment>* segments : searches) {
      if (segments->empty()) continue;
      const std::string where = "seed " + std::to_string(seed) + (segments == searches[1] ? " (frame)" : " (rings)");
      vg::cuda::JoinPack pack;
      std::string why, error;
      ASSERT_TRUE(vg::cuda::pack_join(*segments, f.r.ellipses, f.gray.size(), params.join, true, pack, why)) << why;
      const std::shared_ptr<vg::cuda::CudaJoinedFrame> joined =
          joiner.launch(pack, f.gray.data, int(f.gray.step), nullptr, error);
      ASSERT_TRUE(joined) << error;
      // Where they lie: the regions from the ellipses, the lines the joiner's.
      vg::cuda::MatchPack regions;
      vg::cuda::pack_match({}, {}, f.r.ellipses, f.gray.size(), params.match, regions);
      std::vector<vg::cuda_ops::MatchAnswer> on_device;
      ASSERT_TRUE(rules.run_joined(regions, joined->on_device(), f.gray.data, int(f.gray.step), nullptr, on_device,
                                   error)) << error;
      // The joiner's copy back landed with the matcher's wait.
      const unsigned long long before = vg::cuda::host_waits();
      vg::cuda::JoinBack back;
      ASSERT_TRUE(joined->collect(back, error)) << error;
      if (back.header.crossings <= 512) {
        EXPECT_EQ(vg::cuda::host_waits(), before) << where << ": collecting the lines waited";
      }
      // The host's way, on the same device.
      vg::cuda::MatchPack expected;
      ASSERT_TRUE(vg::cuda::host_way(pack, back, f.r.ellipses, f.gray.size(), params.match, expected)) << where;
      std::vector<vg::cuda_ops::MatchAnswer> on_host;
      ASSERT_TRUE(rules.run(expected, f.gray.data, int(f.gray.step), nullptr, on_host, error)) << error;
      std::vector<std::vector<vg::Detection>> a, b;
      ASSERT_TRUE(vg::cuda::unpack_match(regions, on_device.data(), a, &why, int(expected.crossings.size()))) << why;
      ASSERT_TRUE(vg::cuda::unpack_match(expected, on_host.data(), b, &why)) << why;
      expect_same(b, a, where);
      for (const auto& region : a) found += int(region.size());
    }
  }
  EXPECT_GE(found, 6);
}

TEST(CudaHandoff, FramesInFlightAtOnceKeepTheirOwnLines) {
  if (const std::string missing = vg::cuda::device_missing(); !missing.empty())
    GTEST_SKIP() << "no CUDA device: skipped (" << missing << ")";
  const vg::LandingParams params;
  vg::cuda::CudaLineJoiner joiner;
  std::vector<Frame> frames;
  std::vector<vg::cuda::JoinPack> packs(4);
  std::vector<std::shared_ptr<vg::cuda::CudaJoinedFrame>> flights;
  std::string why, error;
  for (uint32_t seed = 1; seed <= 4; ++seed) frames.push_back(make_frame(seed));
  // All four queued before any is collected (a queue between the joiner and the matcher).
  for (size_t i = 0; i < frames.size(); ++i) {
    ASSERT_TRUE(vg::cuda::pack_join(frames[i].r.segments, frames[i].r.ellipses, frames[i].gray.size(), params.join,
                                    true, packs[i], why)) << why;
    flights.push_back(joiner.launch(packs[i], frames[i].gray.data, int(frames[i].gray.step), nullptr, error));
    ASSERT_TRUE(flights.back()) << error;
  }
  int lines = 0;
  for (size_t i = frames.size(); i-- > 0;) {
    vg::cuda::JoinBack back;
    ASSERT_TRUE(flights[i]->collect(back, error)) << error;
    vg::JoinResult gpu;
    ASSERT_TRUE(vg::cuda::unpack_join(packs[i], back, gpu, &why)) << why;
    // The joiner's own answer for this frame alone.
    vg::cuda::JoinBack alone;
    ASSERT_TRUE(joiner.run(packs[i], frames[i].gray.data, int(frames[i].gray.step), nullptr, alone, error)) << error;
    vg::JoinResult expected;
    ASSERT_TRUE(vg::cuda::unpack_join(packs[i], alone, expected, &why)) << why;
    ASSERT_EQ(gpu.lines.size(), expected.lines.size()) << "frame " << i;
    for (size_t k = 0; k < gpu.lines.size(); ++k) {
      EXPECT_EQ(gpu.lines[k].point, expected.lines[k].point) << "frame " << i;
      EXPECT_EQ(gpu.lines[k].segments, expected.lines[k].segments) << "frame " << i;
    }
    EXPECT_EQ(gpu.intersections.size(), expected.intersections.size()) << "frame " << i;
    lines += int(gpu.lines.size());
  }
  EXPECT_GT(lines, 10);
}
