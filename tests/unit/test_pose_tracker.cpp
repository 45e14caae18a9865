// The target tracker: smoothing, prediction through losses, jump rejection,
// the search region.
#include "vision/target_tracker.h"

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include <cmath>

namespace {

vg::TrackMeasurement at(double x, double y, double z = 0) {
  vg::TrackMeasurement m;
  m.image = {x, y};
  m.radius_px = 30;
  if (z > 0) {
    vg::TargetPose p;
    p.position = {x / 100, y / 100, z};
    p.sigma = {0.01, 0.01, 0.05};
    m.pose = p;
  }
  return m;
}

TEST(TargetTracker, SmoothsNoiseOnAStillTarget) {
  vg::TargetTracker tracker({}, {640, 480});
  cv::RNG rng(3);
  double raw2 = 0, filtered2 = 0, raw_z2 = 0, filtered_z2 = 0;
  int n = 0;
  for (int i = 0; i < 300; ++i) {
    auto m = at(320 + rng.gaussian(0.5), 240 + rng.gaussian(0.5), 10);
    m.pose->position[2] += rng.gaussian(0.05);
    const auto& s = tracker.update(i / 30.0, &m);
    if (i < 30) continue;
    raw2 += std::pow(m.image.x - 320, 2);
    filtered2 += std::pow(s.image.x - 320, 2);
    raw_z2 += std::pow(m.pose->position[2] - 10, 2);
    filtered_z2 += std::pow((*s.position)[2] - 10, 2);
    ++n;
  }
  EXPECT_LT(std::sqrt(filtered2 / n), std::sqrt(raw2 / n) / 2);
  EXPECT_LT(std::sqrt(filtered_z2 / n), std::sqrt(raw_z2 / n) / 3);
}

TEST(TargetTracker, FollowsAManoeuvreAfterAStillSpell) {
  // Steady for two seconds (the process noise is the hovering level), then
  // the target moves off at 1 m/s (30 px/s on the image) after a short
  // acceleration: the track follows within half a second, keeps its id and
  // takes nearly every measurement.
  vg::TargetTracker tracker({}, {640, 480});
  cv::RNG rng(5);
  for (int i = 0; i < 60; ++i) {
    auto m = at(320 + rng.gaussian(0.3), 240 + rng.gaussian(0.3), 10);
    tracker.update(i / 30.0, &m);
  }
  const int id = tracker.state().id;
  double x = 320, v = 0;
  int rejected = 0;
  for (int i = 60; i < 120; ++i) {
    v = std::min(30.0, v + 6.0);  // px/s: 1 m/s reached in 5 frames
    x += v / 30.0;
    auto m = at(x + rng.gaussian(0.3), 240, 10);
    m.pose->position[0] = x / 100;
    const auto& s = tracker.update(i / 30.0, &m);
    rejected += s.rejected;
    if (i >= 75) {
      EXPECT_NEAR(s.image.x, x, 1.5) << "frame " << i;
      ASSERT_TRUE(s.position);
      EXPECT_NEAR((*s.position)[0], x / 100, 0.03) << "frame " << i;
    }
  }
  EXPECT_EQ(tracker.state().id, id);
  EXPECT_LE(rejected, 2);
}

TEST(TargetTracker, PredictsThroughAShortLossAndFlagsIt) {
  vg::TargetTracker tracker({}, {640, 480});
  for (int i = 0; i < 30; ++i) {
    const auto m = at(100 + 3 * i, 200, 5);
    tracker.update(i / 30.0, &m);
  }
  const auto& s = tracker.update(30 / 30.0, nullptr);
  EXPECT_TRUE(s.active);
  EXPECT_TRUE(s.predicted);
  EXPECT_NEAR(s.image.x, 190, 2.0);
  ASSERT_TRUE(s.position);
  EXPECT_TRUE(s.roi.contains(cv::Point(193, 200)));
  EXPECT_LT(s.roi.width, 200);
  const auto m = at(193, 200, 5);
  EXPECT_FALSE(tracker.update(31 / 30.0, &m).predicted);
}

TEST(TargetTracker, RejectsAJumpNoMotionExplains) {
  vg::TargetTracker tracker({}, {640, 480});
  for (int i = 0; i < 30; ++i) {
    const auto m = at(300, 200, 5);
    tracker.update(i / 30.0, &m);
  }
  const auto jump = at(500, 400, 5);
  const auto& s = tracker.update(1.0, &jump);
  EXPECT_TRUE(s.rejected);
  EXPECT_TRUE(s.predicted);
  EXPECT_NEAR(s.image.x, 300, 1.0);
  const int id = s.id;
  // Persisting elsewhere longer than a short loss: a new track there.
  for (int i = 1; i <= tracker.params().max_predicted + 1; ++i) tracker.update(1.0 + i / 30.0, &jump);
  EXPECT_NE(tracker.state().id, id);
  EXPECT_NEAR(tracker.state().image.x, 500, 1.0);
}

TEST(TargetTracker, DropsTheTrackAfterALongLoss) {
  vg::TargetTracker tracker({}, {640, 480});
  const auto m = at(300, 200);
  tracker.update(0, &m);
  for (int i = 1; i <= tracker.params().max_predicted + 1; ++i) tracker.update(i / 30.0, nullptr);
  EXPECT_FALSE(tracker.state().active);
}

TEST(TargetTracker, ChoosesTheCandidateNearThePrediction) {
  vg::TargetTracker tracker({}, {640, 480});
  for (int i = 0; i < 10; ++i) {
    const auto m = at(300, 200);
    tracker.update(i / 30.0, &m);
  }
  EXPECT_EQ(tracker.choose({at(500, 100), at(301, 200)}, 10 / 30.0), 1);
  EXPECT_EQ(tracker.choose({at(500, 100)}, 10 / 30.0), -1);
}

}  // namespace
