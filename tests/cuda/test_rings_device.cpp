// The ring finder without findContours on a GPU (vg::cuda::CudaRings, paired
// by ring_plan.h) against vg::EllipseFinder's contours: the pad's ring (centre
// within 0.5 px, radii within 1 px) and the same detections down the chain
// (centre within 0.25 px), at 640x480 and 1920x1080, and the rings cut by
// the frame's edge from their arcs (centre and outer radius within 1 px);
// and a tracked frame's refit walked on the device. Skips, saying so,
// without a device.
#include "cuda_rings.h"
#include "ring_chain.h"
#include "ring_plan.h"
#include "scene/scene.h"
#include "vision/landing_detector.h"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <cuda_runtime.h>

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

// One frame through the GPU's rings and the CPU's: the CPU's rings that
// `compare` picks are the GPU's (centre within `centre_px`, radius within
// 1 px), and the chain finds the same pads on either (`same`: to 0.25 px and
// 0.5 degrees). Returns how many rings it compared; `found`: whether the
// CPU found a pad. A frame with more components or arcs than the device
// keeps is the CPU's, as vgcudaellipsefinder makes it (`overflowed` counts
// them).
template <class Pick>
int expect_the_cpus_rings(vg::cuda::CudaRings& gpu, const vg::media::SceneParams& p, uint32_t seed, Pick compare,
                          double centre_px, bool& found, bool& same, int& overflowed) {
  const vg::EllipseFinder finder;
  const ringtest::Binarized f = ringtest::binarized(p);
  std::string error;
  bool ok = false;
  auto rings = gpu_rings(gpu, f.mask, finder.params(), error, ok);
  if (!ok && gpu.overflowed()) {
    std::printf("seed %u: %s: the CPU's rings, as the element takes them\n", seed, error.c_str());
    rings = finder.mask_rings(f.mask);
    ok = true;
    ++overflowed;
  }
  EXPECT_TRUE(ok) << error << " (seed " << seed << ")";
  const auto cpu_rings = finder.run(f.mask);
  int compared = 0;
  for (const vg::Ellipse& c : cpu_rings) {
    if (!compare(f, c)) continue;
    ++compared;
    ringtest::expect_the_ring(rings, c, centre_px, seed);
  }
  const auto cpu = ringtest::detections_on(f.gray, cpu_rings);
  same = ringtest::same_detections(ringtest::detections_on(f.gray, rings), cpu, seed);
  found = !cpu.empty();
  return compared;
}

}  // namespace

TEST(CudaRings, APadsRingAndDetectionsAreTheCpus) {
  if (const std::string missing = vg::cuda::device_missing(); !missing.empty())
    GTEST_SKIP() << "no CUDA device: skipped (" << missing << ")";
  vg::cuda::CudaRings gpu;
  int found = 0, same_frames = 0, overflowed = 0;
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
    bool pad = false, same = false;
    expect_the_cpus_rings(
        gpu, p, seed,
        // The pad's ring: not a small hole in its figure the contours
        // take for a ring (seed 8's, 12 px across at the centre), which
        // the filled moments do not (the grid's rings are the device's).
        [](const ringtest::Binarized& f, const vg::Ellipse& c) {
          return cv::norm(c.center - f.scene.truth.center) <= 0.2 * f.scene.truth.radius_px &&
                 c.mean_radius() > 0.5f * f.scene.truth.radius_px;
        },
        0.5, pad, same, overflowed);
    found += pad;
    same_frames += same;
  }
  EXPECT_GE(found, 7);
  EXPECT_GE(same_frames, 7);
  EXPECT_EQ(overflowed, 0);
}

TEST(CudaRings, RingsCutByTheFrameAndTheirDetectionsAreTheCpus) {
  if (const std::string missing = vg::cuda::device_missing(); !missing.empty())
    GTEST_SKIP() << "no CUDA device: skipped (" << missing << ")";
  vg::cuda::CudaRings gpu;
  int compared = 0, found = 0, same_frames = 0, overflowed = 0;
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
    bool pad = false, same = false;
    compared += expect_the_cpus_rings(
        gpu, p, seed,
        [](const ringtest::Binarized& f, const vg::Ellipse& c) { return ringtest::off_the_frame(c, f.mask.size()); },
        1.0, pad, same, overflowed);
    found += pad;
    same_frames += same;
  }
  EXPECT_GE(compared, 10);  // the CPU: 12 cut rings, a pad in all 8 frames
  EXPECT_GE(found, 7);
  EXPECT_GE(same_frames, 7);
  // Seed 2's 1080p textured ground: a cut ring's ink borders more than the
  // 8 paper components a component's arcs keep (run under the emulator).
  EXPECT_LE(overflowed, 1);
}

