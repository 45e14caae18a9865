// The segment finder's frame search on a GPU: the kernels' gradients and
// edges against vg::SegmentFinder::frame_edges, pixel for pixel, with and
// without a region of interest, and the same segments. Skips, saying so,
// without a device.
#include "cuda_edges.h"

#include <cuda_runtime.h>
#include <cstring>
#include "patch_scenes.h"
#include "scene/scene.h"
#include "vision/segment_finder.h"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <random>

namespace {

cv::Mat scene_gray(uint32_t seed, cv::Size size) {
  vg::media::SceneParams p;
  p.frame = size;
  p.pattern = vg::Pattern::Cross;
  p.diameter_px = 1.2f * float(size.height);
  p.center = {0.5f * size.width, 0.5f * size.height};
  p.rotation_deg = 17.f * float(seed);
  p.noise_sigma = 3.f;
  p.seed = seed;
  cv::Mat g;
  cv::cvtColor(vg::media::render_scene(p).image, g, cv::COLOR_BGR2GRAY);
  return g;
}

// `count` random thick strokes, dark and light, on grey: a frame whose
// Hough gives hundreds of segments.
cv::Mat many_lines_gray(uint32_t seed, cv::Size size, int count) {
  cv::Mat g(size, CV_8U, cv::Scalar(128));
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> x(0.f, float(size.width)), y(0.f, float(size.height)), a(0.f, float(CV_PI)),
      len(0.04f * float(size.height), 0.12f * float(size.height));
  for (int i = 0; i < count; ++i) {
    const cv::Point2f c(x(rng), y(rng));
    const float t = a(rng), l = len(rng);
    const cv::Point2f d(std::cos(t) * l, std::sin(t) * l);
    cv::line(g, c - d, c + d, cv::Scalar(i % 2 ? 20 : 235), 5, cv::LINE_AA);
  }
  return g;
}

}  // namespace

TEST(CudaEdges, FrameEdgesAreTheCpusPixelForPixel) {
  if (const std::string missing = vg::cuda::device_missing(); !missing.empty())
    GTEST_SKIP() << "no CUDA device: skipped (" << missing << ")";
  const vg::RegionPolygon trapezoid = vg::road_trapezoid({0.5f, 0.55f}, 0.9f, 0.6f);
  for (cv::Size size : {cv::Size(640, 480), cv::Size(1920, 1080)}) {
    for (bool roi : {false, true}) {
      const vg::SegmentFinder finder({}, roi ? trapezoid : vg::RegionPolygon{});
      const cv::Mat gray = scene_gray(roi ? 2 : 1, size);
      auto cpu = finder.frame_edges(gray);
      vg::SegmentFinder::FrameEdges gpu;
      gpu.factor = cpu.factor;
      gpu.size = cpu.size;
      gpu.dx.create(cpu.dx.size(), CV_16S);
      gpu.dy.create(cpu.dy.size(), CV_16S);
      gpu.edges.create(cpu.edges.size(), CV_8U);
      vg::cuda::CudaFrameEdges edges;
      std::string error;
      const cv::Mat region = finder.frame_region(cpu.edges.size());
      ASSERT_TRUE(edges.set_region(region.empty() ? nullptr : region.data, region.cols, region.rows, error)) << error;
      vg::cuda::FrameEdgesParams params;
      params.factor = cpu.factor;
      ASSERT_TRUE(edges.run(gray.data, int(gray.step), gray.cols, gray.rows, params, gpu.dx.ptr<int16_t>(),
                            gpu.dy.ptr<int16_t>(), gpu.edges.data, error))
          << error;
      EXPECT_EQ(cv::countNonZero(gpu.dx != cpu.dx), 0) << size;
      EXPECT_EQ(cv::countNonZero(gpu.dy != cpu.dy), 0) << size;
      EXPECT_EQ(cv::countNonZero(gpu.edges != cpu.edges), 0) << size << " roi " << roi;
      const auto a = finder.segments_from_edges(cpu), b = finder.segments_from_edges(gpu);
      EXPECT_EQ(a.size(), b.size()) << size;
    }
  }
}

