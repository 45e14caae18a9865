// A tracked frame's first try decided on a GPU (cuda/cuda_decision.h): the
// ring, its patch's plan and refined outline sides and the gray put where
// a tracked frame's patch leaves them, the decision queued behind them on
// one stream, and once that stream is done collected with no wait; against
// the CPU's first try on the same frame (the outline-only segment finder's
// segments, vg::LineJoiner's lines and vg::PatternMatcher's detections):
// the same segments to the bit, lines within 0.02 px and detections within
// the tolerance (centre 0.25 px, heading 0.5 degrees), and a ring
// with a textured inside gives no segments and no detection. Skips, saying
// so, without a device.
#include "cuda_decision.h"
#include "line_plan.h"
#include "match_plan.h"
#include "patch_plan.h"

#include "scene/scene.h"
#include "vision/landing_detector.h"

#include <cuda_runtime.h>
#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <vector>

namespace ops = vg::cuda_ops;

namespace {

constexpr int kRoom = 64;  // RingPatchOutlines' capacity

struct OnDevice {
  void* p = nullptr;
  explicit OnDevice(size_t bytes) { cudaMalloc(&p, bytes); }
  ~OnDevice() { cudaFree(p); }
  template <class T>
  T* as() const { return static_cast<T*>(p); }
};

struct Scene {
  cv::Mat gray;
  vg::Ellipse ring;
  bool has_ring = false;
};

Scene scene(uint32_t seed, bool textured) {
  vg::media::SceneParams p;
  p.frame = seed % 2 ? cv::Size(1280, 720) : cv::Size(640, 480);
  p.pattern = seed % 3 ? vg::Pattern::Triangles : vg::Pattern::Cross;
  p.diameter_px = 110.f + 30.f * float(seed % 6);
  p.center = {0.47f * p.frame.width, 0.52f * p.frame.height};
  p.rotation_deg = 33.f * float(seed);
  p.tilt_deg = 6.f * float(seed % 5);
  p.noise_sigma = 3.f;
  p.seed = seed;
  Scene s;
  cv::cvtColor(vg::media::render_scene(p).image, s.gray, cv::COLOR_BGR2GRAY);
  vg::LandingResult r;
  vg::LandingDetector().run(s.gray, r);
  for (const vg::Ellipse& e : r.ellipses)
    if (!s.has_ring || e.mean_radius() > s.ring.mean_radius()) s.ring = e, s.has_ring = true;
  if (s.has_ring && textured) {
    // A grainy inside: grass seen through the ring, say.
    cv::Mat noise(s.gray.size(), CV_8U), inside = cv::Mat::zeros(s.gray.size(), CV_8U);
    cv::randu(noise, 0, 256);
    cv::ellipse(inside, cv::RotatedRect(s.ring.center, s.ring.axes * 0.8f, s.ring.angle_deg), cv::Scalar(255),
                cv::FILLED);
    noise.copyTo(s.gray, inside);
  }
  return s;
}

}  // namespace

