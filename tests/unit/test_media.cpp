// The media library: pattern geometry in the rendered images, scene ground
// truth, benchmark-set determinism and the PDF's structure.
#include "render/pattern_geometry.h"
#include "render/pattern_render.h"
#include "scene/scene.h"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <string>

using namespace vg;
using namespace vg::media;

namespace {

constexpr int kSide = 600;  // D = 500 px, centre at (300, 300)
constexpr double kD = kSide / 1.2;

// Grey level at pattern point (u, v): row from v, column from u.
int grey(const cv::Mat& img, double u, double v) {
  return img.at<uchar>(cvRound(kSide / 2.0 + v * kD), cvRound(kSide / 2.0 + u * kD));
}

bool dark(int g) { return g < 60; }
bool light(int g) { return g > 200; }

}  // namespace

TEST(PatternRender, CrossHasRingBarsAndQuietZone) {
  const cv::Mat img = render_pattern(Pattern::Cross, kSide);
  ASSERT_EQ(img.type(), CV_8UC1);
  ASSERT_EQ(img.size(), cv::Size(kSide, kSide));
  for (double a = 0; a < 360; a += 30) {
    const cv::Point2d dir = direction_clockwise_from_up(a + 15);  // off the bars
    EXPECT_TRUE(dark(grey(img, 0.46 * dir.x, 0.46 * dir.y))) << "ring ink at " << a;
    EXPECT_TRUE(light(grey(img, 0.38 * dir.x, 0.38 * dir.y))) << "inside the ring at " << a;
    EXPECT_TRUE(light(grey(img, 0.55 * dir.x, 0.55 * dir.y))) << "quiet zone at " << a;
  }
  EXPECT_TRUE(dark(grey(img, 0, 0)));
  EXPECT_TRUE(dark(grey(img, 0.30, 0.06)));   // horizontal bar near its end
  EXPECT_TRUE(dark(grey(img, -0.06, -0.30)));  // vertical bar near its end
  EXPECT_TRUE(light(grey(img, 0.35, 0)));     // the gap between bar and ring
  EXPECT_TRUE(light(grey(img, 0.15, 0.15)));  // between the arms
}

TEST(PatternRender, TrianglesHeadingTrianglePointsUpFromTheCentre) {
  const cv::Mat img = render_pattern(Pattern::Triangles, kSide);
  EXPECT_TRUE(dark(grey(img, 0, -0.02)));   // just above the apex
  EXPECT_TRUE(light(grey(img, 0, 0.02)));   // just below the apex
  EXPECT_TRUE(dark(grey(img, 0, -0.31)));   // near the base
  EXPECT_TRUE(dark(grey(img, 0.07, -0.32)));  // base corner region
  EXPECT_TRUE(light(grey(img, 0, -0.36)));  // beyond the base
  // Small triangles along the 135 and 225 degree axes, clear of the centre.
  for (double axis : {135.0, 225.0}) {
    const cv::Point2d d = direction_clockwise_from_up(axis);
    EXPECT_TRUE(dark(grey(img, 0.25 * d.x, 0.25 * d.y))) << axis;
    EXPECT_TRUE(light(grey(img, 0.05 * d.x, 0.05 * d.y))) << axis;
  }
  const cv::Point2d d315 = direction_clockwise_from_up(315);  // no triangle there
  EXPECT_TRUE(light(grey(img, 0.25 * d315.x, 0.25 * d315.y)));
}

TEST(PatternRender, EdgesAreAntiAliased) {
  const cv::Mat img = render_pattern(Pattern::Cross, kSide);
  int between = 0;
  for (int x = 0; x < kSide; ++x) {
    const int g = img.at<uchar>(kSide / 2 + 100, x);
    between += g > 20 && g < 235;
  }
  EXPECT_GT(between, 0);  // the ring's edges are grey, not stairs
}

TEST(PatternGeometry, TriangleLegsAndBasesMatchThePatternsPage) {
  const PatternGeometry& g = pattern_geometry(Pattern::Triangles);
  ASSERT_EQ(g.polygons.size(), 3u);
  const auto& h = g.polygons[0];
  EXPECT_NEAR(cv::norm(h[1] - h[0]), 0.34, 1e-9);
  EXPECT_NEAR(cv::norm(h[2] - h[1]), 0.17, 1e-9);
  EXPECT_NEAR(cv::norm(g.polygons[1][0]), 0.08, 1e-9);
  EXPECT_NEAR(cv::norm(g.polygons[1][1] - g.polygons[1][0]), 0.22, 1e-9);
  EXPECT_NEAR(cv::norm(g.polygons[1][2] - g.polygons[1][1]), 0.11, 1e-9);
  EXPECT_LT(g.heading_base_mid.y, 0);  // the base is above the apex: heading 0 is up
}

TEST(Scene, UntiltedTruthCentreIsTheRequestedCentre) {
  SceneParams p;
  p.pattern = Pattern::Cross;
  p.center = {201.3f, 150.7f};
  p.diameter_px = 90;
  p.rotation_deg = 33;
  const SceneTruth t = scene_truth(p);
  ASSERT_TRUE(t.has_pattern);
  EXPECT_NEAR(t.center.x, 201.3f, 0.01);
  EXPECT_NEAR(t.center.y, 150.7f, 0.01);
  EXPECT_NEAR(t.radius_px, 45.f, 0.05);
  EXPECT_TRUE(t.ring_visible);
  EXPECT_FALSE(t.heading_deg);
}

