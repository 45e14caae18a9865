// Shared by the ring finder's grid and device tests: a rendered scene with
// its grey image and binarize's mask, and the detections the rest of the
// chain (segments, lines, pattern rules) finds on given rings.
#pragma once

#include "scene/scene.h"
#include "vision/landing_detector.h"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

namespace ringtest {

struct Binarized {
  vg::media::Scene scene;
  cv::Mat gray, mask;
};

inline Binarized binarized(const vg::media::SceneParams& p) {
  Binarized out;
  out.scene = vg::media::render_scene(p);
  cv::cvtColor(out.scene.image, out.gray, cv::COLOR_BGR2GRAY);
  vg::BinarizeResult b;
  vg::Binarizer().run(out.gray, b);
  out.mask = b.mask;
  return out;
}

inline std::vector<vg::Detection> detections_on(const cv::Mat& gray, const std::vector<vg::Ellipse>& rings) {
  const vg::SegmentFinder segments;
  const vg::LineJoiner joiner;
  const vg::PatternMatcher matcher;
  // No mask: the frame fallback whenever the rings match nothing, whatever the ink.
  const auto s = vg::find_segments(segments, joiner, matcher, gray, cv::Mat(), rings);
  const vg::JoinResult j = joiner.run(s, rings, gray);
  return matcher.run(j.lines, j.intersections, rings, gray);
}

// Whether a ring reaches past the frame's edge (a ring cut by it).
inline bool off_the_frame(const vg::Ellipse& e, cv::Size frame) {
  const float r = 0.5f * std::max(e.axes.width, e.axes.height);
  return e.center.x - r < 0.f || e.center.y - r < 0.f || e.center.x + r > float(frame.width) ||
         e.center.y + r > float(frame.height);
}

inline const vg::Ellipse* nearest(const std::vector<vg::Ellipse>& rings, cv::Point2f c) {
  const vg::Ellipse* best = nullptr;
  for (const vg::Ellipse& e : rings)
    if (!best || cv::norm(e.center - c) < cv::norm(best->center - c)) best = &e;
  return best;
}

// The ring nearest `cpu` in `rings` is it: centre within `centre_px`, mean
// radius within `radius_px`.
inline void expect_the_ring(const std::vector<vg::Ellipse>& rings, const vg::Ellipse& cpu, double centre_px,
                            uint32_t seed, float radius_px = 1.f) {
  const vg::Ellipse* g = nearest(rings, cpu.center);
  ASSERT_TRUE(g) << "seed " << seed;
  EXPECT_LT(cv::norm(g->center - cpu.center), centre_px) << "seed " << seed;
  EXPECT_NEAR(g->mean_radius(), cpu.mean_radius(), radius_px) << "seed " << seed;
}

// The same detections as the CPU's: as many, the same patterns, each
// centre within 2 px and heading within 15 degrees (a correct detection, by
// bench-landing-quality's rule); returns whether they are also the same to
// 0.25 px and 0.5 degrees. The GPU's rings are the filled regions' moments,
// not the contours' fits: the same rings to a tenth of a pixel, but a small
// ring's figure edges can fall otherwise in its patch, so the callers ask
// that nearly every frame, not every one, be the same to that.
inline bool same_detections(const std::vector<vg::Detection>& mine, const std::vector<vg::Detection>& cpu,
                            uint32_t seed) {
  EXPECT_EQ(mine.size(), cpu.size()) << "seed " << seed;
  if (mine.size() != cpu.size()) return false;
  bool same = true;
  for (size_t i = 0; i < cpu.size(); ++i) {
    EXPECT_EQ(mine[i].pattern, cpu[i].pattern) << "seed " << seed;
    const double off = cv::norm(mine[i].center - cpu[i].center);
    EXPECT_LT(off, 2.0) << "seed " << seed;
    same = same && mine[i].pattern == cpu[i].pattern && off < 0.25;
    EXPECT_EQ(bool(mine[i].heading_deg), bool(cpu[i].heading_deg)) << "seed " << seed;
    if (cpu[i].heading_deg && mine[i].heading_deg) {
      const float d = std::fmod(std::abs(*mine[i].heading_deg - *cpu[i].heading_deg), 360.f);
      EXPECT_LT(std::min(d, 360.f - d), 15.f) << "seed " << seed;
      same = same && std::min(d, 360.f - d) < 0.5f;
    }
  }
  return same;
}

}  // namespace ringtest
