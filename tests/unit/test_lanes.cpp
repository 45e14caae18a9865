// The lane finder on generated roads with known truth (media/road), and its
// behaviour over frames: no lane where no paint is, held lanes flagged,
// metres per pixel from the warp, smoothing, steering hints.
#include "road/lane_score.h"
#include "road/road.h"
#include "vision/lane_finder.h"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

namespace {

constexpr double kNearM = 5, kFarM = 30;

vg::LaneFinder finder_for(const vgroad::RoadScene& scene, vg::LaneFinderOptions options = {}) {
  std::string error;
  const auto warp = vg::warp_from_camera(scene.size, scene.camera, kNearM, kFarM, scene.lane_width_m, &error);
  EXPECT_TRUE(error.empty()) << error;
  return vg::LaneFinder(warp, options);
}

}  // namespace

TEST(LaneWarp, MetresPerPixelComeFromTheWarpNotFromConstants) {
  const auto small = vg::warp_from_quad({960, 540}, vg::kDefaultLaneQuad, 20, 3.7);
  const auto large = vg::warp_from_quad({1280, 720}, vg::kDefaultLaneQuad, 20, 3.7);
  // The same road in both frame sizes: the same metres per bird's-eye pixel.
  EXPECT_DOUBLE_EQ(small.metres_per_px_x, 3.7 / small.lane_px);
  EXPECT_DOUBLE_EQ(small.metres_per_px_x, large.metres_per_px_x);
  EXPECT_NEAR(small.metres_per_px_y, 20.0 / (small.size.height - 1), 1e-12);
  // The quad's bottom corners land a lane width apart in metres.
  const cv::Point2f left = small.frame_to_birds_eye(small.source[0]), right = small.frame_to_birds_eye(small.source[3]);
  EXPECT_NEAR(small.x_metres(right.x) - small.x_metres(left.x), 3.7, 1e-3);
}

TEST(LaneWarp, QuadOutsideTheFrameIsRefusedWithAReason) {
  std::string error;
  vg::warp_from_quad({640, 360}, {cv::Point2f(-0.2f, 1), {0.4f, 0.6f}, {0.6f, 0.6f}, {1.2f, 1}}, 20, 3.7, &error);
  EXPECT_NE(error.find("outside"), std::string::npos) << error;
  vg::warp_from_quad({640, 360}, {cv::Point2f(0.4f, 0.6f), {0.1f, 1}, {0.9f, 1}, {0.6f, 0.6f}}, 20, 3.7, &error);
  EXPECT_NE(error.find("top above its bottom"), std::string::npos) << error;
}

TEST(LaneWarp, CameraProjectionAndBackProjectionAgree) {
  const vg::RoadCamera camera;
  const cv::Size frame(960, 540);
  const cv::Point2d pixel = camera.project(frame, 1.85, 12.0);
  double x = 0, z = 0;
  ASSERT_TRUE(camera.back_project(frame, pixel, x, z));
  EXPECT_NEAR(x, 1.85, 1e-9);
  EXPECT_NEAR(z, 12.0, 1e-9);
  EXPECT_FALSE(camera.back_project(frame, {480, 10}, x, z));  // the sky
}

// The first 60 roads of bench-lanes-quality's set (seed 7). Other seeds score
// 97.5-99.6% with 1-4% false and missed lanes: see tests/bench/README.md.
TEST(LaneFinder, GeneratedRoadsMeetTheIssueTargets) {
  vgroad::LaneScore score;
  for (const auto& scene : vgroad::road_set(60, 7)) {
    vgroad::RoadTruth truth;
    const cv::Mat image = vgroad::render_road(scene, kNearM, kFarM, &truth);
    auto finder = finder_for(scene);
    score.add(truth, finder.find(image));
  }
  std::printf("%s", score.summary().c_str());
  EXPECT_GE(score.accuracy(), 0.97);
  EXPECT_LE(score.false_lines, 0.02 * score.found_lines + 1);
  EXPECT_LE(score.missed_lines, 0.02 * score.truth_lines + 1);
  EXPECT_LE(vgroad::median(score.offset_errors_m), 0.05);
  EXPECT_LE(vgroad::median(score.radius_errors), 0.10);
  EXPECT_GE(score.colour_right, 0.98 * score.classified);
  EXPECT_GE(score.type_right, 0.98 * score.classified);
}

