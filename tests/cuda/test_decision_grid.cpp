// A tracked frame's decision set up on the device (cuda/kernels/decision_ops.h),
// on the CPU, against the CPU's stages: on rendered pads (some cut by the
// frame's edge, some with a textured inside, some blurred), each ring's
// roughness is vg::ring_interior_roughness's to the bit, the ring is
// searched exactly when vg::SegmentFinder::ring_patches searches it, its
// refined outline sides mapped into the frame are
// vg::SegmentFinder::segments_from_patches' to the bit, and the join's and
// the rules' regions are line_plan.h's pack_join's and match_plan.h's
// pack_match's; a refit that failed or outlines that had no room give no
// answer.
#include "kernels/decision_ops.h"
#include "line_plan.h"
#include "match_plan.h"
#include "patch_plan.h"

#include "scene/scene.h"
#include "vision/geometry.h"
#include "vision/landing_detector.h"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>
#include <vector>

namespace ops = vg::cuda_ops;

namespace {

cv::Mat scene(uint32_t seed) {
  vg::media::SceneParams p;
  p.pattern = seed % 2 ? vg::Pattern::Triangles : vg::Pattern::Cross;
  p.diameter_px = 60.f + 37.f * float(seed % 9);
  p.center = seed % 5 == 4 ? cv::Point2f(0.4f * p.diameter_px, 230.f) : cv::Point2f(300.3f + 5.f * float(seed), 241.7f);
  p.rotation_deg = 29.f * float(seed);
  p.tilt_deg = 7.f * float(seed % 6);
  p.noise_sigma = 3.f;
  p.blur_sigma = 0.5f * float(seed % 3);
  p.distractors = 3;
  p.seed = seed;
  cv::Mat gray;
  cv::cvtColor(vg::media::render_scene(p).image, gray, cv::COLOR_BGR2GRAY);
  return gray;
}

// Half the seeds' rings get a grainy inside: roughness past the limit.
void roughen(cv::Mat& gray, const vg::Ellipse& e, uint32_t seed) {
  cv::Mat noise(gray.size(), CV_8U);
  cv::randu(noise, 0, 120);
  cv::Mat inside = cv::Mat::zeros(gray.size(), CV_8U);
  cv::ellipse(inside, cv::RotatedRect(e.center, {0.7f * e.axes.width, 0.7f * e.axes.height}, e.angle_deg),
              cv::Scalar(255), cv::FILLED);
  cv::Mat grainy;
  cv::add(gray, noise, grainy);
  grainy.copyTo(gray, inside);
  (void)seed;
}

ops::RefitFitOut fit_of(const vg::Ellipse& e) {
  return {1, e.center.x, e.center.y, e.axes.width, e.axes.height, e.angle_deg, e.area_error, e.inner_radius};
}

struct Decided {
  ops::TrackedDecisionOut out{};
  std::vector<ops::JoinSegment> segments;
  ops::JoinRegion join_regions[2]{};
  ops::MatchRegion match_regions[2]{};
};

// `lines` (the second try's Hough lines, before the outlines), when given.
Decided decide(const ops::RefitFitOut& fit, const ops::PatchPlan& plan,
               const std::vector<ops::RefinedSegment>& refined, int count, int capacity, const cv::Mat& gray,
               float max_roughness, const std::vector<ops::RefinedSegment>* lines = nullptr, int line_count = 0) {
  Decided r;
  const int line_capacity = lines ? int(lines->size()) : 0;
  r.segments.resize(size_t(capacity + line_capacity));
  ops::TrackedDecisionWork w{};
  w.fit = &fit;
  w.plan = &plan;
  w.refined[0] = lines ? lines->data() : nullptr;
  w.count[0] = lines ? &line_count : nullptr;
  w.capacity[0] = line_capacity;
  w.refined[1] = refined.data();
  w.count[1] = &count;
  w.capacity[1] = capacity;
  w.gray = gray.data;
  w.width = gray.cols;
  w.height = gray.rows;
  w.max_roughness = max_roughness;
  w.segments = r.segments.data();
  w.join_regions = r.join_regions;
  w.match_regions = r.match_regions;
  w.out = &r.out;
  ops::tracked_decision_at(w);
  return r;
}

bool same_bits(float a, float b) { return std::memcmp(&a, &b, sizeof(float)) == 0; }

}  // namespace

