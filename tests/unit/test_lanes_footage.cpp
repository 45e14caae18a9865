// The lane finder on real dash-camera footage: the Udacity CarND-LaneLines-P1
// stills and solidWhiteRight.mp4 (../shared/media/lanes/udacity-lanelines-p1;
// skipped when absent). The requirements are the issue's: both ego lines on
// every still; on the clip, both lines in >= 98% of frames, a radius over 1 km
// (or straight), |offset| < 0.5 m, the right line solid white and the left one
// dashed white in >= 95% of frames.
#include "vision/lane_finder.h"

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

namespace fs = std::filesystem;

namespace {

fs::path lanelines_folder() {
  const char* root = std::getenv("VGUIDE_SHARED_MEDIA");
  return fs::path(root ? root : "../shared/media") / "lanes" / "udacity-lanelines-p1";
}

vg::LaneFinder default_finder(cv::Size size) {
  std::string error;
  const auto warp = vg::warp_from_quad(size, vg::kDefaultLaneQuad, vg::kDefaultWarpLengthM,
                                       vg::kLaneWidthM, &error);
  EXPECT_TRUE(error.empty()) << error;
  return vg::LaneFinder(warp);
}

}  // namespace

TEST(LaneFootage, FindsBothEgoLinesOnEverySixStill) {
  const fs::path folder = lanelines_folder();
  if (!fs::is_directory(folder)) GTEST_SKIP() << folder << " is absent (set VGUIDE_SHARED_MEDIA)";
  // What each still shows: the left line's paint, and whether it is the solid one.
  struct Still { const char* name; vg::LaneColor left_color; bool left_solid; };
  const Still stills[] = {{"solidWhiteCurve", vg::LaneColor::White, false},
                          {"solidWhiteRight", vg::LaneColor::White, false},
                          {"solidYellowCurve", vg::LaneColor::Yellow, true},
                          {"solidYellowCurve2", vg::LaneColor::Yellow, true},
                          {"solidYellowLeft", vg::LaneColor::Yellow, true},
                          {"whiteCarLaneSwitch", vg::LaneColor::Yellow, true}};
  for (const Still& still : stills) {
    const char* name = still.name;
    const cv::Mat image = cv::imread((folder / (std::string(name) + ".jpg")).string());
    ASSERT_FALSE(image.empty()) << name;
    auto finder = default_finder(image.size());
    const auto lanes = finder.find(image);
    ASSERT_TRUE(lanes) << name << ": no lane";
    ASSERT_TRUE(lanes->left && lanes->right) << name << ": a line is missing";
    EXPECT_FALSE(lanes->held);
    // Both lines cross the bottom row where the ego lane's lines are: left
    // of the image centre and right of it, a lane width apart.
    const double width = lanes->right->fit_m.c - lanes->left->fit_m.c;
    EXPECT_NEAR(width, 3.7, 0.6) << name;
    EXPECT_LT(std::abs(*lanes->offset_m), 0.6) << name;
    std::printf("%-20s width %.2f m offset %+.2f m radius %s left %s %s (%.2f) right %s %s (%.2f)\n", name,
                width, *lanes->offset_m,
                lanes->radius_m ? std::to_string(*lanes->radius_m).c_str() : "straight",
                vg::lane_color_name(lanes->left->color), vg::lane_type_name(lanes->left->type),
                lanes->left->painted_fraction, vg::lane_color_name(lanes->right->color),
                vg::lane_type_name(lanes->right->type), lanes->right->painted_fraction);
    EXPECT_EQ(lanes->left->color, still.left_color) << name;
    EXPECT_EQ(lanes->right->color, vg::LaneColor::White) << name;
    EXPECT_EQ(lanes->left->type, still.left_solid ? vg::LaneType::Solid : vg::LaneType::Dashed) << name;
    EXPECT_EQ(lanes->right->type, still.left_solid ? vg::LaneType::Dashed : vg::LaneType::Solid) << name;
  }
}

TEST(LaneFootage, SolidWhiteRightClipMeetsTheIssueFigures) {
  const fs::path clip = lanelines_folder() / "solidWhiteRight.mp4";
  if (!fs::exists(clip)) GTEST_SKIP() << clip << " is absent (set VGUIDE_SHARED_MEDIA)";
  cv::VideoCapture capture(clip.string());
  ASSERT_TRUE(capture.isOpened()) << "OpenCV cannot decode " << clip;
  cv::Mat frame;
  int frames = 0, both = 0, radius_ok = 0, offset_ok = 0, right_solid_white = 0, left_dashed_white = 0;
  std::optional<vg::LaneFinder> finder;
  while (capture.read(frame)) {
    if (!finder) finder.emplace(default_finder(frame.size()));
    ++frames;
    const auto lanes = finder->find(frame);
    if (!lanes || !lanes->left || !lanes->right) {
      std::printf("frame %d: %s\n", frames - 1, lanes ? "one line" : "no lane");
      continue;
    }
    ++both;
    radius_ok += !lanes->radius_m || *lanes->radius_m > 1000;
    offset_ok += lanes->offset_m && std::abs(*lanes->offset_m) < 0.5;
    right_solid_white += lanes->right->type == vg::LaneType::Solid && lanes->right->color == vg::LaneColor::White;
    left_dashed_white += lanes->left->type == vg::LaneType::Dashed && lanes->left->color == vg::LaneColor::White;
    if (lanes->left->type != vg::LaneType::Dashed || lanes->right->type != vg::LaneType::Solid ||
        (lanes->radius_m && *lanes->radius_m < 1000))
      std::printf("frame %d: left %s %.2f right %s %.2f radius %.0f offset %.2f held %d\n", frames - 1,
                  vg::lane_type_name(lanes->left->type), lanes->left->painted_fraction,
                  vg::lane_type_name(lanes->right->type), lanes->right->painted_fraction,
                  lanes->radius_m.value_or(0), lanes->offset_m.value_or(0), lanes->held);
  }
  ASSERT_GT(frames, 200);
  std::printf("%d frames: both lines %d, radius > 1 km or straight %d, |offset| < 0.5 m %d, "
              "right solid white %d, left dashed white %d\n",
              frames, both, radius_ok, offset_ok, right_solid_white, left_dashed_white);
  EXPECT_GE(both, 0.98 * frames);
  EXPECT_GE(radius_ok, 0.98 * frames);
  EXPECT_GE(offset_ok, 0.98 * frames);
  EXPECT_GE(right_solid_white, 0.95 * frames);
  EXPECT_GE(left_dashed_white, 0.95 * frames);
}