// frame-hough=peaks: the Hough on the GPU gives vg::hough_peak_segments'
// segments, in its order, and the same refined segments.
TEST(CudaEdges, TheHoughByPeaksIsTheCpus) {
  if (const std::string missing = vg::cuda::device_missing(); !missing.empty())
    GTEST_SKIP() << "no CUDA device: skipped (" << missing << ")";
  vg::SegmentParams sp;
  sp.frame_hough = vg::FrameHough::Peaks;
  const vg::SegmentFinder finder(sp);
  int lines = 0;
  for (cv::Size size : {cv::Size(640, 480), cv::Size(1920, 1080)}) {
    for (uint32_t seed = 1; seed <= 3; ++seed) {
      const cv::Mat gray = scene_gray(seed, size);
      auto cpu = finder.frame_edges(gray);
      const double unit = 0.5 * std::min(cpu.edges.cols, cpu.edges.rows);
      const auto want = vg::hough_peak_segments(cpu.edges, sp.hough_threshold * 3, sp.min_length * unit,
                                                sp.max_gap * unit);
      vg::SegmentFinder::FrameEdges gpu;
      gpu.factor = cpu.factor;
      gpu.size = cpu.size;
      gpu.dx.create(cpu.dx.size(), CV_16S);
      gpu.dy.create(cpu.dy.size(), CV_16S);
      vg::cuda::CudaFrameEdges edges;
      std::string error;
      vg::cuda::FrameEdgesParams params;
      params.factor = cpu.factor;
      const vg::cuda_ops::HoughGrid grid = vg::cuda_ops::hough_grid(cpu.edges.cols, cpu.edges.rows,
                                                                   sp.hough_threshold * 3, sp.min_length * unit,
                                                                   sp.max_gap * unit);
      std::vector<vg::cuda_ops::HoughSegment> got;
      ASSERT_TRUE(edges.run(gray.data, int(gray.step), gray.cols, gray.rows, params, gpu.dx.ptr<int16_t>(),
                            gpu.dy.ptr<int16_t>(), nullptr, error, nullptr, &grid, &got))
          << error;
      ASSERT_EQ(want.size(), got.size()) << size << " seed " << seed;
      gpu.lines.emplace();
      for (size_t k = 0; k < got.size(); ++k) {
        EXPECT_EQ(want[k], cv::Vec4i(got[k].x0, got[k].y0, got[k].x1, got[k].y1)) << size << " seed " << seed;
        gpu.lines->push_back({got[k].x0, got[k].y0, got[k].x1, got[k].y1});
      }
      const auto a = finder.segments_from_edges(cpu), b = finder.segments_from_edges(gpu);
      ASSERT_EQ(a.size(), b.size()) << size << " seed " << seed;
      for (size_t k = 0; k < a.size(); ++k) {
        EXPECT_EQ(a[k].a, b[k].a) << size << " seed " << seed;
        EXPECT_EQ(a[k].b, b[k].b) << size << " seed " << seed;
      }
      // The refinement on the device too: no gradients back, the same
      // segments (within 0.001 px: the device's double atan2, cos and sin).
      vg::SegmentFinder::FrameEdges refined;
      refined.factor = cpu.factor;
      refined.size = cpu.size;
      std::vector<vg::cuda_ops::HoughSegment> again;
      std::vector<vg::cuda_ops::RefinedSegment> r;
      ASSERT_TRUE(edges.run(gray.data, int(gray.step), gray.cols, gray.rows, params, nullptr, nullptr, nullptr, error,
                            nullptr, &grid, &again, &r))
          << error;
      ASSERT_EQ(again.size(), r.size()) << size << " seed " << seed;
      refined.lines.emplace();
      refined.refined.emplace();
      for (size_t k = 0; k < again.size(); ++k) {
        refined.lines->push_back({again[k].x0, again[k].y0, again[k].x1, again[k].y1});
        refined.refined->push_back({cv::Vec4f(r[k].x0, r[k].y0, r[k].x1, r[k].y1), r[k].ok == 1});
      }
      const auto c = finder.segments_from_edges(refined);
      ASSERT_NO_FATAL_FAILURE(vg::test::expect_close_segments(a, c, "seed " + std::to_string(seed)));
      lines += int(want.size());
    }
  }
  EXPECT_GT(lines, 20);
}

