// The pattern matcher's line rules on the device (kernels/match_ops.h): its
// inputs made from vision's types and its answers made into the CPU's
// detections, region by region (vg::line_rule_detections). Header only: for
// code that sees both, the element, the tests.
#pragma once

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "match_pack.h"
#include "vision/pattern_matcher.h"

namespace vg::cuda {

inline void pack_match(const std::vector<JoinedLine>& lines, const std::vector<Intersection>& intersections,
                       const std::vector<Ellipse>& ellipses, cv::Size frame, const MatchParams& p, MatchPack& out) {
  out.lines.clear();
  for (const JoinedLine& l : lines) out.lines.push_back({l.point.x, l.point.y, l.dir.x, l.dir.y, l.t0, l.t1, l.region});
  out.crossings.clear();
  for (const Intersection& x : intersections) out.crossings.push_back({x.point.x, x.point.y, x.line_a, x.line_b, x.region});
  // pattern_matcher.cpp's Normalizer, with the CPU's cos and sin.
  const float deg = float(CV_PI) / 180.f;
  out.regions.clear();
  for (size_t e = 0; e < ellipses.size(); ++e) {
    const Ellipse& el = ellipses[e];
    const float th = el.angle_deg * deg;
    out.regions.push_back({el.center.x, el.center.y, std::cos(th), std::sin(th), 0.5f * el.axes.width,
                           0.5f * el.axes.height, int(e)});
  }
  const float h = 0.5f * float(std::min(frame.width, frame.height));
  out.regions.push_back({0.5f * float(frame.width - 1), 0.5f * float(frame.height - 1), 1.f, 0.f, h, h, kFrameRegion});
  cuda_ops::MatchSettings& s = out.settings;
  s.cross = p.cross ? 1 : 0;
  s.triangles = p.triangles ? 1 : 0;
  s.center_tolerance = p.center_tolerance;
  s.min_score = p.min_score;
  s.frame_min_size = p.frame_min_size;
  s.min_contrast = p.min_contrast;
  s.width = frame.width;
  s.height = frame.height;
  s.lines = int(out.lines.size());
  s.crossings = int(out.crossings.size());
  s.regions = int(out.regions.size());
  s.sin8 = std::sin(8.f * deg);
  s.sin40 = std::sin(40.f * deg);
  s.sin18 = std::sin(18.f * deg);
  s.sin42 = std::sin(42.f * deg);
  s.deg = deg;
}

// Each region's detections from the device's answers (answers[k] for slot k).
inline std::vector<std::vector<Detection>> unpack_match(const MatchPack& pack,
                                                        const cuda_ops::MatchAnswer* answers) {
  std::vector<std::vector<Detection>> out(pack.regions.size());
  for (size_t r = 0; r < pack.regions.size(); ++r)
    for (int k = 0; k < std::min(answers[r].count, 2); ++k) {
      const cuda_ops::MatchFound& f = answers[r].found[k];
      Detection d;
      d.pattern = f.pattern == 1 ? Pattern::Triangles : Pattern::Cross;
      d.center = {f.x, f.y};
      if (f.has_heading) d.heading_deg = f.heading_deg;
      d.region = pack.regions[r].region;
      d.score = f.score;
      d.intersections.assign(f.ix, f.ix + std::clamp(f.ix_count, 0, 4));
      out[r].push_back(d);
    }
  return out;
}

}  // namespace vg::cuda