TEST(LaneFinder, BendAndOffsetHaveTheirSigns) {
  vgroad::RoadScene scene;
  scene.radius_m = 200;  // bends right
  scene.offset_m = 0.5;  // right of centre
  vgroad::RoadTruth truth;
  auto finder = finder_for(scene);
  const auto lanes = finder.find(vgroad::render_road(scene, kNearM, kFarM, &truth));
  ASSERT_TRUE(lanes && lanes->left && lanes->right);
  ASSERT_TRUE(lanes->radius_m);
  EXPECT_NEAR(*lanes->radius_m, truth.radius_m, 0.1 * truth.radius_m);
  EXPECT_GT(lanes->left->fit_m.a, 0);
  EXPECT_NEAR(*lanes->offset_m, truth.offset_m, 0.05);
  EXPECT_EQ(lanes->hint, vg::SteeringHint::Right);  // a 200 m bend: follow it
  EXPECT_EQ(lanes->left->color, vg::LaneColor::Yellow);
  EXPECT_EQ(lanes->left->type, vg::LaneType::Solid);
  EXPECT_EQ(lanes->right->type, vg::LaneType::Dashed);

  vgroad::RoadScene drifting;
  drifting.offset_m = 0.9;  // straight road, well right of centre: back left
  auto straight = finder_for(drifting);
  const auto back = straight.find(vgroad::render_road(drifting, kNearM, kFarM));
  ASSERT_TRUE(back && back->offset_m);
  // Straight: no radius, or one far beyond any bend the hint reacts to.
  EXPECT_TRUE(!back->radius_m || *back->radius_m > 2000) << *back->radius_m;
  EXPECT_EQ(back->hint, vg::SteeringHint::Left);
}

TEST(LaneFinder, NoPaintGivesNoLaneAndALostLaneIsHeldThenDropped) {
  vgroad::RoadScene scene;
  vg::LaneFinderOptions options;
  options.hold_frames = 3;
  auto finder = finder_for(scene, options);
  const cv::Mat blank(scene.size, CV_8UC3, cv::Scalar(92, 94, 98));
  EXPECT_FALSE(finder.find(blank)) << "an invented lane on an empty road";

  const cv::Mat road = vgroad::render_road(scene, kNearM, kFarM);
  const auto first = finder.find(road);
  ASSERT_TRUE(first && first->left && first->right);
  EXPECT_FALSE(first->held);
  for (int i = 1; i <= 3; ++i) {
    const auto held = finder.find(blank);
    ASSERT_TRUE(held) << "frame " << i << " of the hold";
    EXPECT_TRUE(held->held);
    EXPECT_LT(held->score, first->score);
    EXPECT_NEAR(held->left->fit_m.c, first->left->fit_m.c, 1e-9);
  }
  EXPECT_FALSE(finder.find(blank)) << "held past hold_frames";
}

TEST(LaneFinder, ImplausibleWidthIsRejected) {
  vgroad::RoadScene scene;
  scene.lane_width_m = 6.5;  // lines much further apart than any lane
  // The finder expects 3.7 m lanes (2.6 to 5 m accepted).
  vg::LaneFinder finder(vg::warp_from_camera(scene.size, scene.camera, kNearM, kFarM, 3.7));
  const auto lanes = finder.find(vgroad::render_road(scene, kNearM, kFarM));
  EXPECT_FALSE(lanes && lanes->left && lanes->right) << "a 6.5 m lane accepted";
}

TEST(LaneFinder, SmoothingDampsAJumpBetweenFrames) {
  vgroad::RoadScene scene;
  vg::LaneFinderOptions options;
  options.smoothing = 0.25;
  auto finder = finder_for(scene, options);
  const auto centred = finder.find(vgroad::render_road(scene, kNearM, kFarM));
  scene.offset_m = 0.4;
  const auto moved = finder.find(vgroad::render_road(scene, kNearM, kFarM));
  ASSERT_TRUE(centred && moved);
  // A quarter of the 0.4 m step shows in the first frame after it.
  EXPECT_NEAR(*moved->offset_m - *centred->offset_m, 0.25 * 0.4, 0.04);
}

// Stills of bench-lanes-quality's sets where one line has a dash or two in
// view and the rest in a shadow or on another pavement: its own quadratic
// swung off where it had no paint. It now takes the other line's shape.
TEST(LaneFinder, AWeakLineTakesTheOtherLinesShape) {
  const std::pair<uint32_t, size_t> stills[] = {{3, 72}, {3, 150}, {5, 37}, {7, 64}, {7, 76}};
  double with_sum = 0, without_sum = 0;
  for (const auto& [seed, index] : stills) {
    const vgroad::RoadScene scene = vgroad::road_set(200, seed)[index];  // as the benchmark draws it
    vgroad::RoadTruth truth;
    const cv::Mat image = vgroad::render_road(scene, 5, 30, &truth);
    vg::LaneFinderOptions own_fits;
    own_fits.weak_line_ratio = 0;
    auto with = finder_for(scene), without = finder_for(scene, own_fits);
    vgroad::LaneScore a, b;
    a.add(truth, with.find(image));
    b.add(truth, without.find(image));
    EXPECT_GE(a.accuracy(), 0.97) << "seed " << seed << " still " << index;
    EXPECT_EQ(a.false_lines, 0) << "seed " << seed << " still " << index;
    with_sum += a.accuracy();
    without_sum += b.accuracy();
  }
  // Each line fitted alone does worse on these: the rule is what fixes them.
  EXPECT_LT(without_sum, with_sum - 0.5);
}
