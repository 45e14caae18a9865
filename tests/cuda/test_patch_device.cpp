// The segment finder's ring patches on a GPU (cuda/cuda_patches.h) against
// vg::SegmentFinder::make_patch: the blurred patches, gradients and edges to
// the bit (the kernels are fixed-point and double arithmetic without fused
// multiply-adds), and the same segments, at 640x480 and 1920x1080, with and
// without thickened edges; and with Hough on the device too
// (kernels/houghp_ops.h), each patch's lines cv::HoughLinesP's on the CPU's
// edges, in its order, and the same segments; and with the refinement on
// the device too (kernels/refine_ops.h), no gradients back and the same
// segments within 0.001 px. A tracked frame's ring refitted on the device
// and its patch planned there (CudaRings::launch_refit, TrackedPlan): the
// CPU's refit to rounding, and the patches the host's plan of that ring
// gives. Skips, saying so, without a device.
#include "cuda_rings.h"
#include "patch_run.h"
#include "ring_chain.h"
#include "ring_plan.h"
#include "patch_scenes.h"
#include "scene/scene.h"
#include "vision/landing_detector.h"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <cuda_runtime.h>

#include <cstring>
#include <memory>
#include <optional>

TEST(CudaRingPatches, PatchesAndSegmentsAreMakePatchs) {
  if (const std::string missing = vg::cuda::device_missing(); !missing.empty())
    GTEST_SKIP() << "no CUDA device: skipped (" << missing << ")";
  const vg::LandingParams params;
  const vg::LandingDetector detector(params);
  vg::cuda::CudaRingPatches gpu;
  int patches_seen = 0, lines_seen = 0, overflowed = 0, outlines_overflowed = 0;
  for (uint32_t seed = 1; seed <= 8; ++seed) {
    vg::media::SceneParams p;
    p.frame = seed % 2 ? cv::Size(640, 480) : cv::Size(1920, 1080);
    p.pattern = seed % 3 ? vg::Pattern::Triangles : vg::Pattern::Cross;
    p.diameter_px = 0.15f * float(p.frame.height) * float(1 + seed % 4);
    p.center = {0.45f * p.frame.width, 0.55f * p.frame.height};
    p.rotation_deg = 29.f * float(seed);
    p.tilt_deg = 7.f * float(seed % 6);
    p.noise_sigma = 3.f;
    p.distractors = 4;
    p.seed = seed;
    cv::Mat gray;
    cv::cvtColor(vg::media::render_scene(p).image, gray, cv::COLOR_BGR2GRAY);
    vg::LandingResult r;
    detector.run(gray, r);
    vg::SegmentParams sp = params.segments;
    sp.thicken_edges = seed % 2 == 1;
    sp.ring_hough = seed % 4 != 0;  // without Hough: the ink outlines alone (a tracked frame's search)
    sp.outline_segments = seed != 3;  // without the outlines: Hough's lines alone
    const vg::SegmentFinder finder(sp);
    std::vector<vg::SegmentFinder::RingPatch> cpu = finder.ring_patches(gray, r.ellipses), dev = cpu;
    for (auto& patch : cpu) finder.make_patch(gray, patch);
    const int side = finder.patch_side();
    const size_t n = size_t(side) * size_t(side);
    std::vector<vg::cuda_ops::PatchPlan> plans;
    std::vector<uint8_t> discs(dev.size() * n), blurred, edges;
    std::vector<int16_t> dx, dy;
    for (size_t k = 0; k < dev.size(); ++k) {
      plans.push_back(vg::cuda::patch_plan(dev[k]));
      std::memcpy(discs.data() + k * n, dev[k].disc.data, n);
    }
    vg::cuda::RingPatchParams rp;
    rp.thicken = sp.thicken_edges;
    rp.hough = sp.ring_hough;
    std::string error;
    ASSERT_TRUE(gpu.run(gray.data, int(gray.step), gray.cols, gray.rows, nullptr, plans, discs, side, rp, blurred, dx,
                        dy, edges, nullptr, nullptr, error))
        << error;
    for (size_t k = 0; k < dev.size(); ++k) {
      vg::cuda::fill_patch(dev[k], int(k), side, blurred.data(), dx.data(), dy.data(),
                           rp.hough ? edges.data() : nullptr);
      EXPECT_EQ(cv::countNonZero(cpu[k].blurred != dev[k].blurred), 0) << "seed " << seed;
      EXPECT_EQ(cv::countNonZero(cpu[k].dx != dev[k].dx), 0) << "seed " << seed;
      EXPECT_EQ(cv::countNonZero(cpu[k].dy != dev[k].dy), 0) << "seed " << seed;
      ASSERT_EQ(cpu[k].edges.empty(), dev[k].edges.empty()) << "seed " << seed;
      if (!cpu[k].edges.empty()) {
        EXPECT_EQ(cv::countNonZero(cpu[k].edges != dev[k].edges), 0) << "seed " << seed;
      }
    }
    const auto a = finder.segments_from_patches(gray, cpu), b = finder.segments_from_patches(gray, dev);
    ASSERT_NO_FATAL_FAILURE(vg::test::expect_same_segments(a, b, "seed " + std::to_string(seed)));
    // Hough on the device too: the lines come back instead of the edges.
    std::vector<vg::SegmentFinder::RingPatch> with_hough = finder.ring_patches(gray, r.ellipses);
    vg::cuda::PatchScratch scratch;
    std::string why;
    ASSERT_TRUE(vg::cuda::make_patches_on_device(gpu, finder, gray, nullptr, with_hough, scratch, true, why)) << why;
    ASSERT_EQ(with_hough.size(), cpu.size());
    const vg::cuda::PatchHough h = vg::cuda::patch_hough(sp);
    for (size_t k = 0; k < cpu.size(); ++k) {
      EXPECT_EQ(with_hough[k].outlines_given, sp.outline_segments) << "seed " << seed;  // the outlines too
      // The blurred patches come back only when some patch's outlines had no room.
      EXPECT_EQ(with_hough[k].blurred.empty(), !sp.outline_segments || !scratch.outlines.any_overflowed())
          << "seed " << seed;
      EXPECT_EQ(with_hough[k].lines_given, sp.ring_hough) << "seed " << seed;
      // Refined on the device: the gradients do not come back.
      EXPECT_TRUE(with_hough[k].refined_given) << "seed " << seed;
      EXPECT_EQ(with_hough[k].dx.empty(), !scratch.lines.any_overflowed() && !scratch.outlines.any_overflowed())
          << "seed " << seed;
      if (!sp.ring_hough) continue;
      std::vector<cv::Vec4i> want;
      cv::HoughLinesP(cpu[k].edges, want, 1.0, h.theta, h.threshold, h.min_length, h.max_gap);
      EXPECT_EQ(with_hough[k].lines, want) << "seed " << seed << " patch " << k;
      lines_seen += int(want.size());
    }
    const auto c = finder.segments_from_patches(gray, with_hough);
    ASSERT_NO_FATAL_FAILURE(vg::test::expect_close_segments(a, c, "seed " + std::to_string(seed)));
    // Room for two lines and one outline side a patch: the edges and the
    // blurred patches come back (for all, when any patch overflowed) and the
    // CPU's Hough and outlines take the patches that did, with the same
    // segments.
    std::vector<vg::SegmentFinder::RingPatch> tight = finder.ring_patches(gray, r.ellipses);
    vg::cuda::PatchScratch small;
    small.lines.capacity = 2;
    small.outlines.capacity = 1;
    ASSERT_TRUE(vg::cuda::make_patches_on_device(gpu, finder, gray, nullptr, tight, small, true, why)) << why;
    for (size_t k = 0; k < tight.size(); ++k) {
      if (sp.ring_hough) {
        const bool over = small.lines.overflowed(k);
        EXPECT_EQ(tight[k].lines_given, !over) << "seed " << seed << " patch " << k;
        EXPECT_EQ(tight[k].edges.empty(), !small.lines.any_overflowed()) << "seed " << seed << " patch " << k;
        overflowed += over;
      }
      const bool outline_over = sp.outline_segments && small.outlines.overflowed(k);
      EXPECT_EQ(tight[k].outlines_given, sp.outline_segments && !outline_over) << "seed " << seed << " patch " << k;
      EXPECT_EQ(tight[k].blurred.empty(), !sp.outline_segments || !small.outlines.any_overflowed())
          << "seed " << seed << " patch " << k;
      // The patches that overflowed are refined on the CPU, on the
      // gradients that then came back for all.
      const bool over = (sp.ring_hough && small.lines.overflowed(k)) || outline_over;
      EXPECT_EQ(tight[k].refined_given, !over) << "seed " << seed << " patch " << k;
      EXPECT_EQ(tight[k].dx.empty(), !small.lines.any_overflowed() && !small.outlines.any_overflowed())
          << "seed " << seed << " patch " << k;
      outlines_overflowed += outline_over;
    }
    const auto d = finder.segments_from_patches(gray, tight);
    ASSERT_NO_FATAL_FAILURE(vg::test::expect_close_segments(a, d, "seed " + std::to_string(seed)));
    patches_seen += int(cpu.size());
  }
  EXPECT_GE(patches_seen, 8);
  EXPECT_GE(lines_seen, 40);
  EXPECT_GE(overflowed, 4);
  EXPECT_GE(outlines_overflowed, 4);
}

