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

SceneParams blurred_far_scene(Pattern pattern, float rotation, float blur) {
  SceneParams p = far_scene(pattern, 18.f, rotation, 0.f);
  p.blur_sigma = blur;
  return p;
}

// The ring of an untilted scene: a circle round the pattern's centre.
vg::Ellipse true_ring(const SceneParams& p) {
  const vg::media::SceneTruth truth = vg::media::scene_truth(p);
  vg::Ellipse ring;
  ring.center = truth.center;
  ring.axes = {2.f * truth.radius_px, 2.f * truth.radius_px};
  return ring;
}

TEST(BlurredFigures, ABlurredFarPadIsItsDrawingSeenThroughBlur) {
  // An 18 px pad blurred by 1.2-1.6 px: the sharp drawing's correlation
  // falls (the triangles' to 0.3-0.5), the drawing seen through blur keeps
  // it above the matcher's bar for it, with the right figure and heading.
  const float bar = vg::MatchParams{}.blurred_min_correlation;
  for (Pattern pattern : {Pattern::Cross, Pattern::Triangles})
    for (float blur : {1.2f, 1.6f})
      for (float rotation : {0.f, 75.f, 160.f, 290.f}) {
        const SceneParams p = blurred_far_scene(pattern, rotation, blur);
        const cv::Mat gray = gray_of(p);
        const vg::Ellipse ring = true_ring(p);
        const auto sharp = vg::match_figure(gray, ring, true, true, 40.f);
        const auto m = vg::match_blurred_figure(gray, ring, true, true, 40.f);
        ASSERT_TRUE(m.has_value()) << "blur " << blur << " rotation " << rotation;
        EXPECT_EQ(m->pattern, pattern) << "blur " << blur << " rotation " << rotation;
        EXPECT_GE(m->correlation, bar) << "blur " << blur << " rotation " << rotation;
        ASSERT_TRUE(sharp.has_value());
        EXPECT_GT(m->correlation, sharp->correlation + 0.1f) << "blur " << blur << " rotation " << rotation;
        if (pattern == Pattern::Triangles) {
          const auto truth = vg::media::scene_truth(p);
          EXPECT_LE(heading_error(m->heading_deg, *truth.heading_deg), 3.f) << "blur " << blur << " rotation " << rotation;
          if (blur >= 1.6f) {
            EXPECT_LT(sharp->correlation, vg::MatchParams{}.min_relative_correlation);
          }
        }
      }
}

TEST(BlurredFigures, ALightingGradientAcrossThePadChangesNothing) {
  // Sunlight falling off across a blurred 18 px pad, 50 grey levels over the
  // ring's diameter: only what the gradient adds to the figure's own part is
  // compared, and the plane is not a figure.
  for (Pattern pattern : {Pattern::Cross, Pattern::Triangles})
    for (float rotation : {0.f, 160.f}) {
      const SceneParams p = blurred_far_scene(pattern, rotation, 1.4f);
      const cv::Mat gray = gray_of(p);
      const vg::Ellipse ring = true_ring(p);
      cv::Mat lit;
      gray.convertTo(lit, CV_32F);
      for (int y = 0; y < lit.rows; ++y)
        for (int x = 0; x < lit.cols; ++x)
          lit.at<float>(y, x) *= 1.f - 0.2f * (float(x) - ring.center.x + 0.6f * (float(y) - ring.center.y)) / ring.axes.width;
      lit.convertTo(lit, CV_8U);
      const auto flat = vg::match_blurred_figure(gray, ring, true, true, 40.f);
      const auto sloped = vg::match_blurred_figure(lit, ring, true, true, 40.f);
      ASSERT_TRUE(flat && sloped) << "rotation " << rotation;
      EXPECT_EQ(sloped->pattern, pattern);
      EXPECT_GE(sloped->correlation, vg::MatchParams{}.blurred_min_correlation) << "rotation " << rotation;
      EXPECT_NEAR(sloped->correlation, flat->correlation, 0.03f) << "rotation " << rotation;
    }
}

TEST(BlurredFigures, RingsAndRoundSpecksAreSymmetricAndNoFigure) {
  // A ring of another width, alone or round a dark speck, sharp or blurred:
  // all radially symmetric, none of it is compared.
  for (int speck : {0, 2, 4})
    for (float blur : {0.f, 1.f, 1.5f}) {
      cv::Mat gray(120, 120, CV_8U, cv::Scalar(220));
      cv::circle(gray, {60, 60}, 8, cv::Scalar(30), 2, cv::LINE_AA);
      if (speck > 0) cv::circle(gray, {60, 60}, speck, cv::Scalar(30), cv::FILLED, cv::LINE_AA);
      if (blur > 0.f) cv::GaussianBlur(gray, gray, {0, 0}, blur);
      vg::Ellipse ring;
      ring.center = {60.f, 60.f};
      ring.axes = {18.f, 18.f};
      const auto m = vg::match_blurred_figure(gray, ring, true, true, 40.f);
      EXPECT_TRUE(!m || m->correlation < 0.5f) << "speck " << speck << " blur " << blur << ": " << (m ? m->correlation : 0.f);
    }
}

}  // namespace
