#include "cuda_join.h"
#include "line_plan.h"
#include "scene/scene.h"
#include "vision/landing_detector.h"

#include <cuda_runtime.h>
#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <cmath>

// The whole joiner on a GPU (cuda/cuda_join.h) against vg::LineJoiner: the
// same lines with the same segments (points within 0.02 px, directions within
// 0.02 degrees: the device's sin, cos and atan2 may differ from the CPU's in
// the last bit), the same intersections within 0.05 px, on ring and
// whole-frame searches at 640x480 and 1920x1080, the frame uploaded and on
// the device already.
TEST(CudaLineJoiner, SameLinesAndIntersectionsAsLineJoiner) {
  if (const std::string missing = vg::cuda::device_missing(); !missing.empty())
    GTEST_SKIP() << "no CUDA device: skipped (" << missing << ")";
  const vg::LandingParams params;
  const vg::LandingDetector detector(params);
  const vg::LineJoiner joiner(params.join);
  const vg::SegmentFinder finder(params.segments);
  vg::cuda::CudaLineJoiner gpu;
  int lines = 0, crossings = 0;
  for (uint32_t seed = 1; seed <= 8; ++seed) {
    vg::media::SceneParams p;
    p.frame = seed % 2 ? cv::Size(640, 480) : cv::Size(1920, 1080);
    p.pattern = seed % 3 ? vg::Pattern::Triangles : vg::Pattern::Cross;
    p.diameter_px = seed == 8 ? 1.6f * float(p.frame.height) : 0.2f * float(p.frame.height) * float(1 + seed % 4);
    p.center = {0.45f * p.frame.width, 0.55f * p.frame.height};
    p.rotation_deg = 29.f * float(seed);
    p.noise_sigma = 3.f;
    p.distractors = 4;
    p.seed = seed;
    cv::Mat gray;
    cv::cvtColor(vg::media::render_scene(p).image, gray, cv::COLOR_BGR2GRAY);
    vg::LandingResult r;
    detector.run(gray, r);
    const std::vector<vg::Segment> frame = finder.in_frame(gray);
    const std::vector<vg::Segment>* searches[] = {&r.segments, &frame};
    for (const std::vector<vg::Segment>* segments : searches) {
      const std::string where = "seed " + std::to_string(seed) + (segments == &frame ? " (frame)" : " (rings)");
      const vg::JoinResult cpu = joiner.run(*segments, r.ellipses, gray);
      vg::cuda::JoinPack pack;
      std::string why, error;
      ASSERT_TRUE(vg::cuda::pack_join(*segments, r.ellipses, gray.size(), params.join, true, pack, why)) << why;
      vg::cuda::JoinBack back;
      if (seed % 4 == 0) {  // the frame on the device already, as vgcudabinarize leaves it
        void* device_gray = nullptr;
        ASSERT_EQ(cudaMalloc(&device_gray, size_t(gray.cols) * size_t(gray.rows)), cudaSuccess);
        ASSERT_EQ(cudaMemcpy2D(device_gray, size_t(gray.cols), gray.data, gray.step, size_t(gray.cols),
                               size_t(gray.rows), cudaMemcpyHostToDevice), cudaSuccess);
        const bool ran = gpu.run(pack, nullptr, 0, static_cast<const uint8_t*>(device_gray), back, error);
        cudaFree(device_gray);
        ASSERT_TRUE(ran) << error;
      } else {
        ASSERT_TRUE(gpu.run(pack, gray.data, int(gray.step), nullptr, back, error)) << error;
      }
      vg::JoinResult dev;
      ASSERT_TRUE(vg::cuda::unpack_join(pack, back, dev, &why)) << where << ": " << why;
      ASSERT_EQ(cpu.lines.size(), dev.lines.size()) << where;
      for (size_t i = 0; i < cpu.lines.size(); ++i) {
        const cv::Point2f d = dev.lines[i].point - cpu.lines[i].point;
        EXPECT_LE(std::abs(d.x * cpu.lines[i].dir.y - d.y * cpu.lines[i].dir.x), 0.02f) << where;
        const float cross = cpu.lines[i].dir.x * dev.lines[i].dir.y - cpu.lines[i].dir.y * dev.lines[i].dir.x;
        EXPECT_LE(std::abs(std::asin(std::min(1.f, std::abs(cross)))) * 180.f / float(CV_PI), 0.02f) << where;
        EXPECT_EQ(cpu.lines[i].segments, dev.lines[i].segments) << where;
      }
      ASSERT_EQ(cpu.intersections.size(), dev.intersections.size()) << where;
      for (size_t i = 0; i < cpu.intersections.size(); ++i) {
        EXPECT_LE(cv::norm(cpu.intersections[i].point - dev.intersections[i].point), 0.05) << where;
        EXPECT_EQ(cpu.intersections[i].line_a, dev.intersections[i].line_a) << where;
        EXPECT_EQ(cpu.intersections[i].line_b, dev.intersections[i].line_b) << where;
      }
      lines += int(cpu.lines.size());
      crossings += int(cpu.intersections.size());
    }
  }
  EXPECT_GT(lines, 60);
  EXPECT_GT(crossings, 100);
}

TEST(CudaLineJoiner, WithoutADeviceRunSaysSoAndNamesTheCpuElement) {
  if (vg::cuda::device_missing().empty()) GTEST_SKIP() << "a CUDA device answers: the no-device message is not reachable";
  vg::cuda::CudaLineJoiner gpu;
  const cv::Mat gray(48, 64, CV_8U, cv::Scalar(100));
  vg::cuda::JoinPack pack;
  std::string why, error;
  ASSERT_TRUE(vg::cuda::pack_join({vg::Segment{{4.f, 4.f}, {40.f, 4.f}, vg::kFrameRegion}}, {}, gray.size(), {}, true,
                                  pack, why));
  vg::cuda::JoinBack back;
  EXPECT_FALSE(gpu.run(pack, gray.data, 64, nullptr, back, error));
  EXPECT_NE(error.find("no CUDA device"), std::string::npos) << error;
  EXPECT_NE(error.find("vglinejoiner"), std::string::npos) << error;
}
