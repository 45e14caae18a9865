// The ring finder without findContours on a GPU (vg::cuda::CudaRings, paired
// by ring_plan.h) against vg::EllipseFinder's contours: the pad's ring (centre
// within 0.5 px, radii within 1 px) and the same detections down the chain
// (centre within 0.25 px), at 640x480 and 1920x1080, and the rings cut by
// the frame's edge from their arcs (centre and outer radius within 1 px).
// Skips, saying so, without a device.
#include "cuda_rings.h"
#include "ring_chain.h"
#include "ring_plan.h"
#include "scene/scene.h"
#include "vision/landing_detector.h"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

namespace {

std::vector<vg::Ellipse> gpu_rings(vg::cuda::CudaRings& gpu, const cv::Mat& mask, const vg::EllipseParams& p,
                                   std::string& error, bool& ok) {
  std::vector<vg::cuda_ops::RingCandidate> accepted;
  std::vector<vg::cuda_ops::ArcGroup> arcs;
  ok = gpu.run(mask.data, int(mask.step), mask.cols, mask.rows,
               vg::cuda::ring_candidate_params(p, mask.cols, mask.rows), p.boundary_tolerance, accepted, error,
               nullptr, &arcs, vg::cuda::arc_params(p));
  return vg::cuda::rings_from_candidates(
      accepted, p, vg::cuda::cut_rings_from_arcs(arcs, p, vg::EllipseFinder(p).max_radius_for(mask.size())));
}

bool off_the_frame(const vg::Ellipse& e, cv::Size frame) {
  const float r = 0.5f * std::max(e.axes.width, e.axes.height);
  return e.center.x - r < 0.f || e.center.y - r < 0.f || e.center.x + r > float(frame.width) ||
         e.center.y + r > float(frame.height);
}

}  // namespace

TEST(CudaRings, APadsRingAndDetectionsAreTheCpus) {
  if (const std::string missing = vg::cuda::device_missing(); !missing.empty())
    GTEST_SKIP() << "no CUDA device: skipped (" << missing << ")";
  const vg::EllipseFinder finder;
  vg::cuda::CudaRings gpu;
  int found = 0;
  for (uint32_t seed = 1; seed <= 8; ++seed) {
    vg::media::SceneParams p;
    p.frame = seed % 2 ? cv::Size(640, 480) : cv::Size(1920, 1080);
    p.pattern = seed % 3 ? vg::Pattern::Cross : vg::Pattern::Triangles;
    p.diameter_px = (0.15f + 0.05f * float(seed % 4)) * float(p.frame.height);
    p.center = {0.45f * float(p.frame.width), 0.55f * float(p.frame.height)};
    p.rotation_deg = 33.f * float(seed);
    p.tilt_deg = 5.f * float(seed);
    p.noise_sigma = 3.f;
    p.distractors = 4;
    p.background = vg::media::Background(seed % 4);
    p.seed = seed;
    const ringtest::Binarized f = ringtest::binarized(p);
    const vg::media::Scene& scene = f.scene;
    std::string error;
    bool ok = false;
    const auto rings = gpu_rings(gpu, f.mask, finder.params(), error, ok);
    ASSERT_TRUE(ok) << error;
    const auto cpu_rings = finder.run(f.mask);
    for (const vg::Ellipse& c : cpu_rings) {
      if (cv::norm(c.center - scene.truth.center) > 0.2 * scene.truth.radius_px) continue;
      const auto g = std::min_element(rings.begin(), rings.end(), [&](const vg::Ellipse& a, const vg::Ellipse& e) {
        return cv::norm(a.center - c.center) < cv::norm(e.center - c.center);
      });
      ASSERT_NE(g, rings.end()) << "seed " << seed;
      EXPECT_LT(cv::norm(g->center - c.center), 0.5) << "seed " << seed;
      EXPECT_NEAR(g->mean_radius(), c.mean_radius(), 1.f) << "seed " << seed;
    }
    const auto cpu = ringtest::detections_on(f.gray, cpu_rings), mine = ringtest::detections_on(f.gray, rings);
    ASSERT_EQ(mine.size(), cpu.size()) << "seed " << seed;
    for (size_t i = 0; i < cpu.size(); ++i) EXPECT_LT(cv::norm(mine[i].center - cpu[i].center), 0.25) << "seed " << seed;
    found += !cpu.empty();
  }
  EXPECT_GE(found, 7);
}

