#include "landing_detector.h"

namespace vg {

std::vector<Segment> find_segments(const SegmentFinder& finder, const LineJoiner& joiner,
                                   const PatternMatcher& matcher, const cv::Mat& gray, const cv::Mat& mask,
                                   const std::vector<Ellipse>& ellipses, const FrameSearch& frame_search,
                                   const FrameGate& frame_gate, const SegmentFinder::PatchFunc& patches,
                                   const MatchDecision& decide, const std::vector<float>* roughness) {
  const SegmentScope scope = finder.params().scope;
  auto in_frame = [&] { return frame_search ? frame_search(gray) : finder.in_frame(gray); };
  if (scope == SegmentScope::Frame) return in_frame();
  std::vector<Segment> segments = finder.in_ellipses(gray, ellipses, patches, roughness);
  if (scope == SegmentScope::Ellipses) return segments;
  if (!ellipses.empty()) {
    if (decide) {
      if (decide(segments)) return segments;
    } else {
      const JoinResult joined = joiner.run(segments, ellipses, gray);
      if (!matcher.run(joined.lines, joined.intersections, ellipses, gray).empty()) return segments;
    }
  }
  if (!(frame_gate ? frame_gate() : finder.frame_search_wanted(mask))) return segments;
  std::vector<Segment> frame = in_frame();
  segments.insert(segments.end(), frame.begin(), frame.end());
  return segments;
}

LandingDetector::LandingDetector(LandingParams params)
    : params_(params),
      binarizer_(params.binarize),
      ellipses_(params.ellipses),
      segments_(params.segments),
      tracked_segments_([&] {
        SegmentParams p = params.segments;
        p.ring_hough = false;
        return p;
      }()),
      joiner_(params.join),
      matcher_(params.match) {}

void LandingDetector::run(const cv::Mat& gray, LandingResult& out) const {
  binarizer_.run(gray, out.binary);
  if (mask_rings_) {
    std::vector<Ellipse> rings = mask_rings_(out.binary.mask);
    SmallRingPockets pockets;
    if (int(rings.size()) < ellipses_.params().max_ellipses) pockets = ellipses_.small_ring_pockets(gray);
    out.ellipses = ellipses_.run_with_rings(std::move(rings), gray, pockets);
  } else {
    out.ellipses = ellipses_.run(out.binary.mask, gray);
  }
  // Every stage after the mask reads the frame's own grey image, as the
  // elements do: the blur is binarize's business.
  const SegmentScope scope = segments_.params().scope;
  out.segments = scope == SegmentScope::Frame ? segments_.in_frame(gray) : segments_.in_ellipses(gray, out.ellipses);
  out.joined = joiner_.run(out.segments, out.ellipses, gray);
  out.detections = matcher_.run(out.joined.lines, out.joined.intersections, out.ellipses, gray);
  // The frame fallback (find_segments' rule); the rings' own join and match
  // above are its decision, so they are not run twice.
  if (scope != SegmentScope::EllipsesThenFrame || !out.detections.empty() ||
      !segments_.frame_search_wanted(out.binary.mask))
    return;
  const std::vector<Segment> frame = segments_.in_frame(gray);
  out.segments.insert(out.segments.end(), frame.begin(), frame.end());
  out.joined = joiner_.run(out.segments, out.ellipses, gray);
  out.detections = matcher_.run(out.joined.lines, out.joined.intersections, out.ellipses, gray);
}

bool LandingDetector::run_tracked(const cv::Mat& gray, const Ellipse& predicted, LandingResult& out) const {
  binarizer_.run(gray, out.binary);
  const std::optional<Ellipse> ring = ellipses_.refit(out.binary.mask, predicted);
  if (!ring) return false;
  out.ellipses = {*ring};
  out.segments = tracked_segments_.in_ellipses(gray, out.ellipses);
  out.joined = joiner_.run(out.segments, out.ellipses, gray);
  out.detections = matcher_.run(out.joined.lines, out.joined.intersections, out.ellipses, gray);
  return !out.detections.empty();
}

}  // namespace vg
