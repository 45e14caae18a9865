// Shared by the ring finder's grid and device tests: a rendered scene with
// its grey image and binarize's mask, and the detections the rest of the
// chain (segments, lines, pattern rules) finds on given rings.
#pragma once

#include "scene/scene.h"
#include "vision/landing_detector.h"

#include <opencv2/imgproc.hpp>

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

}  // namespace ringtest
