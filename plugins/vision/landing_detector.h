// The five stages in order, with the frame fallback, for tools and benchmarks
// that want the whole chain without GStreamer.
#pragma once

#include "binarize.h"
#include "ellipse_finder.h"
#include "line_joiner.h"
#include "pattern_matcher.h"
#include "segment_finder.h"

#include <functional>

namespace vg {

// Segments for the finder's scope. With EllipsesThenFrame the whole frame is
// searched too when there is no ellipse, or when the ellipses' segments match
// no pattern (that needs the joiner and the matcher, which are cheap), and
// the binary mask holds an ink region as large as a close-range figure's
// (SegmentFinder::frame_search_wanted; an empty mask: always).
// `frame_search`, when given, stands in for finder.in_frame (another device's edges);
// `patches`, for the rings' search's per-pixel work (SegmentFinder::PatchFunc);
// `frame_gate`, when given, for finder.frame_search_wanted(mask) (asked only
// when the rings matched nothing: another device's ink extent, or a mask
// read only then); `decide`, when given, for the joiner's and the matcher's
// answer to whether the rings' segments match a pattern (the elements ask it
// on the lines as the analysis meta gives them back, and keep the answer);
// `roughness`, when given, the rings' interior roughness as another device
// measured it (SegmentFinder::ring_patches).
using FrameSearch = std::function<std::vector<Segment>(const cv::Mat& gray)>;
using FrameGate = std::function<bool()>;
using MatchDecision = std::function<bool(const std::vector<Segment>& segments)>;
std::vector<Segment> find_segments(const SegmentFinder& finder, const LineJoiner& joiner,
                                   const PatternMatcher& matcher, const cv::Mat& gray, const cv::Mat& mask,
                                   const std::vector<Ellipse>& ellipses, const FrameSearch& frame_search = {},
                                   const FrameGate& frame_gate = {}, const SegmentFinder::PatchFunc& patches = {},
                                   const MatchDecision& decide = {}, const std::vector<float>* roughness = nullptr);

struct LandingParams {
  BinarizeParams binarize;
  EllipseParams ellipses;
  SegmentParams segments;
  JoinParams join;
  MatchParams match;
};

struct LandingResult {
  BinarizeResult binary;
  std::vector<Ellipse> ellipses;
  std::vector<Segment> segments;
  JoinResult joined;
  std::vector<Detection> detections;
};

class LandingDetector {
 public:
  explicit LandingDetector(LandingParams params = {});
  const LandingParams& params() const { return params_; }
  void run(const cv::Mat& gray, LandingResult& out) const;
  // A tracked frame: the ring refitted where the tracker expects it
  // (EllipseFinder::refit), its figure's sides from the ink outlines alone,
  // joined and matched. False (and `out` undefined) when that finds nothing:
  // then run() searches as usual.
  bool run_tracked(const cv::Mat& gray, const Ellipse& predicted, LandingResult& out) const;
  // The mask's rings made elsewhere (EllipseFinder::mask_rings' stand-in:
  // another device's, or a model of it, as bench-landing-quality
  // --cuda-rings runs vgcudaellipsefinder's on the CPU); run() then adds the
  // small rings to them (EllipseFinder::run_with_rings). Empty: the finder's.
  using MaskRings = std::function<std::vector<Ellipse>(const cv::Mat& mask)>;
  void set_mask_rings(MaskRings rings) { mask_rings_ = std::move(rings); }

 private:
  LandingParams params_;
  Binarizer binarizer_;
  EllipseFinder ellipses_;
  SegmentFinder segments_;
  SegmentFinder tracked_segments_;  // the same, without Hough in the ring
  LineJoiner joiner_;
  PatternMatcher matcher_;
  MaskRings mask_rings_;
};

}  // namespace vg
