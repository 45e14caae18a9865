// The whole line joiner on the device (cuda_join.h, kernels/line_ops.h):
// its inputs made from vision's types and its outputs made into
// vg::JoinResult, as the CPU's joiner returns it. Header only: for code that
// sees both, the element, the tests.
#pragma once

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "join_pack.h"
#include "vision/line_joiner.h"

namespace vg::cuda {

// False (with `why`) when the device does not take these segments: more
// than it keeps, or one of a region that is no ellipse's nor the frame's.
// `refine`: the lines are refined on a frame (JoinParams::refine, and a
// frame to refine on).
inline bool pack_join(const std::vector<Segment>& segments, const std::vector<Ellipse>& ellipses, cv::Size frame,
                      const JoinParams& p, bool refine, JoinPack& out, std::string& why) {
  if (segments.size() > size_t(cuda_ops::kMaxJoinSegments)) {
    why = std::to_string(segments.size()) + " segments, more than the device joins (" +
          std::to_string(cuda_ops::kMaxJoinSegments) + ")";
    return false;
  }
  const int frame_slot = int(ellipses.size());
  out.frame_slot = frame_slot;
  out.segments.clear();
  for (const Segment& s : segments) {
    int slot = s.region;
    if (s.region == kFrameRegion) {
      slot = frame_slot;
    } else if (s.region < 0 || s.region >= frame_slot) {
      why = "a segment of region " + std::to_string(s.region) + ", no ellipse's";
      return false;
    }
    out.segments.push_back({s.a.x, s.a.y, s.b.x, s.b.y, slot});
  }
  out.regions.clear();
  for (const Ellipse& e : ellipses) {
    const float th = e.angle_deg * float(CV_PI) / 180.f;  // as LineJoiner's intersection test
    out.regions.push_back({e.mean_radius(), e.center.x, e.center.y, e.axes.width, e.axes.height, std::cos(th),
                           std::sin(th), 1});
  }
  out.regions.push_back({0.5f * float(std::min(frame.width, frame.height)), 0.f, 0.f, 0.f, 0.f, 1.f, 0.f, 0});
  cuda_ops::JoinSettings& s = out.settings;
  s.cos_tol = std::cos(p.angle_tolerance_deg * float(CV_PI) / 180.f);
  s.sin_min = std::sin(p.min_intersection_angle_deg * float(CV_PI) / 180.f);
  s.distance_tolerance = p.distance_tolerance;
  s.min_distance_tolerance = p.min_distance_tolerance;
  s.extension = p.extension;
  s.extension_px = p.extension_px;
  s.width = frame.width;
  s.height = frame.height;
  s.refine = refine ? 1 : 0;
  s.segments = int(out.segments.size());
  s.regions = int(out.regions.size());
  return true;
}

// The joiner's answer from the device's: the live lines by index, each with
// its segments in order, and the intersections in the CPU's pairwise order
// (each angle from its |sin| as the CPU takes it). False, with `why`, when the
// device kept less than it found (more intersections than it keeps, or a
// line with more samples than it takes) or its answer does not hold
// together: that frame is the CPU's.
inline bool unpack_join(const JoinPack& pack, const JoinBack& back, JoinResult& out, std::string* why = nullptr) {
  const cuda_ops::JoinHeader& header = back.header;
  const int* seg_next = back.seg_next;
  const cuda_ops::JoinLine* lines = back.lines;
  const cuda_ops::JoinCrossing* crossings = back.crossings;
  out.lines.clear();
  out.intersections.clear();
  auto refuse = [&](const std::string& reason) {
    if (why) *why = reason;
    out.lines.clear();
    out.intersections.clear();
    return false;
  };
  const int n = pack.settings.segments;
  if (header.overflow)
    return refuse("a line with more edge samples than the device takes (" +
                  std::to_string(cuda_ops::kMaxLineSamples) + ")");
  if (header.crossings > cuda_ops::kMaxJoinCrossings)
    return refuse(std::to_string(header.crossings) + " intersections, more than the device keeps (" +
                  std::to_string(cuda_ops::kMaxJoinCrossings) + ")");
  if (header.lines < 0 || header.lines > n || header.crossings < 0)
    return refuse(std::to_string(header.lines) + " lines from " + std::to_string(n) + " segments");
  auto region_of = [&](int slot) { return slot == pack.frame_slot ? kFrameRegion : slot; };
  out.lines.resize(size_t(header.lines));
  for (int k = 0; k < header.lines; ++k) {
    const cuda_ops::JoinLine& l = lines[k];
    JoinedLine& j = out.lines[size_t(k)];
    j.point = {l.px, l.py};
    j.dir = {l.dx, l.dy};
    j.t0 = l.t0;
    j.t1 = l.t1;
    j.region = region_of(l.region);
    int i = l.head;
    for (; i >= 0 && i < n && j.segments.size() < size_t(n); i = seg_next[i]) j.segments.push_back(i);
    if (i != cuda_ops::kNoLine || j.segments.empty()) return refuse("a line's segment list does not hold together");
    if (l.region < 0 || l.region >= pack.settings.regions) return refuse("a line of no region");
  }
  std::vector<cuda_ops::JoinCrossing> sorted(crossings, crossings + header.crossings);
  std::sort(sorted.begin(), sorted.end(), [](const cuda_ops::JoinCrossing& x, const cuda_ops::JoinCrossing& y) {
    return x.a != y.a ? x.a < y.a : x.b < y.b;
  });
  for (const cuda_ops::JoinCrossing& c : sorted) {
    if (c.a < 0 || c.b <= c.a || c.b >= header.lines) return refuse("an intersection of lines the device did not give");
    const float angle = std::asin(std::min(1.f, c.sin_abs)) * 180.f / float(CV_PI);  // LineJoiner's
    out.intersections.push_back({{c.x, c.y}, c.a, c.b, region_of(c.region), angle});
  }
  return true;
}

}  // namespace vg::cuda
