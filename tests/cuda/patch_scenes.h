// Scenes for the ring patches' grid tests: a pad near the frame's middle,
// its size, rotation, tilt and blur changing with `seed`, on a grainy
// ground with distractors; and every ring patch the segment finder makes on
// it (vg::SegmentFinder::make_patch), for `visit(seed, patch)`; and the
// comparison of two searches' segments.
#pragma once

#include "scene/scene.h"
#include "vision/landing_detector.h"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace vg::test {

inline cv::Mat patch_scene_gray(uint32_t seed) {
  media::SceneParams p;
  p.pattern = seed % 2 ? Pattern::Triangles : Pattern::Cross;
  p.diameter_px = 25.f + 45.f * float(seed);
  p.center = cv::Point2f(305.2f + 4.f * float(seed), 238.4f);
  p.rotation_deg = 31.f * float(seed);
  p.tilt_deg = 6.f * float(seed % 7);
  p.noise_sigma = 3.f;
  p.blur_sigma = 0.4f * float(seed % 3);
  p.distractors = 3;
  p.seed = seed;
  cv::Mat gray;
  cv::cvtColor(media::render_scene(p).image, gray, cv::COLOR_BGR2GRAY);
  return gray;
}

template <class Visit>
void for_each_ring_patch(const LandingParams& params, uint32_t seeds, Visit visit) {
  const LandingDetector detector(params);
  const SegmentFinder finder(params.segments);
  for (uint32_t seed = 1; seed <= seeds; ++seed) {
    const cv::Mat gray = patch_scene_gray(seed);
    LandingResult r;
    detector.run(gray, r);
    for (auto& patch : finder.ring_patches(gray, r.ellipses)) {
      finder.make_patch(gray, patch);
      visit(seed, patch);
    }
  }
}

// The same segments, end for end and in order (call it inside
// ASSERT_NO_FATAL_FAILURE: a count that differs stops the test).
inline void expect_same_segments(const std::vector<Segment>& want, const std::vector<Segment>& got,
                                 const std::string& where) {
  ASSERT_EQ(want.size(), got.size()) << where;
  for (size_t k = 0; k < want.size(); ++k) {
    EXPECT_EQ(want[k].a, got[k].a) << where;
    EXPECT_EQ(want[k].b, got[k].b) << where;
  }
}

// The same segments in order, each end within `tolerance` px: for a GPU's
// refinement, whose double atan2, cos and sin may round otherwise than the
// CPU's (CUDA's are within 2 ulp).
inline void expect_close_segments(const std::vector<Segment>& want, const std::vector<Segment>& got,
                                  const std::string& where, float tolerance = 1e-3f) {
  ASSERT_EQ(want.size(), got.size()) << where;
  for (size_t k = 0; k < want.size(); ++k) {
    EXPECT_LE(cv::norm(want[k].a - got[k].a), tolerance) << where << " segment " << k;
    EXPECT_LE(cv::norm(want[k].b - got[k].b), tolerance) << where << " segment " << k;
    EXPECT_EQ(want[k].region, got[k].region) << where << " segment " << k;
  }
}

}  // namespace vg::test