// A tracked frame's two tries in one run (make_patch_pair_on_device): the
// first try's patches (the ink outlines alone) are what a run without the
// Hough makes, the second's what a run with it makes: the same segments, to
// the bit, with room to spare and with too little (the CPU's Hough and
// outlines then take some patches).
TEST(CudaRingPatches, BothTriesInOneRunAreEachTrysOwn) {
  if (const std::string missing = vg::cuda::device_missing(); !missing.empty())
    GTEST_SKIP() << "no CUDA device: skipped (" << missing << ")";
  const vg::LandingParams params;
  const vg::LandingDetector detector(params);
  vg::cuda::CudaRingPatches gpu;
  int patches_seen = 0;
  for (uint32_t seed = 1; seed <= 6; ++seed) {
    vg::media::SceneParams p;
    p.frame = {640, 480};
    p.pattern = seed % 2 ? vg::Pattern::Triangles : vg::Pattern::Cross;
    p.diameter_px = 60.f * float(1 + seed % 4);
    p.center = {300.f, 250.f};
    p.rotation_deg = 23.f * float(seed);
    p.tilt_deg = 6.f * float(seed % 5);
    p.noise_sigma = 3.f;
    p.distractors = 3;
    p.seed = seed;
    cv::Mat gray;
    cv::cvtColor(vg::media::render_scene(p).image, gray, cv::COLOR_BGR2GRAY);
    vg::LandingResult r;
    detector.run(gray, r);
    const vg::SegmentFinder finder(params.segments);
    vg::SegmentParams outline = params.segments;
    outline.ring_hough = false;
    const vg::SegmentFinder outline_finder(outline);
    for (int room : {0, 2}) {
      const std::string where = "seed " + std::to_string(seed) + (room ? " (little room)" : "");
      vg::cuda::PatchScratch pair, apart_first, apart_second;
      for (vg::cuda::PatchScratch* s : {&pair, &apart_first, &apart_second})
        if (room) s->lines.capacity = room, s->outlines.capacity = 1;
      std::string why;
      std::vector<vg::SegmentFinder::RingPatch> first = outline_finder.ring_patches(gray, r.ellipses);
      std::vector<vg::SegmentFinder::RingPatch> second = finder.ring_patches(gray, r.ellipses);
      ASSERT_TRUE(vg::cuda::make_patch_pair_on_device(gpu, outline_finder, finder, gray, nullptr, first, second, pair,
                                                      why)) << why;
      std::vector<vg::SegmentFinder::RingPatch> first_apart = outline_finder.ring_patches(gray, r.ellipses);
      std::vector<vg::SegmentFinder::RingPatch> second_apart = finder.ring_patches(gray, r.ellipses);
      ASSERT_TRUE(vg::cuda::make_patches_on_device(gpu, outline_finder, gray, nullptr, first_apart, apart_first, true,
                                                   why)) << why;
      ASSERT_TRUE(vg::cuda::make_patches_on_device(gpu, finder, gray, nullptr, second_apart, apart_second, true, why))
          << why;
      ASSERT_NO_FATAL_FAILURE(vg::test::expect_same_segments(outline_finder.segments_from_patches(gray, first_apart),
                                                             outline_finder.segments_from_patches(gray, first),
                                                             where + ", first try"));
      ASSERT_NO_FATAL_FAILURE(vg::test::expect_same_segments(finder.segments_from_patches(gray, second_apart),
                                                             finder.segments_from_patches(gray, second),
                                                             where + ", second try"));
      for (const auto& patch : first) EXPECT_FALSE(patch.lines_given) << where << ": the first try has no Hough";
      patches_seen += int(first.size());
    }
  }
  EXPECT_GE(patches_seen, 6);
  // Two finders whose patches are not the same rings': refused, said.
  vg::SegmentParams other = params.segments;
  other.normalized_radius += 4;
  other.ring_hough = false;
  const vg::SegmentFinder wider(other), finder(params.segments);
  vg::SegmentParams no_hough = params.segments;
  no_hough.ring_hough = false;
  const vg::SegmentFinder outline_finder(no_hough);
  std::vector<vg::SegmentFinder::RingPatch> a(1), b(1);
  vg::cuda::PatchScratch s;
  std::string why;
  EXPECT_FALSE(vg::cuda::make_patch_pair_on_device(gpu, wider, finder, cv::Mat(48, 64, CV_8U), nullptr, a, b, s, why));
  EXPECT_NE(why.find("not the same rings"), std::string::npos) << why;
  EXPECT_TRUE(vg::cuda::same_patches_but_hough(outline_finder, finder, a, b));
  b[0].to_image(0, 2) += 1.0;  // another ring's place
  EXPECT_FALSE(vg::cuda::same_patches_but_hough(outline_finder, finder, a, b));
  EXPECT_FALSE(vg::cuda::same_patches_but_hough(finder, finder, a, a)) << "the first try has no Hough";
}