TEST(CudaEdges, WithoutADeviceRunSaysSoAndNamesTheCpuElement) {
  if (vg::cuda::device_missing().empty()) GTEST_SKIP() << "a CUDA device answers: the no-device message is not reachable";
  vg::cuda::CudaFrameEdges edges;
  std::string error;
  const cv::Mat gray(48, 64, CV_8U, cv::Scalar(100));
  cv::Mat dx(48, 64, CV_16S), dy(48, 64, CV_16S), e(48, 64, CV_8U);
  EXPECT_FALSE(edges.run(gray.data, 64, 64, 48, {}, dx.ptr<int16_t>(), dy.ptr<int16_t>(), e.data, error));
  EXPECT_NE(error.find("no CUDA device"), std::string::npos) << error;
  EXPECT_NE(error.find("vgsegmentfinder"), std::string::npos) << error;
}

// Past the first copy back's 256 segments the rest come back in a second
// copy: all of them, in the CPU's order, with their refinements.
TEST(CudaEdges, TheHoughByPeaksBringsBackMoreThanTheFirstCopyHolds) {
  if (const std::string missing = vg::cuda::device_missing(); !missing.empty())
    GTEST_SKIP() << "no CUDA device: skipped (" << missing << ")";
  vg::SegmentParams sp;
  sp.frame_hough = vg::FrameHough::Peaks;
  sp.frame_max_side = 960;  // 960x540 edges: 350 segments on this frame (measured on the CPU)
  const vg::SegmentFinder finder(sp);
  const cv::Mat gray = many_lines_gray(7, {1920, 1080}, 300);
  auto cpu = finder.frame_edges(gray);
  const double unit = 0.5 * std::min(cpu.edges.cols, cpu.edges.rows);
  const auto want =
      vg::hough_peak_segments(cpu.edges, sp.hough_threshold * 3, sp.min_length * unit, sp.max_gap * unit);
  ASSERT_GT(want.size(), 256u) << "the frame must give more segments than the first copy holds";
  vg::cuda::CudaFrameEdges edges;
  vg::cuda::FrameEdgesParams params;
  params.factor = cpu.factor;
  const vg::cuda_ops::HoughGrid grid = vg::cuda_ops::hough_grid(cpu.edges.cols, cpu.edges.rows,
                                                               sp.hough_threshold * 3, sp.min_length * unit,
                                                               sp.max_gap * unit);
  std::vector<vg::cuda_ops::HoughSegment> got;
  std::vector<vg::cuda_ops::RefinedSegment> refined;
  std::string error;
  ASSERT_TRUE(edges.run(gray.data, int(gray.step), gray.cols, gray.rows, params, nullptr, nullptr, nullptr, error,
                        nullptr, &grid, &got, &refined))
      << error;
  ASSERT_EQ(got.size(), want.size());
  ASSERT_EQ(refined.size(), want.size());
  vg::SegmentFinder::FrameEdges gpu;
  gpu.factor = cpu.factor;
  gpu.size = cpu.size;
  gpu.lines.emplace();
  gpu.refined.emplace();
  for (size_t k = 0; k < got.size(); ++k) {
    EXPECT_EQ(want[k], cv::Vec4i(got[k].x0, got[k].y0, got[k].x1, got[k].y1)) << "segment " << k;
    gpu.lines->push_back({got[k].x0, got[k].y0, got[k].x1, got[k].y1});
    gpu.refined->push_back({cv::Vec4f(refined[k].x0, refined[k].y0, refined[k].x1, refined[k].y1), refined[k].ok == 1});
  }
  cpu.lines = *gpu.lines;  // the CPU's refinement of the same lines
  ASSERT_NO_FATAL_FAILURE(
      vg::test::expect_close_segments(finder.segments_from_edges(cpu), finder.segments_from_edges(gpu), "many lines"));
}