TEST(CudaRings, RingsCutByTheFrameAndTheirDetectionsAreTheCpus) {
  if (const std::string missing = vg::cuda::device_missing(); !missing.empty())
    GTEST_SKIP() << "no CUDA device: skipped (" << missing << ")";
  const vg::EllipseFinder finder;
  vg::cuda::CudaRings gpu;
  int compared = 0, found = 0;
  for (uint32_t seed = 1; seed <= 8; ++seed) {
    vg::media::SceneParams p;
    p.frame = seed % 2 ? cv::Size(640, 480) : cv::Size(1920, 1080);
    const float k = float(p.frame.height) / 480.f;
    p.pattern = seed % 3 ? vg::Pattern::Cross : vg::Pattern::Triangles;
    p.diameter_px = k * (380.f + 60.f * float(seed % 6));
    const float r = 0.5f * p.diameter_px;
    const cv::Point2f centres[4] = {{r - 60.f * k, 0.5f * float(p.frame.height)},
                                    {float(p.frame.width) - r + 50.f * k, 0.42f * float(p.frame.height)},
                                    {0.5f * float(p.frame.width), r - 70.f * k},
                                    {0.47f * float(p.frame.width), 0.54f * float(p.frame.height)}};
    p.center = centres[seed % 4];
    p.rotation_deg = 41.f * float(seed);
    p.tilt_deg = 5.f * float(seed % 7);
    p.noise_sigma = 3.f;
    p.background = vg::media::Background(seed % 4);
    p.seed = seed;
    const ringtest::Binarized f = ringtest::binarized(p);
    std::string error;
    bool ok = false;
    const auto rings = gpu_rings(gpu, f.mask, finder.params(), error, ok);
    ASSERT_TRUE(ok) << error;
    const auto cpu_rings = finder.run(f.mask);
    for (const vg::Ellipse& c : cpu_rings) {
      if (!off_the_frame(c, f.mask.size())) continue;
      ++compared;
      const auto g = std::min_element(rings.begin(), rings.end(), [&](const vg::Ellipse& a, const vg::Ellipse& e) {
        return cv::norm(a.center - c.center) < cv::norm(e.center - c.center);
      });
      ASSERT_NE(g, rings.end()) << "seed " << seed;
      EXPECT_LT(cv::norm(g->center - c.center), 1.0) << "seed " << seed;
      EXPECT_NEAR(g->mean_radius(), c.mean_radius(), 1.f) << "seed " << seed;
    }
    const auto cpu = ringtest::detections_on(f.gray, cpu_rings), mine = ringtest::detections_on(f.gray, rings);
    ASSERT_EQ(mine.size(), cpu.size()) << "seed " << seed;
    for (size_t i = 0; i < cpu.size(); ++i) EXPECT_LT(cv::norm(mine[i].center - cpu[i].center), 0.25) << "seed " << seed;
    found += !cpu.empty();
  }
  EXPECT_GE(compared, 10);  // the CPU: 12 cut rings, a pad in all 8 frames
  EXPECT_GE(found, 7);
}

TEST(CudaRings, WithoutADeviceRunSaysSoAndNamesTheCpuElement) {
  if (vg::cuda::device_missing().empty()) GTEST_SKIP() << "a CUDA device answers: the no-device message is not reachable";
  vg::cuda::CudaRings gpu;
  const cv::Mat mask(48, 64, CV_8U, cv::Scalar(0));
  std::vector<vg::cuda_ops::RingCandidate> accepted;
  std::string error;
  EXPECT_FALSE(gpu.run(mask.data, 64, 64, 48, vg::cuda::ring_candidate_params(vg::EllipseParams(), 64, 48), 0.08f,
                       accepted, error));
  EXPECT_NE(error.find("no CUDA device"), std::string::npos) << error;
  EXPECT_NE(error.find("vgellipsefinder"), std::string::npos) << error;
}