// A tracked frame on the device end to end: the ring refitted and fitted
// where the mask lies (CudaRings::launch_refit, nothing waited for), its
// two tries' patches planned and made on another stream behind the refit's
// event (run_tracked_patches_on_device); the fit is the CPU's refit within
// rounding, the plan is the host's plan of that ring (tracked_plan_matches)
// and the segments of both tries are those make_patch_pair_on_device makes
// from the host's plan. A refit that fails says so (ok = 0) and its patch
// run still ends without an error (its answers are not taken).
TEST(CudaRingPatches, ATrackedRingsPatchesMadeBehindItsRefitAreTheHostsPlans) {
  if (const std::string missing = vg::cuda::device_missing(); !missing.empty())
    GTEST_SKIP() << "no CUDA device: skipped (" << missing << ")";
  const vg::LandingParams params;
  const vg::EllipseFinder rings_finder(params.ellipses);
  const vg::SegmentFinder finder(params.segments);
  vg::SegmentParams outline = params.segments;
  outline.ring_hough = false;
  const vg::SegmentFinder outline_finder(outline);
  vg::cuda::CudaRings rings;
  vg::cuda::CudaRingPatches gpu;
  int taken = 0, failed = 0;
  for (uint32_t seed = 1; seed <= 8; ++seed) {
    vg::media::SceneParams p;
    p.frame = seed % 2 ? cv::Size(640, 480) : cv::Size(1920, 1080);
    p.pattern = seed % 2 ? vg::Pattern::Cross : vg::Pattern::Triangles;
    p.diameter_px = 0.2f * float(p.frame.height);
    p.center = {0.4f * float(p.frame.width), 0.5f * float(p.frame.height)};
    p.rotation_deg = 31.f * float(seed);
    p.tilt_deg = 6.f * float(seed % 6);
    p.noise_sigma = 3.f;
    p.seed = seed;
    const ringtest::Binarized f = ringtest::binarized(p);
    const cv::Mat mask = f.mask.isContinuous() ? f.mask : f.mask.clone();
    const std::vector<vg::Ellipse> found_rings = rings_finder.run(mask);  // kept: `ring` points into it
    const vg::Ellipse* ring = ringtest::nearest(found_rings, p.center);
    ASSERT_NE(ring, nullptr) << "seed " << seed;
    vg::Ellipse predicted = *ring;
    // The last seed's prediction is far off: the refit fails.
    predicted.center += seed == 8 ? cv::Point2f(0.6f * ring->mean_radius(), 0.f) : cv::Point2f(2.5f, -1.5f);
    std::vector<vg::cuda_ops::RefitRayIn> rays;
    for (const auto& r : vg::EllipseFinder::refit_rays(predicted)) rays.push_back({r.dir.x, r.dir.y, r.reach});
    uint8_t* device = nullptr;
    ASSERT_EQ(cudaMalloc(&device, mask.total()), cudaSuccess);
    ASSERT_EQ(cudaMemcpy(device, mask.data, mask.total(), cudaMemcpyHostToDevice), cudaSuccess);
    std::string why;
    const std::string where = "seed " + std::to_string(seed);
    std::shared_ptr<vg::cuda::CudaRefitFrame> refit =
        rings.launch_refit(device, mask.cols, mask.cols, mask.rows, predicted.center.x, predicted.center.y,
                           predicted.axes.width, predicted.axes.height, rings_finder.params().boundary_tolerance,
                           rays, why);
    ASSERT_NE(refit, nullptr) << where << ": " << why;
    // The patches queued behind the refit, on the patches' own stream.
    vg::cuda::PatchScratch tracked;
    vg::cuda::PatchRun run;
    vg::cuda_ops::PatchPlan plan{};
    const vg::cuda::RefitOnDevice on_device = refit->on_device();
    ASSERT_TRUE(vg::cuda::run_tracked_patches_on_device(gpu, finder, f.gray, nullptr, on_device.fit, on_device.ready,
                                                        tracked, run, plan, why))
        << where << ": " << why;
    vg::cuda_ops::RefitFitOut fit{};
    ASSERT_TRUE(refit->collect(fit, why)) << where << ": " << why;
    cudaFree(device);
    const std::optional<vg::Ellipse> cpu = rings_finder.refit(mask, predicted);
    ASSERT_EQ(cpu.has_value(), fit.ok == 1) << where;
    if (!cpu) {
      ++failed;
      continue;
    }
    EXPECT_NEAR(fit.cx, cpu->center.x, 1e-3) << where;
    EXPECT_NEAR(fit.cy, cpu->center.y, 1e-3) << where;
    EXPECT_NEAR(fit.width, cpu->axes.width, 1e-3) << where;
    EXPECT_NEAR(fit.height, cpu->axes.height, 1e-3) << where;
    EXPECT_NEAR(fit.inner_radius, cpu->inner_radius, 1e-3) << where;
    // The ring as the meta holds it: the device's fit.
    const vg::Ellipse e = vg::cuda::refit_ellipse(fit);
    std::vector<vg::SegmentFinder::RingPatch> first = outline_finder.ring_patches(f.gray, {e});
    std::vector<vg::SegmentFinder::RingPatch> second = finder.ring_patches(f.gray, {e});
    ASSERT_EQ(second.size(), 1u) << where;
    EXPECT_TRUE(vg::cuda::tracked_plan_matches(second[0], plan)) << where;
    std::vector<vg::SegmentFinder::RingPatch> first_host = first, second_host = second;
    vg::cuda::PatchScratch host;
    ASSERT_TRUE(vg::cuda::make_patch_pair_on_device(gpu, outline_finder, finder, f.gray, nullptr, first_host,
                                                    second_host, host, why))
        << where << ": " << why;
    vg::cuda::fill_patches(second, finder.patch_side(), tracked, run);
    vg::cuda::fill_patches(first, finder.patch_side(), tracked, run, false);
    ASSERT_NO_FATAL_FAILURE(vg::test::expect_same_segments(outline_finder.segments_from_patches(f.gray, first_host),
                                                           outline_finder.segments_from_patches(f.gray, first),
                                                           where + ", first try"));
    ASSERT_NO_FATAL_FAILURE(vg::test::expect_same_segments(finder.segments_from_patches(f.gray, second_host),
                                                           finder.segments_from_patches(f.gray, second),
                                                           where + ", second try"));
    ++taken;
  }
  EXPECT_GE(taken, 6);
  EXPECT_EQ(failed, 1) << "the far prediction's refit fails";
}

TEST(CudaRingPatches, WithoutADeviceRunSaysSoAndNamesTheCpuElement) {
  if (vg::cuda::device_missing().empty()) GTEST_SKIP() << "a CUDA device answers: the no-device message is not reachable";
  vg::cuda::CudaRingPatches gpu;
  const cv::Mat gray(48, 64, CV_8U, cv::Scalar(100));
  std::vector<uint8_t> blurred, edges;
  std::vector<int16_t> dx, dy;
  std::string error;
  EXPECT_FALSE(gpu.run(gray.data, 64, 64, 48, nullptr, {}, {}, 5, {}, blurred, dx, dy, edges, nullptr, nullptr, error));
  EXPECT_NE(error.find("no CUDA device"), std::string::npos) << error;
  EXPECT_NE(error.find("vgsegmentfinder"), std::string::npos) << error;
}
