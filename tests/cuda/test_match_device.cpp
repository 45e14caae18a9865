// The pattern matcher's line rules on a GPU (cuda/cuda_match.h) against
// vg::line_rule_detections: every region's detections the same (pattern,
// intersections and score; centre within 1e-4 px; heading within 0.01
// degrees: the device's atan2f and acosf may round otherwise than glibc's),
// on rendered pads near, far, tilted and larger than the frame at 640x480
// and 1920x1080, the frame uploaded. Skips, saying so, without a device.
#include "cuda_match.h"
#include "match_plan.h"
#include "scene/scene.h"
#include "vision/landing_detector.h"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <cmath>

TEST(CudaLineRules, EveryRegionsDetectionsAreTheCpus) {
  if (const std::string missing = vg::cuda::device_missing(); !missing.empty())
    GTEST_SKIP() << "no CUDA device: skipped (" << missing << ")";
  const vg::LandingParams params;
  const vg::LandingDetector detector(params);
  const vg::SegmentFinder finder(params.segments);
  const vg::LineJoiner joiner(params.join);
  vg::cuda::CudaLineRules gpu;
  int found = 0;
  for (uint32_t seed = 1; seed <= 10; ++seed) {
    vg::media::SceneParams p;
    p.frame = seed % 2 ? cv::Size(640, 480) : cv::Size(1920, 1080);
    p.pattern = seed % 3 ? vg::Pattern::Triangles : vg::Pattern::Cross;
    p.diameter_px = seed >= 9 ? 1.4f * float(p.frame.height) : 0.15f * float(p.frame.height) * float(1 + seed % 4);
    p.center = {0.45f * p.frame.width, 0.55f * p.frame.height};
    p.rotation_deg = 31.f * float(seed);
    p.tilt_deg = 6.f * float(seed % 5);
    p.noise_sigma = 3.f;
    p.distractors = 4;
    p.seed = seed;
    cv::Mat gray;
    cv::cvtColor(vg::media::render_scene(p).image, gray, cv::COLOR_BGR2GRAY);
    vg::LandingResult r;
    detector.run(gray, r);
    std::vector<vg::Segment> both = r.segments;
    const std::vector<vg::Segment> frame = finder.in_frame(gray);
    both.insert(both.end(), frame.begin(), frame.end());
    const vg::JoinResult joined = joiner.run(both, r.ellipses, gray);
    const auto cpu = vg::line_rule_detections(params.match, joined.lines, joined.intersections, r.ellipses, gray);
    vg::cuda::MatchPack pack;
    vg::cuda::pack_match(joined.lines, joined.intersections, r.ellipses, gray.size(), params.match, pack);
    std::vector<vg::cuda_ops::MatchAnswer> answers;
    std::string error;
    ASSERT_TRUE(gpu.run(pack, gray.data, int(gray.step), nullptr, answers, error)) << error;
    std::vector<std::vector<vg::Detection>> dev;
    ASSERT_TRUE(vg::cuda::unpack_match(pack, answers.data(), dev, &error)) << error;
    ASSERT_EQ(cpu.size(), dev.size()) << "seed " << seed;
    for (size_t e = 0; e < cpu.size(); ++e) {
      ASSERT_EQ(cpu[e].size(), dev[e].size()) << "seed " << seed << " region " << e;
      for (size_t k = 0; k < cpu[e].size(); ++k) {
        EXPECT_EQ(cpu[e][k].pattern, dev[e][k].pattern) << "seed " << seed;
        EXPECT_LE(cv::norm(cpu[e][k].center - dev[e][k].center), 1e-4) << "seed " << seed;
        EXPECT_FLOAT_EQ(cpu[e][k].score, dev[e][k].score) << "seed " << seed;
        EXPECT_EQ(cpu[e][k].intersections, dev[e][k].intersections) << "seed " << seed;
        ASSERT_EQ(cpu[e][k].heading_deg.has_value(), dev[e][k].heading_deg.has_value()) << "seed " << seed;
        if (cpu[e][k].heading_deg) {
          float diff = std::abs(*cpu[e][k].heading_deg - *dev[e][k].heading_deg);
          diff = std::min(diff, 360.f - diff);
          EXPECT_LE(diff, 0.01f) << "seed " << seed;
        }
        ++found;
      }
    }
  }
  EXPECT_GE(found, 8);
}

TEST(CudaLineRules, WithoutADeviceRunSaysSoAndNamesTheCpuElement) {
  if (vg::cuda::device_missing().empty()) GTEST_SKIP() << "a CUDA device answers: the no-device message is not reachable";
  vg::cuda::CudaLineRules gpu;
  const cv::Mat gray(48, 64, CV_8U, cv::Scalar(100));
  vg::cuda::MatchPack pack;
  vg::cuda::pack_match({}, {}, {}, gray.size(), {}, pack);
  std::vector<vg::cuda_ops::MatchAnswer> answers;
  std::string error;
  EXPECT_FALSE(gpu.run(pack, gray.data, 64, nullptr, answers, error));
  EXPECT_NE(error.find("no CUDA device"), std::string::npos) << error;
  EXPECT_NE(error.find("vgpatternmatcher"), std::string::npos) << error;
}
