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

// Each region's detections from the device's answers (answers[k] for slot
// k). False, with `why` (and `out` empty), when an answer does not hold
// together: a count, pattern or intersection the device cannot have given,
// or a centre or score that is not a number.
// `crossings`: the intersections the rules were given, when not pack's (the
// joiner's, read on the device: CudaLineRules::run_joined); -1: pack's.
inline bool unpack_match(const MatchPack& pack, const cuda_ops::MatchAnswer* answers,
                         std::vector<std::vector<Detection>>& out, std::string* why = nullptr, int crossings = -1) {
  out.assign(pack.regions.size(), {});
  auto refuse = [&](const std::string& reason) {
    if (why) *why = reason;
    out.clear();
    return false;
  };
  if (crossings < 0) crossings = int(pack.crossings.size());
  for (size_t r = 0; r < pack.regions.size(); ++r) {
    if (answers[r].count < 0 || answers[r].count > 2) return refuse("a region with " + std::to_string(answers[r].count) + " answers");
    for (int k = 0; k < answers[r].count; ++k) {
      const cuda_ops::MatchFound& f = answers[r].found[k];
      if ((f.pattern != 0 && f.pattern != 1) || f.ix_count < 1 || f.ix_count > 4 || !std::isfinite(f.x) ||
          !std::isfinite(f.y) || !std::isfinite(f.score) || (f.has_heading && !std::isfinite(f.heading_deg)))
        return refuse("a detection that does not hold together");
      for (int i = 0; i < f.ix_count; ++i)
        if (f.ix[i] < 0 || f.ix[i] >= crossings) return refuse("a detection of an intersection the device was not given");
      Detection d;
      d.pattern = f.pattern == 1 ? Pattern::Triangles : Pattern::Cross;
      d.center = {f.x, f.y};
      if (f.has_heading) d.heading_deg = f.heading_deg;
      d.region = pack.regions[r].region;
      d.score = f.score;
      d.intersections.assign(f.ix, f.ix + f.ix_count);
      out[r].push_back(d);
    }
  }
  return true;
}

}  // namespace vg::cuda