// frame-hough=probabilistic (the default) on the GPU: cv::HoughLinesP's
// segments, in its order, each refined as the CPU refines it (within 0.001
// px); nothing else comes back.
TEST(CudaEdges, TheProbabilisticHoughIsHoughLinesP) {
  if (const std::string missing = vg::cuda::device_missing(); !missing.empty())
    GTEST_SKIP() << "no CUDA device: skipped (" << missing << ")";
  const vg::SegmentFinder finder;
  const vg::SegmentParams& sp = finder.params();
  vg::cuda::CudaFrameEdges edges;
  int lines = 0;
  // The Hough by one warp a pixel at a time (the default), and by a block a batch of pixels at once.
  for (bool batched : {false, true}) {
    edges.use_batched_hough(batched);
    for (cv::Size size : {cv::Size(640, 480), cv::Size(1920, 1080)}) {
      for (uint32_t seed = 1; seed <= 3; ++seed) {
        const cv::Mat gray = scene_gray(seed, size);
        auto cpu = finder.frame_edges(gray);
        const double unit = 0.5 * std::min(cpu.edges.cols, cpu.edges.rows);
        std::vector<cv::Vec4i> want;
        cv::HoughLinesP(cpu.edges, want, 1.0, CV_PI / 180.0, sp.hough_threshold * 3, sp.min_length * unit,
                        sp.max_gap * unit);
        vg::cuda::FrameEdgesParams params;
        params.factor = cpu.factor;
        const vg::cuda_ops::HoughPGrid grid = vg::cuda_ops::houghp_grid(
            cpu.edges.cols, cpu.edges.rows, CV_PI / 180.0, sp.hough_threshold * 3, sp.min_length * unit, sp.max_gap * unit);
        std::vector<vg::cuda_ops::HoughPSegment> got;
        std::vector<vg::cuda_ops::RefinedSegment> refined;
        std::string error;
        ASSERT_TRUE(edges.run_probabilistic(gray.data, int(gray.step), gray.cols, gray.rows, params, grid, CV_PI / 180.0,
                                            got, refined, error))
            << error;
        const std::string where =
            std::to_string(size.width) + " seed " + std::to_string(seed) + (batched ? " (batched)" : " (one warp)");
        ASSERT_EQ(got.size(), want.size()) << where;
        ASSERT_EQ(refined.size(), want.size()) << where;
        vg::SegmentFinder::FrameEdges gpu;
        gpu.factor = cpu.factor;
        gpu.size = cpu.size;
        gpu.lines.emplace();
        gpu.refined.emplace();
        for (size_t k = 0; k < got.size(); ++k) {
          EXPECT_EQ(want[k], cv::Vec4i(got[k].x0, got[k].y0, got[k].x1, got[k].y1)) << where << " segment " << k;
          gpu.lines->push_back({got[k].x0, got[k].y0, got[k].x1, got[k].y1});
          gpu.refined->push_back({cv::Vec4f(refined[k].x0, refined[k].y0, refined[k].x1, refined[k].y1), refined[k].ok == 1});
        }
        ASSERT_NO_FATAL_FAILURE(
            vg::test::expect_close_segments(finder.segments_from_edges(cpu), finder.segments_from_edges(gpu), where));
        lines += int(want.size());
      }
    }
  }
  EXPECT_GT(lines, 200);
}

namespace {

// The frame search's CPU edges of `gray` and the probabilistic Hough's
// settings on them, as vgcudasegmentfinder makes them.
struct ProbabilisticSetup {
  vg::SegmentFinder::FrameEdges cpu;
  double unit = 0;
  vg::cuda::FrameEdgesParams params;
  vg::cuda_ops::HoughPGrid grid{};
};
ProbabilisticSetup probabilistic_setup(const vg::SegmentFinder& finder, const cv::Mat& gray) {
  const vg::SegmentParams& sp = finder.params();
  ProbabilisticSetup s;
  s.cpu = finder.frame_edges(gray);
  s.unit = 0.5 * std::min(s.cpu.edges.cols, s.cpu.edges.rows);
  s.params.factor = s.cpu.factor;
  s.grid = vg::cuda_ops::houghp_grid(s.cpu.edges.cols, s.cpu.edges.rows, CV_PI / 180.0, sp.hough_threshold * 3,
                                     sp.min_length * s.unit, sp.max_gap * s.unit);
  return s;
}

}  // namespace