TEST(Scene, UntiltedHeadingIsTheRotation) {
  for (float r : {0.f, 45.f, 90.f, 200.f, 359.f}) {
    SceneParams p;
    p.pattern = Pattern::Triangles;
    p.rotation_deg = r;
    const SceneTruth t = scene_truth(p);
    ASSERT_TRUE(t.heading_deg);
    EXPECT_NEAR(*t.heading_deg, r, 1e-3) << r;
  }
}

TEST(Scene, TiltedFortyTruthCentreLiesOnTheCrossInk) {
  SceneParams p;
  p.pattern = Pattern::Cross;
  p.diameter_px = 200;
  p.center = {300.f, 260.f};
  p.tilt_deg = 40;
  p.tilt_axis_deg = 30;
  p.rotation_deg = 20;
  p.background = Background::Asphalt;
  const Scene s = render_scene(p);
  ASSERT_EQ(s.image.type(), CV_8UC3);
  ASSERT_EQ(s.image.size(), p.frame);
  cv::Mat grey_img;
  cv::cvtColor(s.image, grey_img, cv::COLOR_BGR2GRAY);
  const cv::Point c(cvRound(s.truth.center.x), cvRound(s.truth.center.y));
  EXPECT_LT(grey_img.at<uchar>(c), 60);  // the cross centre's ink
  // Foreshortened: the mean radius is less than half the requested diameter.
  EXPECT_LT(s.truth.radius_px, 100.f);
  EXPECT_GT(s.truth.radius_px, 70.f);
  // White between the arms: 0.19 D from the centre, 45 degrees off both bars.
  const double between_arms = (20.0 + 45.0) * CV_PI / 180.0;
  const cv::Point2f inside =
      s.truth.center + 0.19f * 200.f * cv::Point2f(float(std::cos(between_arms)), float(std::sin(between_arms)));
  EXPECT_GT(grey_img.at<uchar>(cv::Point(cvRound(inside.x), cvRound(inside.y))), 150);
}

TEST(Scene, CloseRangeRingIsCutOff) {
  SceneParams p;
  p.pattern = Pattern::Triangles;
  p.diameter_px = 700;
  EXPECT_FALSE(scene_truth(p).ring_visible);
  EXPECT_NO_THROW(render_scene(p));
}

TEST(Scene, NoPatternHasNoTruth) {
  SceneParams p;
  p.pattern.reset();
  p.distractors = 5;
  const Scene s = render_scene(p);
  EXPECT_FALSE(s.truth.has_pattern);
  EXPECT_FALSE(s.image.empty());
}

TEST(Scene, SameParamsGiveTheSameImage) {
  SceneParams p;
  p.noise_sigma = 5;
  p.shadow = true;
  p.distractors = 3;
  p.jpeg_quality = 60;
  const Scene a = render_scene(p), b = render_scene(p);
  EXPECT_EQ(cv::norm(a.image, b.image, cv::NORM_INF), 0);
}

TEST(BenchmarkSet, IsDeterministicAndCoversTheSizes) {
  const auto a = make_benchmark_set(1, 300, {640, 480});
  const auto b = make_benchmark_set(1, 300, {640, 480});
  ASSERT_EQ(a.size(), 300u);
  int none = 0, small = 0, medium = 0, cut = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].diameter_px, b[i].diameter_px);
    EXPECT_EQ(a[i].center, b[i].center);
    EXPECT_EQ(a[i].seed, b[i].seed);
    EXPECT_EQ(a[i].pattern, b[i].pattern);
    if (!a[i].pattern) {
      ++none;
      continue;
    }
    small += a[i].diameter_px < 24;
    medium += a[i].diameter_px >= 24 && a[i].diameter_px <= 480;
    const SceneTruth t = scene_truth(a[i]);
    if (a[i].diameter_px < 0.9f * 480) {
      EXPECT_TRUE(t.ring_visible) << i;
    }
    cut += !t.ring_visible;
  }
  EXPECT_GT(none, 300 * 0.03);
  EXPECT_LT(none, 300 * 0.15);
  EXPECT_GT(small, 300 * 0.2);
  EXPECT_GT(medium, 300 * 0.4);
  EXPECT_GT(cut, 0);
  EXPECT_NE(make_benchmark_set(2, 10, {640, 480})[3].diameter_px, a[3].diameter_px);
}

TEST(PdfA4, StartsWithHeaderAndItsXrefOffsetPointsAtTheTable) {
  const std::string pdf = pdf_a4(Pattern::Triangles, 180);
  ASSERT_EQ(pdf.rfind("%PDF-1.4", 0), 0u);
  const size_t sx = pdf.rfind("startxref\n");
  ASSERT_NE(sx, std::string::npos);
  const size_t offset = std::stoul(pdf.substr(sx + 10));
  EXPECT_EQ(pdf.compare(offset, 4, "xref"), 0);
  // Each object's xref entry gives its "N 0 obj" line.
  for (int obj = 1; obj <= 5; ++obj) {
    const size_t entry = offset + std::string("xref\n0 6\n").size() + 20 * obj;
    const size_t at = std::stoul(pdf.substr(entry, 10));
    EXPECT_EQ(pdf.compare(at, std::to_string(obj).size() + 6, std::to_string(obj) + " 0 obj"), 0) << obj;
  }
  EXPECT_NE(pdf.find("ring diameter D = 180 mm"), std::string::npos);
  EXPECT_NE(pdf.find("/BaseFont /Helvetica"), std::string::npos);
}