TEST(CudaTrackedDecision, TheFirstTryDecidedOnTheDeviceIsTheCpus) {
  if (const std::string missing = vg::cuda::device_missing(); !missing.empty())
    GTEST_SKIP() << "no CUDA device: skipped (" << missing << ")";
  vg::SegmentParams outline;
  outline.ring_hough = false;
  const vg::SegmentFinder finder(outline);
  vg::SegmentParams every = outline;
  every.max_interior_roughness = 0.f;
  const vg::SegmentFinder unfiltered(every);
  const vg::JoinParams join;
  const vg::MatchParams match;
  vg::cuda::CudaTrackedDecision decision;
  std::string error;
  void* stream = decision.stream(error);
  ASSERT_NE(stream, nullptr) << error;
  int decided = 0, found = 0, rough = 0;
  for (uint32_t seed = 1; seed <= 12; ++seed) {
    const bool textured = seed % 4 == 0;
    const Scene s = scene(seed, textured);
    if (!s.has_ring) continue;
    const std::string where = "seed " + std::to_string(seed);
    const cv::Size size = s.gray.size();
    // The CPU's first try.
    const std::vector<vg::Ellipse> rings{s.ring};
    const std::vector<vg::Segment> want = finder.in_ellipses(s.gray, rings);
    const vg::JoinResult joined = vg::LineJoiner(join).run(want, rings, s.gray);
    std::vector<vg::JoinedLine> lines;
    for (const vg::JoinedLine& l : joined.lines) lines.push_back(vg::JoinedLine::from_ends(l.end0(), l.end1(), l.region));
    const std::vector<vg::Detection> detections =
        vg::PatternMatcher(match).run(lines, joined.intersections, rings, s.gray);
    // The patch's answers, as a tracked frame's patch leaves them on the device.
    std::vector<vg::SegmentFinder::RingPatch> patches = unfiltered.ring_patches(s.gray, rings);
    ASSERT_EQ(patches.size(), 1u) << where;
    unfiltered.make_patch(s.gray, patches[0]);
    std::vector<cv::Vec4i> sides;
    vg::outline_edges(patches[0].blurred, patches[0].disc, outline.min_length * outline.normalized_radius, sides);
    std::vector<ops::RefinedSegment> refined(kRoom, ops::RefinedSegment{});
    ASSERT_LE(sides.size(), size_t(kRoom)) << where;
    for (size_t k = 0; k < sides.size(); ++k) {
      cv::Vec4f l;
      const bool ok = vg::refine_on_gradients(patches[0].dx, patches[0].dy, sides[k], l);
      refined[k] = {l[0], l[1], l[2], l[3], ok ? 1 : 0};
    }
    const ops::RefitFitOut fit{1, s.ring.center.x, s.ring.center.y, s.ring.axes.width, s.ring.axes.height,
                               s.ring.angle_deg, s.ring.area_error, s.ring.inner_radius};
    const ops::PatchPlan plan = vg::cuda::patch_plan(patches[0]);
    const int count = int(sides.size());
    OnDevice d_fit(sizeof(fit)), d_plan(sizeof(plan)), d_refined(sizeof(ops::RefinedSegment) * kRoom),
        d_count(sizeof(int)), d_gray(size_t(size.area()));
    ASSERT_EQ(cudaMemcpy(d_fit.p, &fit, sizeof(fit), cudaMemcpyHostToDevice), cudaSuccess);
    ASSERT_EQ(cudaMemcpy(d_plan.p, &plan, sizeof(plan), cudaMemcpyHostToDevice), cudaSuccess);
    ASSERT_EQ(cudaMemcpy(d_refined.p, refined.data(), sizeof(ops::RefinedSegment) * kRoom, cudaMemcpyHostToDevice),
              cudaSuccess);
    ASSERT_EQ(cudaMemcpy(d_count.p, &count, sizeof(int), cudaMemcpyHostToDevice), cudaSuccess);
    ASSERT_TRUE(s.gray.isContinuous());
    ASSERT_EQ(cudaMemcpy(d_gray.p, s.gray.data, size_t(size.area()), cudaMemcpyHostToDevice), cudaSuccess);
    vg::cuda::TrackedPatchOnDevice at;
    at.stream = stream;
    at.fit = d_fit.as<ops::RefitFitOut>();
    at.plan = d_plan.as<ops::PatchPlan>();
    at.outlines = d_refined.as<ops::RefinedSegment>();
    at.outline_count = d_count.as<int>();
    at.outline_capacity = kRoom;
    at.gray = d_gray.as<uint8_t>();
    at.width = size.width;
    at.height = size.height;
    vg::Ellipse one;
    one.axes = {1.f, 1.f};
    vg::cuda::JoinPack jp;
    std::string why;
    ASSERT_TRUE(vg::cuda::pack_join({}, {one}, size, join, join.refine, jp, why)) << why;
    vg::cuda::MatchPack mp;
    vg::cuda::pack_match({}, {}, {one}, size, match, mp);
    ASSERT_TRUE(decision.launch(at, jp.settings, mp.settings, outline.max_interior_roughness, false, error))
        << where << error;
    ASSERT_TRUE(decision.pending());
    ASSERT_EQ(cudaStreamSynchronize(static_cast<cudaStream_t>(stream)), cudaSuccess);
    const unsigned long long waits = vg::cuda::host_waits();
    vg::cuda::TrackedDecisionBack back;
    ASSERT_TRUE(decision.collect(back, error)) << where << error;
    EXPECT_EQ(vg::cuda::host_waits(), waits) << where << ": the collect waited, its stream done";
    ASSERT_EQ(back.out.ok, 1) << where;
    ASSERT_EQ(back.out.segments, int(want.size())) << where;
    rough += back.out.searched == 0;
    if (textured) {
      EXPECT_EQ(back.out.searched, 0) << where << ": a textured inside searched";
    }
    for (size_t k = 0; k < want.size(); ++k) {
      EXPECT_EQ(back.segments[k].ax, want[k].a.x) << where;
      EXPECT_EQ(back.segments[k].ay, want[k].a.y) << where;
      EXPECT_EQ(back.segments[k].bx, want[k].b.x) << where;
      EXPECT_EQ(back.segments[k].by, want[k].b.y) << where;
    }
    // The device's lines and detections, as vgcudasegmentfinder makes them.
    vg::cuda::JoinPack host_pack;
    ASSERT_TRUE(vg::cuda::pack_join(want, rings, size, join, join.refine, host_pack, why)) << why;
    vg::JoinResult device_joined;
    ASSERT_TRUE(vg::cuda::unpack_join(host_pack, back.joined, device_joined, &why)) << where << why;
    ASSERT_EQ(device_joined.lines.size(), joined.lines.size()) << where;
    for (size_t k = 0; k < joined.lines.size(); ++k) {
      EXPECT_LE(cv::norm(device_joined.lines[k].end0() - joined.lines[k].end0()), 0.02) << where;
      EXPECT_LE(cv::norm(device_joined.lines[k].end1() - joined.lines[k].end1()), 0.02) << where;
    }
    ASSERT_EQ(device_joined.intersections.size(), joined.intersections.size()) << where;
    std::vector<vg::JoinedLine> device_lines;
    for (const vg::JoinedLine& l : device_joined.lines)
      device_lines.push_back(vg::JoinedLine::from_ends(l.end0(), l.end1(), l.region));
    vg::cuda::MatchPack device_pack;
    vg::cuda::pack_match(device_lines, device_joined.intersections, rings, size, match, device_pack);
    std::vector<std::vector<vg::Detection>> ruled;
    ASSERT_TRUE(vg::cuda::unpack_match(device_pack, back.answers, ruled, &why)) << where << why;
    const std::vector<vg::Detection> device_detections = vg::PatternMatcher(match).run(
        device_lines, device_joined.intersections, rings, s.gray, {}, {}, [&ruled] { return ruled; });
    ASSERT_EQ(device_detections.size(), detections.size()) << where;
    for (size_t k = 0; k < detections.size(); ++k) {
      EXPECT_EQ(device_detections[k].pattern, detections[k].pattern) << where;
      EXPECT_LE(cv::norm(device_detections[k].center - detections[k].center), 0.25) << where;
      ASSERT_EQ(device_detections[k].heading_deg.has_value(), detections[k].heading_deg.has_value()) << where;
      if (detections[k].heading_deg) {
        const float diff = std::fabs(*device_detections[k].heading_deg - *detections[k].heading_deg);
        EXPECT_LE(std::min(diff, 360.f - diff), 0.5f) << where;
      }
    }
    if (textured) {
      EXPECT_TRUE(detections.empty()) << where << ": a pad found in a textured ring";
    }
    ++decided;
    found += detections.empty() ? 0 : 1;
  }
  std::printf("tracked decision on the device: %d rings decided, %d with a detection, %d too rough to search\n",
              decided, found, rough);
  EXPECT_GE(decided, 10);
  EXPECT_GE(found, 6);
  EXPECT_GE(rough, 2);
}