// A tracked frame's refit on the GPU: each ray walked on the mask in device
// memory gives the CPU's edge points to the bit, and the same refitted ring.
TEST(CudaRings, ARefitsRayWalksAreTheCpus) {
  if (const std::string missing = vg::cuda::device_missing(); !missing.empty())
    GTEST_SKIP() << "no CUDA device: skipped (" << missing << ")";
  vg::cuda::CudaRings gpu;
  const vg::EllipseFinder finder;
  int refitted = 0;
  for (uint32_t seed = 1; seed <= 6; ++seed) {
    vg::media::SceneParams p;
    p.frame = seed % 2 ? cv::Size(640, 480) : cv::Size(1920, 1080);
    p.pattern = seed % 2 ? vg::Pattern::Cross : vg::Pattern::Triangles;
    p.diameter_px = 0.2f * float(p.frame.height);
    p.center = {0.4f * float(p.frame.width), 0.5f * float(p.frame.height)};
    p.tilt_deg = 6.f * float(seed);
    p.noise_sigma = 3.f;
    p.seed = seed;
    const ringtest::Binarized f = ringtest::binarized(p);
    const cv::Mat mask = f.mask.isContinuous() ? f.mask : f.mask.clone();
    const std::vector<vg::Ellipse> found_rings = finder.run(mask);  // kept: `ring` points into it
    const vg::Ellipse* ring = ringtest::nearest(found_rings, p.center);
    ASSERT_NE(ring, nullptr) << "seed " << seed;
    vg::Ellipse predicted = *ring;
    predicted.center += cv::Point2f(2.5f, -1.5f);
    uint8_t* device = nullptr;
    ASSERT_EQ(cudaMalloc(&device, mask.total()), cudaSuccess);
    ASSERT_EQ(cudaMemcpy(device, mask.data, mask.total(), cudaMemcpyHostToDevice), cudaSuccess);
    std::vector<vg::cuda_ops::RefitRayIn> rays;
    for (const auto& r : vg::EllipseFinder::refit_rays(predicted)) rays.push_back({r.dir.x, r.dir.y, r.reach});
    std::vector<vg::cuda_ops::RefitHitOut> hits;
    std::string error;
    const bool ok = gpu.refit_walks(device, mask.cols, mask.cols, mask.rows, predicted.center.x, predicted.center.y,
                                    rays, hits, error);
    cudaFree(device);
    ASSERT_TRUE(ok) << error;
    ASSERT_EQ(hits.size(), rays.size());
    std::vector<vg::EllipseFinder::RefitHit> as_cpu;
    const auto cpu_rays = vg::EllipseFinder::refit_rays(predicted);
    for (size_t k = 0; k < hits.size(); ++k) {
      const auto want = vg::EllipseFinder::refit_walk(mask, predicted.center, cpu_rays[k]);
      EXPECT_EQ(want.outer, hits[k].outer == 1) << "seed " << seed << " ray " << k;
      EXPECT_EQ(want.inner, hits[k].inner == 1) << "seed " << seed << " ray " << k;
      if (want.outer) {
        EXPECT_EQ(want.outer_at, cv::Point2f(hits[k].ox, hits[k].oy)) << "seed " << seed;
      }
      if (want.inner) {
        EXPECT_EQ(want.inner_at, cv::Point2f(hits[k].ix, hits[k].iy)) << "seed " << seed;
      }
      vg::EllipseFinder::RefitHit h;
      h.outer = hits[k].outer == 1, h.inner = hits[k].inner == 1;
      h.outer_at = {hits[k].ox, hits[k].oy}, h.inner_at = {hits[k].ix, hits[k].iy};
      as_cpu.push_back(h);
    }
    const auto cpu = finder.refit(mask, predicted), dev = finder.refit_from_hits(predicted, as_cpu);
    ASSERT_EQ(cpu.has_value(), dev.has_value()) << "seed " << seed;
    if (cpu) {
      EXPECT_EQ(cpu->center, dev->center) << "seed " << seed;
      ++refitted;
    }
  }
  EXPECT_GE(refitted, 5);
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