TEST(CudaDecisionGrid, RoughnessSegmentsAndRegionsAreTheCpus) {
  const vg::LandingDetector detector;
  vg::SegmentParams outline;
  outline.ring_hough = false;  // the first try of a tracked frame: the outlines' sides alone
  const vg::SegmentFinder finder(outline);
  vg::SegmentParams every = outline;
  every.max_interior_roughness = 0.f;
  const vg::SegmentFinder unfiltered(every);
  const int rn = outline.normalized_radius;
  constexpr int kCapacity = 64;  // RingPatchOutlines'
  int rings = 0, searched = 0, rough = 0, off_frame = 0, segments = 0, cut = 0;
  for (uint32_t seed = 1; seed <= 40; ++seed) {
    cv::Mat gray = scene(seed);
    vg::LandingResult found;
    detector.run(gray, found);
    if (seed % 2 == 0 && !found.ellipses.empty()) roughen(gray, found.ellipses[0], seed);
    for (const vg::Ellipse& e : found.ellipses) {
      ++rings;
      const float want_rough = vg::ring_interior_roughness(gray, e);
      const ops::RefitFitOut fit = fit_of(e);
      ASSERT_TRUE(same_bits(ops::decision_roughness(gray.data, gray.cols, gray.rows, fit), want_rough))
          << "seed " << seed << ": " << ops::decision_roughness(gray.data, gray.cols, gray.rows, fit) << " vs "
          << want_rough;
      rough += want_rough > outline.max_interior_roughness;
      off_frame += want_rough < 0.f;
      // The patch as the CPU makes it, whether or not the roughness lets it be searched.
      std::vector<vg::SegmentFinder::RingPatch> patches = unfiltered.ring_patches(gray, {e});
      ASSERT_EQ(patches.size(), 1u);
      vg::SegmentFinder::RingPatch& p = patches[0];
      unfiltered.make_patch(gray, p);
      std::vector<cv::Vec4i> sides;
      vg::outline_edges(p.blurred, p.disc, outline.min_length * rn, sides);
      std::vector<ops::RefinedSegment> refined;
      for (const cv::Vec4i& raw : sides) {
        cv::Vec4f l;
        const bool ok = vg::refine_on_gradients(p.dx, p.dy, raw, l);
        refined.push_back({l[0], l[1], l[2], l[3], ok ? 1 : 0});
        if (ok) p.refined.push_back(l);
      }
      p.refined_given = true;
      ASSERT_LE(refined.size(), size_t(kCapacity));
      refined.resize(size_t(kCapacity));
      const int count = int(sides.size());
      const Decided r = decide(fit, vg::cuda::patch_plan(p), refined, count, kCapacity, gray,
                        outline.max_interior_roughness);
      ASSERT_EQ(r.out.ok, 1);
      EXPECT_TRUE(same_bits(r.out.roughness, want_rough));
      const bool cpu_searches = !finder.ring_patches(gray, {e}).empty();
      EXPECT_EQ(r.out.searched == 1, cpu_searches) << "seed " << seed;
      std::vector<vg::SegmentFinder::RingPatch> one{p};
      const std::vector<vg::Segment> want = cpu_searches ? unfiltered.segments_from_patches(gray, one)
                                                         : std::vector<vg::Segment>{};
      ASSERT_EQ(r.out.segments, int(want.size())) << "seed " << seed;
      for (size_t k = 0; k < want.size(); ++k) {
        const ops::JoinSegment& s = r.segments[k];
        EXPECT_TRUE(same_bits(s.ax, want[k].a.x) && same_bits(s.ay, want[k].a.y) && same_bits(s.bx, want[k].b.x) &&
                    same_bits(s.by, want[k].b.y))
            << "seed " << seed << " segment " << k;
        EXPECT_EQ(s.region, 0);
      }
      searched += cpu_searches;
      segments += int(want.size());
      cut += int(p.refined.size()) > int(want.size()) && cpu_searches;
      // The regions as the host packs them for one ring.
      vg::cuda::JoinPack jp;
      std::string why;
      ASSERT_TRUE(vg::cuda::pack_join(want, {e}, gray.size(), vg::JoinParams(), true, jp, why)) << why;
      ASSERT_EQ(jp.regions.size(), 2u);
      vg::cuda::MatchPack mp;
      vg::cuda::pack_match({}, {}, {e}, gray.size(), vg::MatchParams(), mp);
      ASSERT_EQ(mp.regions.size(), 2u);
      for (int k = 0; k < 2; ++k) {
        EXPECT_EQ(std::memcmp(&r.join_regions[k], &jp.regions[size_t(k)], sizeof(ops::JoinRegion)), 0) << k;
        EXPECT_EQ(std::memcmp(&r.match_regions[k], &mp.regions[size_t(k)], sizeof(ops::MatchRegion)), 0) << k;
      }
      // The second try: the Hough's lines before the outlines (here the
      // outlines' sides reversed stand in for them), in fill_patch_refined's order.
      if (cpu_searches) {
        std::vector<ops::RefinedSegment> lines(refined.begin(), refined.begin() + count);
        std::reverse(lines.begin(), lines.end());
        const int line_count = count;
        lines.resize(128);
        const Decided both = decide(fit, vg::cuda::patch_plan(p), refined, count, kCapacity, gray,
                                    outline.max_interior_roughness, &lines, line_count);
        vg::SegmentFinder::RingPatch two = p;
        two.refined.clear();
        for (int k = 0; k < line_count; ++k)
          if (lines[size_t(k)].ok) two.refined.emplace_back(lines[size_t(k)].x0, lines[size_t(k)].y0, lines[size_t(k)].x1, lines[size_t(k)].y1);
        two.refined.insert(two.refined.end(), p.refined.begin(), p.refined.end());
        std::vector<vg::SegmentFinder::RingPatch> twos{two};
        const std::vector<vg::Segment> want_both = unfiltered.segments_from_patches(gray, twos);
        ASSERT_EQ(both.out.segments, int(want_both.size())) << "seed " << seed;
        for (size_t k = 0; k < want_both.size(); ++k)
          EXPECT_TRUE(same_bits(both.segments[k].ax, want_both[k].a.x) && same_bits(both.segments[k].by, want_both[k].b.y))
              << "seed " << seed << " second try's segment " << k;
        EXPECT_EQ(decide(fit, vg::cuda::patch_plan(p), refined, count, kCapacity, gray, 0.07f, &lines, 129).out.ok, -1)
            << "the Hough's lines past their room";
      }
      // No answer from a failed refit, or from outlines that had no room.
      ops::RefitFitOut failed = fit;
      failed.ok = 0;
      EXPECT_EQ(decide(failed, vg::cuda::patch_plan(p), refined, count, kCapacity, gray, 0.07f).out.ok, 0);
      EXPECT_EQ(decide(fit, vg::cuda::patch_plan(p), refined, kCapacity + 1, kCapacity, gray, 0.07f).out.ok, -1);
      EXPECT_EQ(decide(fit, vg::cuda::patch_plan(p), refined, -1, kCapacity, gray, 0.07f).out.ok, -1);
    }
  }
  std::printf("decision grid: %d rings, %d searched (%d too rough, %d measured off the frame), %d segments, "
              "%d rings with sides off the frame\n",
              rings, searched, rough, off_frame, segments, cut);
  // The scenes reach every branch.
  EXPECT_GE(rings, 40);
  EXPECT_GE(rough, 10);
  EXPECT_GE(searched, 20);
  EXPECT_GE(segments, 100);
}