// The joiner on segments already on the device (their count there too, the
// room larger), with a first copy back smaller than the frame's answer: the
// same lines and intersections as the joiner's own launch, the rest copied
// when collected (a wait each for the lines and the intersections).
TEST(CudaTrackedDecision, TheJoinerOnTheDevicesSegmentsWithASmallFirstCopyIsTheJoiners) {
  if (const std::string missing = vg::cuda::device_missing(); !missing.empty())
    GTEST_SKIP() << "no CUDA device: skipped (" << missing << ")";
  const vg::JoinParams join;
  vg::cuda::CudaLineJoiner joiner;
  std::string why, error;
  int checked = 0;
  for (uint32_t seed = 1; seed <= 6; ++seed) {
    const Scene s = scene(seed, false);
    if (!s.has_ring) continue;
    const std::vector<vg::Ellipse> rings{s.ring};
    const std::vector<vg::Segment> segments = vg::SegmentFinder().in_ellipses(s.gray, rings);
    if (segments.size() < 4) continue;
    vg::cuda::JoinPack pack;
    ASSERT_TRUE(vg::cuda::pack_join(segments, rings, s.gray.size(), join, true, pack, why)) << why;
    vg::cuda::JoinBack alone;
    ASSERT_TRUE(joiner.run(pack, s.gray.data, int(s.gray.step), nullptr, alone, error)) << error;
    vg::JoinResult expected;
    ASSERT_TRUE(vg::cuda::unpack_join(pack, alone, expected, &why)) << why;
    ASSERT_GE(expected.lines.size(), 2u);
    // The same input on the device, in more room than it fills.
    const int count = int(pack.segments.size()), room = count + 7;
    OnDevice d_segments(sizeof(ops::JoinSegment) * size_t(room)), d_regions(sizeof(ops::JoinRegion) * 2),
        d_count(sizeof(int)), d_gray(size_t(s.gray.total()));
    ASSERT_EQ(cudaMemcpy(d_segments.p, pack.segments.data(), sizeof(ops::JoinSegment) * size_t(count),
                         cudaMemcpyHostToDevice), cudaSuccess);
    ASSERT_EQ(cudaMemcpy(d_regions.p, pack.regions.data(), sizeof(ops::JoinRegion) * 2, cudaMemcpyHostToDevice),
              cudaSuccess);
    ASSERT_EQ(cudaMemcpy(d_count.p, &count, sizeof(int), cudaMemcpyHostToDevice), cudaSuccess);
    ASSERT_EQ(cudaMemcpy(d_gray.p, s.gray.data, s.gray.total(), cudaMemcpyHostToDevice), cudaSuccess);
    vg::cuda::JoinInputOnDevice input;
    input.segments = d_segments.as<ops::JoinSegment>();
    input.regions = d_regions.as<ops::JoinRegion>();
    input.count = d_count.as<int>();
    ops::JoinSettings settings = pack.settings;
    settings.segments = room;
    const std::shared_ptr<vg::cuda::CudaJoinedFrame> joined =
        joiner.launch_on_device(input, settings, pack.frame_slot, vg::cuda::JoinFirstCopy{1, 1}, d_gray.as<uint8_t>(),
                                error);
    ASSERT_TRUE(joined) << error;
    std::string stream_error;
    ASSERT_EQ(cudaStreamSynchronize(static_cast<cudaStream_t>(joiner.stream(stream_error))), cudaSuccess);
    const unsigned long long before = vg::cuda::host_waits();
    vg::cuda::JoinBack back;
    ASSERT_TRUE(joined->collect(back, error)) << error;
    const unsigned long long more = (back.header.lines > 1 ? 1 : 0) + (back.header.crossings > 1 ? 1 : 0);
    EXPECT_EQ(vg::cuda::host_waits(), before + more) << "seed " << seed << ": the rest's copies";
    vg::JoinResult got;
    ASSERT_TRUE(vg::cuda::unpack_join(pack, back, got, &why)) << why;
    ASSERT_EQ(got.lines.size(), expected.lines.size()) << "seed " << seed;
    for (size_t k = 0; k < got.lines.size(); ++k) {
      EXPECT_EQ(got.lines[k].point, expected.lines[k].point) << "seed " << seed;
      EXPECT_EQ(got.lines[k].dir, expected.lines[k].dir) << "seed " << seed;
      EXPECT_EQ(got.lines[k].segments, expected.lines[k].segments) << "seed " << seed;
    }
    ASSERT_EQ(got.intersections.size(), expected.intersections.size()) << "seed " << seed;
    for (size_t k = 0; k < got.intersections.size(); ++k)
      EXPECT_EQ(got.intersections[k].point, expected.intersections[k].point) << "seed " << seed;
    ++checked;
  }
  EXPECT_GE(checked, 4);
}
