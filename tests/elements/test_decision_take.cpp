// When a joiner or a matcher may take the segment stage's decision
// (plugins/elements/vgdecision.h): exactly when what the meta holds is what
// the decision was made on, with the same settings. Through a real analysis
// meta (vganalysis.cpp, the meta library), without the plugin.
#include "vgdecision.h"

#include "scene/scene.h"
#include "vision/binarize.h"
#include "vision/ellipse_finder.h"
#include "vision/line_joiner.h"
#include "vision/pattern_matcher.h"
#include "vision/segment_finder.h"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

namespace {

struct Frame {
  cv::Mat gray;
  std::vector<vg::Ellipse> ellipses;
  std::vector<vg::Segment> segments;
};

Frame pad_frame(vg::Pattern pattern, float rotation) {
  vg::media::SceneParams p;
  p.pattern = pattern;
  p.diameter_px = 160.f;
  p.rotation_deg = rotation;
  p.noise_sigma = 3.f;
  Frame f;
  cv::cvtColor(vg::media::render_scene(p).image, f.gray, cv::COLOR_BGR2GRAY);
  vg::BinarizeResult binary;
  vg::Binarizer().run(f.gray, binary);
  f.ellipses = vg::EllipseFinder().run(binary.mask, f.gray);
  f.segments = vg::SegmentFinder().in_ellipses(f.gray, f.ellipses);
  return f;
}

struct BufferDeleter {
  void operator()(GstBuffer* b) const { gst_buffer_unref(b); }
};
using BufferPtr = std::unique_ptr<GstBuffer, BufferDeleter>;

// A buffer whose meta holds the frame's ellipses and segments, as the
// stages before the joiner leave it.
BufferPtr buffer_with(const Frame& f, const std::vector<vg::Segment>& segments) {
  BufferPtr b(gst_buffer_new());
  VgAnalysisMeta* meta = vg_analysis_meta_get_or_add(b.get());
  vgst::add_ellipses(meta, f.ellipses);
  vgst::add_segments(meta, vgst::read_analysis(meta), segments);
  return b;
}

vgst::Analysis analysis_of(GstBuffer* b) { return vgst::read_analysis(gst_buffer_get_vg_analysis_meta(b)); }

class DecisionTake : public ::testing::TestWithParam<vg::Pattern> {
 protected:
  void SetUp() override {
    gst_init(nullptr, nullptr);
    f = pad_frame(GetParam(), GetParam() == vg::Pattern::Cross ? 20.f : 110.f);
    ASSERT_EQ(f.ellipses.size(), 1u);
    ASSERT_GT(f.segments.size(), 4u);
    buffer = buffer_with(f, f.segments);
    const vgst::Analysis upstream = analysis_of(buffer.get());
    decision = vgst::decide(upstream, upstream.segments, f.gray);
    ASSERT_EQ(decision->detections.size(), 1u) << "the pad";
    vgst::attach_decision(buffer.get(), decision);
  }
  Frame f;
  BufferPtr buffer;
  std::shared_ptr<const vgst::StageDecision> decision;
};

TEST_P(DecisionTake, AJoinerWithItsSettingsTakesItsJoinOfExactlyTheseSegments) {
  const vgst::Analysis upstream = analysis_of(buffer.get());
  EXPECT_EQ(vgst::join_to_take(buffer.get(), upstream, vg::JoinParams{}), decision);
  // What it takes is what a joiner makes of the meta's segments.
  const vg::JoinResult own = vg::LineJoiner().run(upstream.segments, upstream.ellipses, f.gray);
  ASSERT_EQ(own.lines.size(), decision->joined.lines.size());
  for (size_t i = 0; i < own.lines.size(); ++i) {
    EXPECT_EQ(own.lines[i].end0(), decision->joined.lines[i].end0()) << i;
    EXPECT_EQ(own.lines[i].end1(), decision->joined.lines[i].end1()) << i;
  }
  ASSERT_EQ(own.intersections.size(), decision->joined.intersections.size());

  vg::JoinParams other;
  other.angle_tolerance_deg = 6.f;
  EXPECT_EQ(vgst::join_to_take(buffer.get(), upstream, other), nullptr) << "other settings";
  other = {};
  other.refine = false;
  EXPECT_EQ(vgst::join_to_take(buffer.get(), upstream, other), nullptr) << "other settings";

  // One segment more, one fewer, one moved, the ring moved: not these segments.
  std::vector<vg::Segment> more = f.segments;
  more.push_back({{10.f, 10.f}, {40.f, 10.f}, vg::kFrameRegion});
  std::vector<vg::Segment> fewer(f.segments.begin(), f.segments.end() - 1);
  std::vector<vg::Segment> moved = f.segments;
  moved[2].a.x += 0.25f;
  for (const auto& segments : {more, fewer, moved}) {
    BufferPtr b = buffer_with(f, segments);
    vgst::attach_decision(b.get(), decision);
    EXPECT_EQ(vgst::join_to_take(b.get(), analysis_of(b.get()), vg::JoinParams{}), nullptr) << segments.size();
  }
  Frame ring_moved = f;
  ring_moved.ellipses[0].axes.width += 0.5f;
  BufferPtr b = buffer_with(ring_moved, f.segments);
  vgst::attach_decision(b.get(), decision);
  EXPECT_EQ(vgst::join_to_take(b.get(), analysis_of(b.get()), vg::JoinParams{}), nullptr) << "another ring";

  // Lines on the meta already: the join would be added after them.
  vgst::add_joined(gst_buffer_get_vg_analysis_meta(buffer.get()), upstream, decision->joined);
  EXPECT_EQ(vgst::join_to_take(buffer.get(), analysis_of(buffer.get()), vg::JoinParams{}), nullptr) << "lines there";
}

TEST_P(DecisionTake, AMatcherWithItsSettingsTakesItsDetectionsOfExactlyTheseLines) {
  VgAnalysisMeta* meta = gst_buffer_get_vg_analysis_meta(buffer.get());
  vgst::add_joined(meta, analysis_of(buffer.get()), decision->joined);
  const vgst::Analysis upstream = analysis_of(buffer.get());
  EXPECT_EQ(vgst::detections_to_take(buffer.get(), upstream, vg::MatchParams{}), decision);
  // What it takes is what a matcher finds on the meta's lines, to the bit.
  const std::vector<vg::Detection> own =
      vg::PatternMatcher().run(upstream.lines, upstream.intersections, upstream.ellipses, f.gray);
  ASSERT_EQ(own.size(), decision->detections.size());
  for (size_t i = 0; i < own.size(); ++i) {
    EXPECT_EQ(own[i].center, decision->detections[i].center);
    EXPECT_EQ(own[i].score, decision->detections[i].score);
    EXPECT_EQ(own[i].heading_deg, decision->detections[i].heading_deg);
    EXPECT_EQ(own[i].intersections, decision->detections[i].intersections);
  }

  vg::MatchParams other;
  other.min_score = 0.6f;
  EXPECT_EQ(vgst::detections_to_take(buffer.get(), upstream, other), nullptr) << "other settings";
  other = {};
  other.triangles = false;
  EXPECT_EQ(vgst::detections_to_take(buffer.get(), upstream, other), nullptr) << "other settings";

  // Another joiner's lines (one end moved a quarter pixel), or one line fewer.
  for (int change = 0; change < 2; ++change) {
    vg::JoinResult joined = decision->joined;
    if (change == 0) joined.lines[1].t1 += 0.25f;
    else joined.lines.pop_back();
    BufferPtr b = buffer_with(f, f.segments);
    vgst::add_joined(gst_buffer_get_vg_analysis_meta(b.get()), analysis_of(b.get()), joined);
    vgst::attach_decision(b.get(), decision);
    EXPECT_EQ(vgst::detections_to_take(b.get(), analysis_of(b.get()), vg::MatchParams{}), nullptr) << change;
  }
}

TEST_P(DecisionTake, ACopyKeepsItAndADropRemovesIt) {
  BufferPtr copy(gst_buffer_copy(buffer.get()));
  EXPECT_EQ(vgst::decision_on(copy.get()), decision);
  EXPECT_EQ(vgst::join_to_take(copy.get(), analysis_of(copy.get()), vg::JoinParams{}), decision);
  vgst::drop_decision(copy.get());
  EXPECT_EQ(vgst::decision_on(copy.get()), nullptr);
  EXPECT_EQ(vgst::decision_on(buffer.get()), decision) << "the original keeps its own";
  // Attached again, it replaces the one there.
  auto other = std::make_shared<vgst::StageDecision>(*decision);
  vgst::attach_decision(buffer.get(), other);
  EXPECT_EQ(vgst::decision_on(buffer.get()), other);
}

INSTANTIATE_TEST_SUITE_P(Patterns, DecisionTake, ::testing::Values(vg::Pattern::Cross, vg::Pattern::Triangles));

}  // namespace
