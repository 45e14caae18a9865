// The segment stage's fallback decision, handed on to the stages after it.
//
// vgsegmentfinder (scope ellipses-then-frame) asks whether the rings'
// segments match a pattern before it searches the whole frame: it joins them
// and matches the lines with vg::LineJoiner's and vg::PatternMatcher's
// default settings, the lines as the analysis meta gives them back. When the
// segments it then puts on the meta are those it decided on (the rings
// matched, or the frame search was not wanted), it leaves that join and those
// detections on the buffer (a meta of its own, not part of the public API).
// vglinejoiner takes the join instead of making it again when its settings
// are the decision's and the meta holds exactly the ellipses and segments it
// joined; vgpatternmatcher takes the detections when its settings are the
// decision's and the meta's lines and intersections are exactly the
// decision's. On a CUDA chain that is no work on the GPU and no wait.
//
// The decision was made on the frame's pixels as the segment stage saw them:
// a transform that changes the pixels drops it (a colour conversion, a
// scale: the meta's tags; a vguide stage that draws on the frame, vgoverlay
// or vgundistort: GstVgAnalyzer's writes_pixels), a copy keeps it. An
// element from elsewhere that draws on the frame in place between the
// segment stage and the joiner (which vguide's own device gray meta does
// not survive either) leaves it: put such an element after the matcher, or
// set share-decision=false.
//
// On a CUDA chain a taken frame carries the CPU's join and detections (the
// decision is the CPU's), or on a tracked frame whose first try
// vgcudasegmentfinder decided on the GPU the CUDA joiner's and rules'
// (cuda/cuda_decision.h): the CUDA joiner's lines are the CPU's within
// 0.02 px, its detections within the tolerance, so either answer
// stands.
#pragma once

#include <gst/gst.h>

#include "vgcommon.h"
#include "vision/line_joiner.h"
#include "vision/pattern_matcher.h"

#include <memory>
#include <vector>

namespace vgst {

struct StageDecision {
  vg::JoinParams join;    // the settings it was made with
  vg::MatchParams match;
  std::vector<vg::Ellipse> ellipses;   // what it joined, as read from the meta
  std::vector<vg::Segment> segments;
  vg::JoinResult joined;               // vg::LineJoiner's answer
  std::vector<vg::JoinedLine> lines;   // its lines as the meta gives them back (JoinedLine::from_ends)
  std::vector<vg::Detection> detections;  // vg::PatternMatcher's, of `lines`
};

// Joins `segments` in `upstream.ellipses` on `gray` and matches the lines,
// with the default settings.
std::shared_ptr<const StageDecision> decide(const Analysis& upstream, const std::vector<vg::Segment>& segments,
                                            const cv::Mat& gray);

// Leaves `decision` on `buffer` (replacing one there).
void attach_decision(GstBuffer* buffer, std::shared_ptr<const StageDecision> decision);
// The decision on `buffer`, or null.
std::shared_ptr<const StageDecision> decision_on(GstBuffer* buffer);
// Removes the decision from `buffer` (writable), if there is one.
void drop_decision(GstBuffer* buffer);

// The decision to take for a joiner with `params` whose meta reads as
// `upstream` (no lines yet), or null.
std::shared_ptr<const StageDecision> join_to_take(GstBuffer* buffer, const Analysis& upstream,
                                                  const vg::JoinParams& params);
// The decision to take for a matcher with `params` whose meta reads as
// `upstream`, or null.
std::shared_ptr<const StageDecision> detections_to_take(GstBuffer* buffer, const Analysis& upstream,
                                                        const vg::MatchParams& params);

}  // namespace vgst
