// The rings' search and the decision on its segments read the frame only
// inside each ring's read box (vg::ring_read_box): vgcudasegmentfinder copies
// only that window of a tracked frame's gray down from the GPU, so a read
// past it would see another frame's pixels. Here every scene is searched
// twice, on its gray and on the gray with everything outside the rings'
// boxes blanked (black, then white): the segments, the joined lines and the
// detections must be the same, to the bit.
#include "scene/scene.h"
#include "vision/landing_detector.h"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <cstring>

namespace {

using namespace vg;

struct Answer {
  std::vector<Segment> segments;
  JoinResult joined;
  std::vector<Detection> detections;
};

// vgsegmentfinder's decision on the rings (vgst::decide): the segments,
// joined, and the lines as the meta gives them back matched.
Answer decide(const SegmentFinder& finder, const cv::Mat& gray, const std::vector<Ellipse>& rings) {
  Answer a;
  a.segments = finder.in_ellipses(gray, rings);
  a.joined = LineJoiner().run(a.segments, rings, gray);
  std::vector<JoinedLine> lines;
  for (const JoinedLine& l : a.joined.lines) lines.push_back(JoinedLine::from_ends(l.end0(), l.end1(), l.region));
  a.detections = PatternMatcher().run(lines, a.joined.intersections, rings, gray);
  return a;
}

bool same_point(cv::Point2f a, cv::Point2f b) { return std::memcmp(&a, &b, sizeof a) == 0; }

void expect_same(const Answer& want, const Answer& got, const std::string& what) {
  ASSERT_EQ(want.segments.size(), got.segments.size()) << what;
  for (size_t i = 0; i < want.segments.size(); ++i)
    EXPECT_TRUE(same_point(want.segments[i].a, got.segments[i].a) && same_point(want.segments[i].b, got.segments[i].b))
        << what << ": segment " << i;
  ASSERT_EQ(want.joined.lines.size(), got.joined.lines.size()) << what;
  for (size_t i = 0; i < want.joined.lines.size(); ++i)
    EXPECT_TRUE(same_point(want.joined.lines[i].end0(), got.joined.lines[i].end0()) &&
                same_point(want.joined.lines[i].end1(), got.joined.lines[i].end1()))
        << what << ": line " << i;
  ASSERT_EQ(want.joined.intersections.size(), got.joined.intersections.size()) << what;
  ASSERT_EQ(want.detections.size(), got.detections.size()) << what;
  for (size_t i = 0; i < want.detections.size(); ++i) {
    EXPECT_TRUE(same_point(want.detections[i].center, got.detections[i].center)) << what << ": detection " << i;
    EXPECT_EQ(want.detections[i].heading_deg, got.detections[i].heading_deg) << what << ": detection " << i;
    EXPECT_EQ(want.detections[i].score, got.detections[i].score) << what << ": detection " << i;
  }
}

// The gray with everything outside the rings' read boxes set to `level`.
cv::Mat blanked(const cv::Mat& gray, const std::vector<Ellipse>& rings, uint8_t level) {
  cv::Mat keep = cv::Mat::zeros(gray.size(), CV_8U);
  for (const Ellipse& e : rings) keep(ring_read_box(e, gray.size())).setTo(255);
  cv::Mat out(gray.size(), CV_8U, cv::Scalar(level));
  gray.copyTo(out, keep);
  return out;
}

void check_scenes(cv::Size frame, int count, int& rings_seen, int& detected) {
  const Binarizer binarizer;
  const EllipseFinder ellipses;
  SegmentParams outline;
  outline.ring_hough = false;
  const SegmentFinder finders[] = {SegmentFinder(), SegmentFinder(outline)};  // untracked; tracked's first try
  const std::vector<media::SceneParams> scenes = media::make_benchmark_set(11, count, frame);
  for (size_t k = 0; k < scenes.size(); ++k) {
    const media::Scene scene = media::render_scene(scenes[k]);
    cv::Mat gray;
    cv::cvtColor(scene.image, gray, cv::COLOR_BGR2GRAY);
    BinarizeResult binary;
    binarizer.run(gray, binary);
    std::vector<Ellipse> rings = ellipses.run(binary.mask, gray);
    if (rings.empty()) continue;
    // A tracked frame's ring is the refit's.
    if (const std::optional<Ellipse> refit = ellipses.refit(binary.mask, rings[0])) rings.push_back(*refit);
    ++rings_seen;
    for (const SegmentFinder& finder : finders) {
      const Answer want = decide(finder, gray, rings);
      detected += want.detections.empty() ? 0 : 1;
      for (uint8_t level : {uint8_t(0), uint8_t(255)}) {
        const std::string what = "scene " + std::to_string(k) + " at " + std::to_string(frame.width) + "x" +
                                 std::to_string(frame.height) + (finder.params().ring_hough ? "" : ", outlines only") +
                                 ", blanked to " + std::to_string(level);
        expect_same(want, decide(finder, blanked(gray, rings, level), rings), what);
      }
    }
  }
}

TEST(RingReads, TheRingsSearchAndDecisionReadNothingOutsideTheRingsReadBoxes) {
  int rings_seen = 0, detected = 0;
  check_scenes({640, 480}, 120, rings_seen, detected);
  check_scenes({1280, 720}, 60, rings_seen, detected);
  std::printf("ring reads: %d scenes with rings, %d decisions with a detection\n", rings_seen, detected);
  // The check means something only where rings were searched and matched.
  EXPECT_GE(rings_seen, 120);
  EXPECT_GE(detected, 120);
}

TEST(RingReads, TheBoxIsTheRingGrownAndClippedToTheFrame) {
  Ellipse e;
  e.center = {100.f, 50.f};
  e.axes = {40.f, 20.f};
  const cv::Rect box = ring_read_box(e, {640, 480});
  // 1.5 of the larger semi-axis (20 px) and 8 px: 38 px either way.
  EXPECT_EQ(box, cv::Rect(cv::Point(62, 12), cv::Point(139, 89)));
  e.center = {5.f, 470.f};
  EXPECT_EQ(ring_read_box(e, {640, 480}), cv::Rect(cv::Point(0, 432), cv::Point(44, 480)));
}

}  // namespace

TEST(RingReads, TheBoxBoundsOnlySettingsWhosePatchesReachNoFurtherThanTheDefaults) {
  EXPECT_TRUE(SegmentFinder().reads_within_ring_read_boxes());
  SegmentParams p;
  p.ring_hough = false;
  p.region_radius = 0.6f;
  p.normalized_radius = 96;
  EXPECT_TRUE(SegmentFinder(p).reads_within_ring_read_boxes()) << "a smaller region";
  p = SegmentParams();
  p.region_radius = 1.f;
  EXPECT_FALSE(SegmentFinder(p).reads_within_ring_read_boxes()) << "the whole ring searched";
  p = SegmentParams();
  p.normalized_radius = 16;  // the patch's 2 px margin a larger part of it
  EXPECT_FALSE(SegmentFinder(p).reads_within_ring_read_boxes());
}
