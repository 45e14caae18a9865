// Far rings: pads a few tens of pixels across, whose figure is found by
// comparison with the drawing in the ring's frame (figure_template.h).
#include "scene/scene.h"
#include "vision/figure_template.h"
#include "vision/landing_detector.h"
#include "vision/pattern_matcher.h"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <cmath>

namespace {

using vg::Pattern;
using vg::media::SceneParams;

SceneParams far_scene(Pattern pattern, float diameter, float rotation, float tilt) {
  SceneParams p;
  p.pattern = pattern;
  p.diameter_px = diameter;
  p.rotation_deg = rotation;
  p.tilt_deg = tilt;
  p.tilt_axis_deg = 30.f;
  p.center = {301.3f, 222.6f};
  p.background = vg::media::Background::Asphalt;
  return p;
}

cv::Mat gray_of(const SceneParams& p) {
  cv::Mat gray;
  cv::cvtColor(vg::media::render_scene(p).image, gray, cv::COLOR_BGR2GRAY);
  return gray;
}

float heading_error(float a, float b) {
  const float d = std::abs(a - b);
  return std::min(d, 360.f - d);
}

TEST(FarRings, FindsTrianglesHeadingOnAThirtyPixelPad) {
  for (float rotation : {0.f, 75.f, 160.f, 290.f}) {
    const SceneParams p = far_scene(Pattern::Triangles, 30.f, rotation, 20.f);
    const vg::media::SceneTruth truth = vg::media::scene_truth(p);
    vg::LandingDetector detector;
    vg::LandingResult result;
    detector.run(gray_of(p), result);
    ASSERT_EQ(result.detections.size(), 1u) << "rotation " << rotation;
    const vg::Detection& d = result.detections[0];
    EXPECT_EQ(d.pattern, Pattern::Triangles);
    EXPECT_LE(cv::norm(d.center - truth.center), 1.0) << "rotation " << rotation;
    ASSERT_TRUE(d.heading_deg.has_value());
    EXPECT_LE(heading_error(*d.heading_deg, *truth.heading_deg), 4.f) << "rotation " << rotation;
  }
}

TEST(FarRings, FindsTheCrossOnATwentyFourPixelPad) {
  const SceneParams p = far_scene(Pattern::Cross, 24.f, 10.f, 30.f);
  const vg::media::SceneTruth truth = vg::media::scene_truth(p);
  vg::LandingDetector detector;
  vg::LandingResult result;
  detector.run(gray_of(p), result);
  ASSERT_EQ(result.detections.size(), 1u);
  EXPECT_EQ(result.detections[0].pattern, Pattern::Cross);
  EXPECT_LE(cv::norm(result.detections[0].center - truth.center), 1.0);
  EXPECT_FALSE(result.detections[0].heading_deg.has_value());
}

TEST(FarRings, ARingWithNothingInsideMatchesNoFigure) {
  cv::Mat gray(120, 120, CV_8U, cv::Scalar(220));
  cv::circle(gray, {60, 60}, 14, cv::Scalar(30), 2, cv::LINE_AA);
  vg::Ellipse ring;
  ring.center = {60.f, 60.f};
  ring.axes = {30.f, 30.f};
  const auto m = vg::match_figure(gray, ring, true, true, 40.f);
  EXPECT_TRUE(!m || m->correlation < vg::MatchParams{}.min_correlation)
      << "correlation " << (m ? m->correlation : 0.f);
}

TEST(FarRings, APlusSignInARingIsNoTrianglesPattern) {
  cv::Mat gray(120, 120, CV_8U, cv::Scalar(220));
  cv::circle(gray, {60, 60}, 15, cv::Scalar(30), 2, cv::LINE_AA);
  cv::rectangle(gray, {50, 58}, {70, 62}, cv::Scalar(30), cv::FILLED);
  cv::rectangle(gray, {58, 50}, {62, 70}, cv::Scalar(30), cv::FILLED);
  vg::Ellipse ring;
  ring.center = {60.f, 60.f};
  ring.axes = {32.f, 32.f};
  const auto m = vg::match_figure(gray, ring, true, true, 40.f);
  ASSERT_TRUE(m.has_value());
  EXPECT_EQ(m->pattern, Pattern::Cross);
  const auto as_triangles = vg::match_figure(gray, ring, false, true, 40.f);
  EXPECT_TRUE(!as_triangles || as_triangles->correlation < vg::MatchParams{}.min_correlation);
}

}  // namespace