// The frame search queued ahead (vgcudasegmentfinder's launch when the last
// frame fell back): launch_probabilistic then, after other work on the
// stream that waited, collect_probabilistic: the same segments and
// refinements as run_probabilistic, and the collect waits for nothing.
TEST(CudaEdges, TheProbabilisticHoughQueuedAheadIsTheSameAndCollectedWithoutAWait) {
  if (const std::string missing = vg::cuda::device_missing(); !missing.empty())
    GTEST_SKIP() << "no CUDA device: skipped (" << missing << ")";
  const vg::SegmentFinder finder;
  const vg::SegmentParams& sp = finder.params();
  vg::cuda::CudaFrameEdges edges;
  for (uint32_t seed = 1; seed <= 3; ++seed) {
    const cv::Mat gray = scene_gray(seed, cv::Size(640, 480));
    const ProbabilisticSetup setup = probabilistic_setup(finder, gray);
    const auto& [cpu, unit, params, grid] = setup;
    std::vector<vg::cuda_ops::HoughPSegment> once, ahead;
    std::vector<vg::cuda_ops::RefinedSegment> once_refined, ahead_refined;
    std::string error;
    ASSERT_TRUE(edges.run_probabilistic(gray.data, int(gray.step), gray.cols, gray.rows, params, grid, CV_PI / 180.0,
                                        once, once_refined, error)) << error;
    ASSERT_TRUE(edges.launch_probabilistic(gray.data, int(gray.step), gray.cols, gray.rows, params, grid,
                                           CV_PI / 180.0, ahead, ahead_refined, error)) << error;
    EXPECT_TRUE(edges.probabilistic_pending());
    std::string ignored;
    void* stream = edges.stream(ignored);
    ASSERT_EQ(cudaStreamSynchronize(static_cast<cudaStream_t>(stream)), cudaSuccess);  // a later stage's wait
    const unsigned long long before = vg::cuda::host_waits();
    ASSERT_TRUE(edges.collect_probabilistic(error)) << error;
    EXPECT_FALSE(edges.probabilistic_pending());
    if (once.size() <= 256) {
      EXPECT_EQ(vg::cuda::host_waits(), before) << "seed " << seed << ": the collect waited";
    }
    // cv::HoughLinesP's segments (not only run_probabilistic's: it is the same two halves).
    std::vector<cv::Vec4i> want;
    cv::HoughLinesP(cpu.edges, want, 1.0, CV_PI / 180.0, sp.hough_threshold * 3, sp.min_length * unit,
                    sp.max_gap * unit);
    ASSERT_EQ(ahead.size(), want.size()) << "seed " << seed;
    for (size_t k = 0; k < want.size(); ++k)
      EXPECT_EQ(want[k], cv::Vec4i(ahead[k].x0, ahead[k].y0, ahead[k].x1, ahead[k].y1)) << "seed " << seed;
    ASSERT_EQ(ahead.size(), once.size()) << "seed " << seed;
    for (size_t k = 0; k < once.size(); ++k) {
      EXPECT_EQ(std::memcmp(&ahead[k], &once[k], sizeof once[k]), 0) << "seed " << seed << " segment " << k;
      EXPECT_EQ(std::memcmp(&ahead_refined[k], &once_refined[k], sizeof once_refined[k]), 0) << "seed " << seed;
    }
  }
  std::string error;
  EXPECT_FALSE(edges.collect_probabilistic(error)) << "nothing launched";
  // One nobody asks for, let go; the next run is its own.
  const cv::Mat gray = scene_gray(2, cv::Size(640, 480));
  const ProbabilisticSetup setup = probabilistic_setup(finder, gray);
  const auto& params = setup.params;
  const auto& grid = setup.grid;
  std::vector<vg::cuda_ops::HoughPSegment> dropped, again;
  std::vector<vg::cuda_ops::RefinedSegment> dropped_refined, again_refined;
  ASSERT_TRUE(edges.launch_probabilistic(gray.data, int(gray.step), gray.cols, gray.rows, params, grid, CV_PI / 180.0,
                                         dropped, dropped_refined, error)) << error;
  edges.drop_probabilistic();
  EXPECT_FALSE(edges.probabilistic_pending());
  EXPECT_TRUE(dropped.empty());
  ASSERT_TRUE(edges.run_probabilistic(gray.data, int(gray.step), gray.cols, gray.rows, params, grid, CV_PI / 180.0,
                                      again, again_refined, error)) << error;
  EXPECT_FALSE(again.empty());
}
