// The landing stages on rendered scenes with known truth: each stage alone,
// then the whole chain. Scenes are clean (no noise, blur or distractors)
// unless a test says otherwise, so a miss here is the algorithm's, not the
// image's.
#include "scene/scene.h"
#include "vision/geometry.h"
#include "vision/landing_detector.h"

#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <string>
#include <cmath>
#include <vector>

using namespace vg;
using media::SceneParams;

namespace {

SceneParams clean_scene(Pattern pattern, float diameter, float rotation = 0.f, float tilt = 0.f) {
  SceneParams p;
  p.pattern = pattern;
  p.diameter_px = diameter;
  p.rotation_deg = rotation;
  p.tilt_deg = tilt;
  return p;
}

cv::Mat gray_of(const SceneParams& p) {
  cv::Mat gray;
  cv::cvtColor(media::render_scene(p).image, gray, cv::COLOR_BGR2GRAY);
  return gray;
}

// The outer ring's image as an ellipse. The scene's truth gives the pattern
// centre, which under perspective is not the ellipse's centre; this repeats
// the scene's camera (media/scene/scene.cpp: focal = frame width, pad at depth
// 1) and the test checks it against the truth before trusting it.
cv::RotatedRect ring_ellipse(const SceneParams& p) {
  const double f = p.frame.width;
  const cv::Point2d pp(0.5 * (p.frame.width - 1), 0.5 * (p.frame.height - 1));
  const double d = p.diameter_px / f;
  const double axis = p.tilt_axis_deg * CV_PI / 180.0;
  cv::Matx33d tilt;
  cv::Rodrigues(cv::Vec3d(std::cos(axis), std::sin(axis), 0) * (p.tilt_deg * CV_PI / 180.0), tilt);
  const cv::Matx33d k(f, 0, pp.x, 0, f, pp.y, 0, 0, 1);
  const cv::Matx33d plane(d * tilt(0, 0), d * tilt(0, 1), (p.center.x - pp.x) / f,  //
                          d * tilt(1, 0), d * tilt(1, 1), (p.center.y - pp.y) / f,  //
                          d * tilt(2, 0), d * tilt(2, 1), 1.0);
  const cv::Matx33d h = k * plane;  // the ring is round: in-plane rotation does not matter
  std::vector<cv::Point2f> ring;
  for (int i = 0; i < 360; ++i) {
    const double a = i * CV_PI / 180.0;
    const cv::Vec3d q = h * cv::Vec3d(0.5 * std::cos(a), 0.5 * std::sin(a), 1);
    ring.emplace_back(float(q[0] / q[2]), float(q[1] / q[2]));
  }
  const cv::Vec3d c = h * cv::Vec3d(0, 0, 1);
  const media::SceneTruth truth = media::scene_truth(p);
  EXPECT_NEAR(c[0] / c[2], truth.center.x, 1e-3) << "the test's camera is not the scene's";
  EXPECT_NEAR(c[1] / c[2], truth.center.y, 1e-3) << "the test's camera is not the scene's";
  return cv::fitEllipse(ring);
}

double heading_error(float found, float truth) {
  const double e = std::abs(double(found) - double(truth));
  return std::min(e, 360.0 - e);
}

std::vector<Detection> detect(const cv::Mat& gray, LandingParams params = {}) {
  LandingDetector detector(params);
  LandingResult result;
  detector.run(gray, result);
  return result.detections;
}

}  // namespace

// ---------------------------------------------------------------- Binarizer

TEST(Binarizer, OtsuMarksRingInkAndLeavesPaper) {
  const SceneParams p = clean_scene(Pattern::Cross, 200);
  const cv::Mat gray = gray_of(p);
  BinarizeParams params;
  params.method = ThresholdMethod::Otsu;
  BinarizeResult out;
  Binarizer(params).run(gray, out);
  ASSERT_EQ(out.mask.type(), CV_8UC1);
  ASSERT_EQ(out.mask.size(), gray.size());
  // Off the bars (45 degrees): ring ink at 0.46 D, paper at 0.38 D and in the quiet zone.
  const float s = 0.5f * std::sqrt(2.f) * p.diameter_px;
  auto at = [&](float r) { return out.mask.at<uchar>(cvRound(p.center.y - r * s), cvRound(p.center.x + r * s)); };
  EXPECT_EQ(at(0.46f), 255);
  EXPECT_EQ(at(0.38f), 0);
  EXPECT_EQ(at(0.55f), 0);
  EXPECT_EQ(out.mask.at<uchar>(cvRound(p.center.y), cvRound(p.center.x)), 255) << "the cross's centre is ink";
  EXPECT_GT(out.threshold, 0);
  EXPECT_LT(out.threshold, 255);
}

TEST(Binarizer, InvertMarksLightPixels) {
  const SceneParams p = clean_scene(Pattern::Cross, 200);
  const cv::Mat gray = gray_of(p);
  BinarizeParams params;
  params.method = ThresholdMethod::Otsu;
  params.invert = true;
  BinarizeResult out;
  Binarizer(params).run(gray, out);
  const float s = 0.5f * std::sqrt(2.f) * p.diameter_px;
  auto at = [&](float r) { return out.mask.at<uchar>(cvRound(p.center.y - r * s), cvRound(p.center.x + r * s)); };
  EXPECT_EQ(at(0.46f), 0);
  EXPECT_EQ(at(0.38f), 255);
}

TEST(Binarizer, Otsu3MarksInkBelowTheGroundsMidTones) {
  const SceneParams p = clean_scene(Pattern::Cross, 200);
  const cv::Mat gray = gray_of(p);
  BinarizeParams params;
  params.method = ThresholdMethod::Otsu3;
  BinarizeResult out;
  Binarizer(params).run(gray, out);
  const float s = 0.5f * std::sqrt(2.f) * p.diameter_px;
  auto at = [&](float r) { return out.mask.at<uchar>(cvRound(p.center.y - r * s), cvRound(p.center.x + r * s)); };
  EXPECT_EQ(at(0.46f), 255);
  EXPECT_EQ(at(0.38f), 0);
  EXPECT_EQ(at(0.55f), 0);
  EXPECT_EQ(out.threshold, otsu3_lower_threshold(out.blurred));
}

TEST(Binarizer, FixedThresholdUsesTheGivenValue) {
  // A horizontal ramp 0..255 without blur: the mask is exactly the columns at or below the threshold.
  cv::Mat ramp(8, 256, CV_8UC1);
  for (int x = 0; x < 256; ++x) ramp.col(x).setTo(x);
  BinarizeParams params;
  params.method = ThresholdMethod::Fixed;
  params.fixed_threshold = 77;
  params.blur_size = 0;
  BinarizeResult out;
  Binarizer(params).run(ramp, out);
  EXPECT_EQ(out.threshold, 77);
  EXPECT_EQ(out.mask.at<uchar>(4, 60), 255);
  EXPECT_EQ(out.mask.at<uchar>(4, 77), 255);
  EXPECT_EQ(out.mask.at<uchar>(4, 78), 0);
  EXPECT_EQ(out.mask.at<uchar>(4, 100), 0) << "100 would be ink at the default 128";
  EXPECT_EQ(cv::countNonZero(out.mask), 8 * 78);
}

// A grainy ground: noise smoothed to a grain of a few pixels, about +-20 grey
// levels round 120, as asphalt or gravel seen from above.
cv::Mat grainy_ground(cv::Size size, uint64_t seed) {
  cv::Mat noise(size, CV_32F), ground;
  cv::RNG rng(seed);
  rng.fill(noise, cv::RNG::NORMAL, 0.0, 1.0);
  cv::GaussianBlur(noise, noise, {0, 0}, 1.5);
  cv::Scalar mean, sd;
  cv::meanStdDev(noise, mean, sd);
  noise.convertTo(ground, CV_8U, 20.0 / sd[0], 120.0);
  return ground;
}

int count_contours(const cv::Mat& mask) {
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(mask.clone(), contours, cv::RETR_LIST, cv::CHAIN_APPROX_NONE);
  return int(contours.size());
}

TEST(Binarizer, AdaptiveOffsetGrowsWithTheGroundsGrain) {
  // On a grainy ground a fixed offset of 10 levels turns the grain into
  // thousands of specks; the noise-scaled offset keeps it out, and the ink of a
  // pad on the same ground is still ink.
  cv::Mat gray = grainy_ground({640, 480}, 7);
  cv::rectangle(gray, {260, 180}, {380, 300}, cv::Scalar(230), cv::FILLED);
  cv::circle(gray, {320, 240}, 50, cv::Scalar(30), 8);
  BinarizeParams fixed;
  fixed.adaptive_noise_factor = 0;
  BinarizeResult a, b;
  Binarizer(fixed).run(gray, a);
  Binarizer().run(gray, b);
  EXPECT_DOUBLE_EQ(a.offset, 10.0);
  EXPECT_GT(b.offset, 20.0) << "the grain's median deviation is several levels";
  EXPECT_LT(b.offset, 60.0);
  const int specks_fixed = count_contours(a.mask), specks_scaled = count_contours(b.mask);
  EXPECT_GT(specks_fixed, 1000);
  EXPECT_LT(specks_scaled, specks_fixed / 2) << "offset " << b.offset;
  // The ring's ink, all round.
  for (int k = 0; k < 16; ++k) {
    const double t = k * CV_PI / 8;
    EXPECT_EQ(b.mask.at<uint8_t>(int(std::lround(240 + 50 * std::sin(t))), int(std::lround(320 + 50 * std::cos(t)))), 255)
        << "ring point " << k;
  }
  // On a clean frame the least offset holds.
  cv::Mat clean(480, 640, CV_8U, cv::Scalar(200));
  cv::circle(clean, {320, 240}, 50, cv::Scalar(30), 8);
  Binarizer().run(clean, b);
  EXPECT_DOUBLE_EQ(b.offset, 10.0);
}

TEST(Binarizer, GrayViewWrapsPlanarLumaWithoutCopying) {
  constexpr int w = 64, h = 48, stride = 80;  // padded rows, as decoders hand them out
  for (PixelLayout layout : {PixelLayout::I420, PixelLayout::NV12, PixelLayout::Gray8}) {
    std::vector<uint8_t> buffer(size_t(stride) * h * 2, 7);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) buffer[size_t(y * stride + x)] = uint8_t(x + y);
    FrameView f;
    f.layout = layout;
    f.width = w;
    f.height = h;
    f.planes[0] = buffer.data();
    f.strides[0] = stride;
    f.planes[1] = buffer.data() + stride * h;
    f.strides[1] = layout == PixelLayout::I420 ? stride / 2 : stride;
    f.planes[2] = layout == PixelLayout::I420 ? f.planes[1] + (stride / 2) * (h / 2) : nullptr;
    f.strides[2] = layout == PixelLayout::I420 ? stride / 2 : 0;
    cv::Mat storage;
    const cv::Mat g = gray_view(f, storage);
    EXPECT_EQ(g.data, buffer.data()) << "layout " << int(layout);
    EXPECT_EQ(g.type(), CV_8UC1);
    EXPECT_EQ(g.size(), cv::Size(w, h));
    EXPECT_EQ(int(g.step), stride);
    EXPECT_EQ(g.at<uchar>(10, 20), 30);
    EXPECT_TRUE(storage.empty());
  }
}

TEST(Binarizer, GrayViewConvertsRgb) {
  cv::Mat rgb(48, 64, CV_8UC3);
  cv::randu(rgb, 0, 255);
  FrameView f;
  f.layout = PixelLayout::RGB;
  f.width = rgb.cols;
  f.height = rgb.rows;
  f.planes[0] = rgb.data;
  f.strides[0] = int(rgb.step);
  cv::Mat storage, expected;
  const cv::Mat g = gray_view(f, storage);
  cv::cvtColor(rgb, expected, cv::COLOR_RGB2GRAY);
  ASSERT_EQ(g.type(), CV_8UC1);
  EXPECT_NE(g.data, rgb.data);
  EXPECT_EQ(cv::norm(g, expected, cv::NORM_INF), 0);
}

// ------------------------------------------------------------ EllipseFinder

class EllipseFinderTilt : public ::testing::TestWithParam<float> {};

TEST_P(EllipseFinderTilt, FindsTheRingOfAHundredTwentyPixelPad) {
  SceneParams p = clean_scene(Pattern::Triangles, 120, 20, GetParam());
  // Asphalt: grass and gravel have light blobs whose outlines are ellipses too
  // (the matcher rejects them); here the count says the ring's two edges
  // became one ellipse.
  p.background = media::Background::Asphalt;
  const cv::RotatedRect truth = ring_ellipse(p);
  const float truth_radius = media::scene_truth(p).radius_px;
  EXPECT_NEAR(0.25f * (truth.size.width + truth.size.height), truth_radius, 0.05f);

  BinarizeResult bin;
  Binarizer().run(gray_of(p), bin);
  const std::vector<Ellipse> found = EllipseFinder().run(bin.mask);
  ASSERT_EQ(found.size(), 1u) << "one ring, one ellipse";
  const Ellipse& e = found[0];
  EXPECT_LE(cv::norm(e.center - truth.center), 1.0) << "found " << e.center << " truth " << truth.center;
  EXPECT_NEAR(e.mean_radius(), truth_radius, 0.03f * truth_radius);
  EXPECT_GT(e.inner_radius, 0.f) << "the ring's inner edge is merged into its ellipse";
  EXPECT_LT(e.inner_radius, e.mean_radius());
}

TEST_P(EllipseFinderTilt, FindsTheRingOnceOnGrass) {
  const SceneParams p = clean_scene(Pattern::Triangles, 120, 20, GetParam());
  const cv::RotatedRect truth = ring_ellipse(p);
  BinarizeResult bin;
  Binarizer().run(gray_of(p), bin);
  int near_ring = 0;
  for (const Ellipse& e : EllipseFinder().run(bin.mask))
    if (cv::norm(e.center - truth.center) < 0.5 * truth.size.width) {
      ++near_ring;
      EXPECT_LE(cv::norm(e.center - truth.center), 1.0);
      EXPECT_GT(e.inner_radius, 0.f);
    }
  EXPECT_EQ(near_ring, 1) << "the ring's inner and outer edges are one ellipse";
}

INSTANTIATE_TEST_SUITE_P(Tilts, EllipseFinderTilt, ::testing::Values(0.f, 40.f),
                         [](const auto& info) { return "Tilt" + std::to_string(int(info.param)); });

TEST(EllipseFinder, NoEllipseOnAFilledSquare) {
  cv::Mat mask = cv::Mat::zeros(480, 640, CV_8UC1);
  cv::rectangle(mask, cv::Rect(250, 170, 140, 140), 255, cv::FILLED);
  EXPECT_TRUE(EllipseFinder().run(mask).empty());
}

TEST(EllipseFinder, RespectsMinAndMaxRadius) {
  SceneParams p = clean_scene(Pattern::Cross, 120);
  p.background = media::Background::Asphalt;
  BinarizeResult bin;
  Binarizer().run(gray_of(p), bin);
  EllipseParams params;
  EXPECT_EQ(EllipseFinder(params).run(bin.mask).size(), 1u);
  params.min_radius = 70;  // the ring's radius is 60
  EXPECT_TRUE(EllipseFinder(params).run(bin.mask).empty());
  params.min_radius = 5;
  params.max_radius = 50;
  EXPECT_TRUE(EllipseFinder(params).run(bin.mask).empty());
  params.max_radius = 70;
  EXPECT_EQ(EllipseFinder(params).run(bin.mask).size(), 1u);
}

TEST(EllipseFinder, RefitFindsTheRingNearItsPredictionAndNothingFarFromIt) {
  SceneParams p = clean_scene(Pattern::Triangles, 160, 30, 25);
  p.noise_sigma = 4;
  const cv::Mat gray = gray_of(p);
  BinarizeResult bin;
  Binarizer().run(gray, bin);
  const std::vector<Ellipse> found = EllipseFinder().run(bin.mask);
  ASSERT_FALSE(found.empty());
  const Ellipse& ring = found[0];
  // Moved 4 px and 8% too small: found again, where the contours put it (the
  // ring's middle, (outer + inner) / 2, within a fraction of a pixel).
  Ellipse predicted = ring;
  predicted.center += cv::Point2f(4.f, -3.f);
  predicted.axes = {0.92f * ring.axes.width, 0.92f * ring.axes.height};
  const auto again = EllipseFinder().refit(bin.mask, predicted);
  ASSERT_TRUE(again);
  EXPECT_LT(cv::norm(again->center - ring.center), 0.3);
  EXPECT_NEAR(0.5f * (again->mean_radius() + again->inner_radius), 0.5f * (ring.mean_radius() + ring.inner_radius), 0.3);
  // Half the frame away: no ring there.
  predicted.center = ring.center + cv::Point2f(200.f, 0.f);
  EXPECT_FALSE(EllipseFinder().refit(bin.mask, predicted));
  // The tracked chain finds the pattern with it, at the full search's place.
  LandingDetector detector;
  LandingResult full, tracked;
  detector.run(gray, full);
  ASSERT_EQ(full.detections.size(), 1u);
  predicted.center = ring.center + cv::Point2f(2.f, 2.f);
  ASSERT_TRUE(detector.run_tracked(gray, predicted, tracked));
  ASSERT_EQ(tracked.detections.size(), 1u);
  EXPECT_LT(cv::norm(tracked.detections[0].center - full.detections[0].center), 0.3);
  EXPECT_NEAR(*tracked.detections[0].heading_deg, *full.detections[0].heading_deg, 1.0);
}

// ------------------------------------------------------------ ring interior

TEST(RingInterior, BarePaperIsSmoothAndAGrainyGroundIsNot) {
  cv::Mat gray = grainy_ground({320, 240}, 3);
  // A pad: paper, a ring, a bar across (the figure); beside it a ring drawn on
  // the bare ground.
  cv::circle(gray, {80, 120}, 60, cv::Scalar(225), cv::FILLED);
  cv::circle(gray, {80, 120}, 46, cv::Scalar(25), 8);
  cv::rectangle(gray, {56, 114}, {104, 126}, cv::Scalar(25), cv::FILLED);
  cv::circle(gray, {230, 120}, 46, cv::Scalar(25), 8);
  Ellipse pad, drawn;
  pad.center = {80, 120};
  drawn.center = {230, 120};
  pad.axes = drawn.axes = {100, 100};  // outer radius 50
  EXPECT_GE(ring_interior_roughness(gray, pad), 0.f);
  EXPECT_LT(ring_interior_roughness(gray, pad), 0.03f);
  EXPECT_GT(ring_interior_roughness(gray, drawn), 0.07f);
  // A round hole in the middle of thick ink is dark inside: no ring.
  Ellipse hole;
  hole.center = {80, 120};
  hole.axes = {10, 10};
  cv::circle(gray, {80, 120}, 12, cv::Scalar(25), cv::FILLED);
  EXPECT_TRUE(std::isinf(ring_interior_roughness(gray, hole)));
  // Mostly off the frame: cannot tell.
  Ellipse off;
  off.center = {-60, 120};
  off.axes = {100, 100};
  EXPECT_LT(ring_interior_roughness(gray, off), 0.f);
}

TEST(SegmentFinder, SkipsARingWithATexturedInside) {
  cv::Mat gray = grainy_ground({320, 240}, 5);
  cv::circle(gray, {160, 120}, 46, cv::Scalar(25), 8);
  Ellipse ring;
  ring.center = {160, 120};
  ring.axes = {100, 100};
  EXPECT_TRUE(SegmentFinder().in_ellipses(gray, {ring}).empty());
  SegmentParams every;
  every.max_interior_roughness = 0;
  EXPECT_FALSE(SegmentFinder(every).in_ellipses(gray, {ring}).empty()) << "the grain gives edges when searched";
}

// ------------------------------------------------------------ SegmentFinder

TEST(SegmentFinder, TagsSegmentsInsideTheEllipseWithItsIndex) {
  SceneParams p = clean_scene(Pattern::Cross, 160, 10);
  p.background = media::Background::Asphalt;
  const cv::Mat gray = gray_of(p);
  BinarizeResult bin;
  Binarizer().run(gray, bin);
  const std::vector<Ellipse> ellipses = EllipseFinder().run(bin.mask);
  // The ring first (seen with both edges); on asphalt the adaptive threshold
  // may also leave a round hole in the middle of the thick cross, which is
  // dark inside and so not searched.
  ASSERT_GE(ellipses.size(), 1u);
  EXPECT_NEAR(ellipses[0].mean_radius(), 80.f, 2.f);
  const std::vector<Segment> segments = SegmentFinder().in_ellipses(gray, ellipses);
  ASSERT_GE(segments.size(), 8u) << "the cross's eight long edges";
  for (const Segment& s : segments) {
    EXPECT_EQ(s.region, 0);
    for (const cv::Point2f& q : {s.a, s.b})
      EXPECT_LT(cv::norm(q - ellipses[0].center), ellipses[0].mean_radius()) << "segment end " << q;
  }
}

TEST(SegmentFinder, FrameScopeTagsTheFrameRegion) {
  // Close range: the ring is cut off, the cross fills the frame.
  const SceneParams p = clean_scene(Pattern::Cross, 1.3f * 480);
  const std::vector<Segment> segments = SegmentFinder().in_frame(gray_of(p));
  ASSERT_GE(segments.size(), 4u);
  for (const Segment& s : segments) EXPECT_EQ(s.region, kFrameRegion);
}

// The exact extent: the largest bounding-box side of the 8-connected ink regions.
int exact_extent(const cv::Mat& mask) {
  std::vector<std::vector<cv::Point>> outlines;
  cv::findContours(mask.clone(), outlines, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
  int best = 0;
  for (const auto& o : outlines) {
    const cv::Rect box = cv::boundingRect(o);
    best = std::max({best, box.width, box.height});
  }
  return best;
}

// The ring finder fits its closed contours with vg::fit_ellipse_direct, for
// speed; it must give OpenCV's direct fit, in OpenCV's form (width the shorter
// axis, angle its direction), on contours of every size and eccentricity.
TEST(FitEllipseDirect, GivesOpenCVsDirectFitOnClosedContours) {
  cv::RNG rng(11);
  int compared = 0;
  for (int i = 0; i < 300; ++i) {
    const float a = rng.uniform(3.f, 150.f), b = a * rng.uniform(0.3f, 1.f);
    const cv::RotatedRect truth(cv::Point2f(rng.uniform(160.f, 480.f), rng.uniform(160.f, 320.f)),
                                cv::Size2f(2 * a, 2 * b), rng.uniform(0.f, 180.f));
    cv::Mat mask = cv::Mat::zeros(480, 640, CV_8U);
    cv::ellipse(mask, truth, 255, -1);
    std::vector<std::vector<cv::Point>> contours;
    cv::findContours(mask, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
    ASSERT_EQ(contours.size(), 1u);
    if (contours[0].size() < 5) continue;
    const cv::RotatedRect want = cv::fitEllipseDirect(contours[0]);
    const cv::RotatedRect got = vg::fit_ellipse_direct(contours[0]);
    ++compared;
    EXPECT_LT(cv::norm(got.center - want.center), 0.01) << "ellipse " << i;
    EXPECT_NEAR(got.size.width, want.size.width, 1e-3 * want.size.height) << "ellipse " << i;
    EXPECT_NEAR(got.size.height, want.size.height, 1e-3 * want.size.height) << "ellipse " << i;
    EXPECT_LE(got.size.width, got.size.height);
    if (want.size.width < 0.95f * want.size.height) {
      float diff = std::abs(got.angle - want.angle);
      diff = std::min(diff, 180.f - diff);
      EXPECT_LT(diff, 0.05f) << "ellipse " << i;
    }
    // The points, not only the mask, as the valley rings pass them.
    std::vector<cv::Point2f> points;
    for (const cv::Point& q : contours[0]) points.emplace_back(float(q.x) + 0.25f, float(q.y) - 0.5f);
    const cv::RotatedRect shifted = vg::fit_ellipse_direct(points);
    EXPECT_LT(cv::norm(shifted.center - (want.center + cv::Point2f(0.25f, -0.5f))), 0.01) << "ellipse " << i;
  }
  EXPECT_GT(compared, 250);
}

TEST(FitEllipseDirect, FitsNothingToTooFewOrCollinearPoints) {
  const std::vector<cv::Point> four{{0, 0}, {10, 0}, {10, 10}, {0, 10}};
  EXPECT_EQ(vg::fit_ellipse_direct(four).size.area(), 0.f);
  std::vector<cv::Point2f> line;
  for (int i = 0; i < 20; ++i) line.emplace_back(float(i), 2.f * float(i) + 1.f);
  EXPECT_EQ(vg::fit_ellipse_direct(line).size.area(), 0.f);
}

TEST(InkExtent, IsTheLargestRegionsSideWithinTheCellsPixels) {
  cv::Mat mask = cv::Mat::zeros(241, 322, CV_8UC1);  // sizes not a multiple of the 4 px cells
  EXPECT_EQ(ink_extent(mask), 0);
  // A thin diagonal bar 150 px across, and specks more than a cell apart.
  cv::line(mask, {30, 200}, {180, 80}, cv::Scalar(255), 1);
  for (int k = 0; k < 8; ++k) cv::circle(mask, {220 + 12 * k, 30 + 9 * k}, 2, cv::Scalar(255), cv::FILLED);
  const int exact = exact_extent(mask);
  ASSERT_EQ(exact, 151);
  EXPECT_GE(ink_extent(mask), exact);
  EXPECT_LE(ink_extent(mask), exact + 6);
  // Ink in the last, partial cells counts to the frame's edge, not past it.
  cv::line(mask, {0, 240}, {321, 240}, cv::Scalar(255), 1);
  EXPECT_EQ(ink_extent(mask), 322);
  // Counting stops at `enough`: a region that reaches it is enough.
  EXPECT_GE(ink_extent(mask, 100), 100);
  // Random blobs: never under the exact extent.
  cv::RNG rng(7);
  for (int trial = 0; trial < 20; ++trial) {
    cv::Mat blobs = cv::Mat::zeros(120 + trial, 160 + 3 * trial, CV_8UC1);
    for (int k = 0; k < 40; ++k)
      cv::ellipse(blobs, {rng.uniform(0, blobs.cols), rng.uniform(0, blobs.rows)},
                  {rng.uniform(1, 12), rng.uniform(1, 5)}, rng.uniform(0., 180.), 0, 360, cv::Scalar(255), cv::FILLED);
    EXPECT_GE(ink_extent(blobs), exact_extent(blobs)) << "trial " << trial;
  }
}

TEST(SegmentFinder, TheFrameFallbackWaitsForInkAsLargeAsACloseRangeFigure) {
  // Ground and distractors, no pad: every ink region is small, so the frame
  // is not searched; told to search always, it finds the distractors' sides.
  SceneParams empty;
  empty.pattern = std::nullopt;
  empty.distractors = 8;
  empty.noise_sigma = 3;
  empty.seed = 4;
  const cv::Mat gray = gray_of(empty);
  LandingResult gated, always;
  LandingDetector().run(gray, gated);
  LandingParams search_always;
  search_always.segments.frame_min_extent = 0.f;
  LandingDetector(search_always).run(gray, always);
  auto from_frame = [](const LandingResult& r) {
    return std::count_if(r.segments.begin(), r.segments.end(), [](const Segment& s) { return s.region == kFrameRegion; });
  };
  EXPECT_LT(ink_extent(gated.binary.mask), 240);
  EXPECT_EQ(from_frame(gated), 0);
  EXPECT_GT(from_frame(always), 0);
  EXPECT_TRUE(gated.detections.empty());
  EXPECT_TRUE(always.detections.empty());
  // A cross larger than the frame: its ink spans the frame, and it is found.
  const cv::Mat close = gray_of(clean_scene(Pattern::Cross, 1.3f * 480, 15));
  LandingResult near;
  LandingDetector().run(close, near);
  EXPECT_GE(ink_extent(near.binary.mask), 240);
  EXPECT_EQ(near.detections.size(), 1u);
  EXPECT_TRUE(SegmentFinder().frame_search_wanted(near.binary.mask));
  EXPECT_TRUE(SegmentFinder().frame_search_wanted(cv::Mat())) << "no mask: the frame is searched";
}

TEST(SegmentFinder, RegionPolygonsParseAndRejectWhatIsMalformed) {
  std::string error;
  const auto ok = parse_region("0.1,1 0.45,0.6  0.55,0.6 0.9,1", error);
  ASSERT_TRUE(ok);
  ASSERT_EQ(ok->size(), 4u);
  EXPECT_FLOAT_EQ((*ok)[1].x, 0.45f);
  EXPECT_FLOAT_EQ((*ok)[1].y, 0.6f);
  EXPECT_TRUE(parse_region("", error)->empty()) << "empty: the whole frame";
  EXPECT_FALSE(parse_region("0.1,1 0.5", error));
  EXPECT_NE(error.find("'0.5' is not a point"), std::string::npos) << error;
  EXPECT_FALSE(parse_region("0,0 1,0", error));
  EXPECT_NE(error.find("at least three points"), std::string::npos) << error;
  EXPECT_FALSE(parse_region("0,0 1.5,0 1,1", error));
  EXPECT_NE(error.find("outside the frame"), std::string::npos) << error;
  EXPECT_FALSE(parse_region("0,0 a,b 1,1", error));
}

TEST(SegmentFinder, RoadTrapezoidRunsTowardsTheVanishingPoint) {
  const RegionPolygon t = road_trapezoid({0.5f, 0.6f}, 1.0f, 0.9f);
  ASSERT_EQ(t.size(), 4u);
  EXPECT_NEAR(t[0].x, 0.0f, 1e-6f);
  EXPECT_NEAR(t[0].y, 1.0f, 1e-6f);
  EXPECT_NEAR(t[3].x, 1.0f, 1e-6f);
  // 0.9 of the way up to (0.5, 0.6): y = 1 - 0.9 * 0.4, x = 0.5 -+ 0.05.
  EXPECT_NEAR(t[1].y, 0.64f, 1e-6f);
  EXPECT_NEAR(t[1].x, 0.45f, 1e-6f);
  EXPECT_NEAR(t[2].x, 0.55f, 1e-6f);
}

TEST(SegmentFinder, TheFrameSearchKeepsToTheRegion) {
  // Two long dark bars, one in each half of the frame: with a region over the
  // left half only the left bar's edges are found.
  cv::Mat gray(480, 640, CV_8U, cv::Scalar(220));
  cv::rectangle(gray, {100, 60}, {140, 420}, cv::Scalar(20), cv::FILLED);
  cv::rectangle(gray, {500, 60}, {540, 420}, cv::Scalar(20), cv::FILLED);
  SegmentParams p;
  p.scope = SegmentScope::Frame;
  const auto all = SegmentFinder(p).in_frame(gray);
  const auto left = SegmentFinder(p, {{0.f, 0.f}, {0.5f, 0.f}, {0.5f, 1.f}, {0.f, 1.f}}).in_frame(gray);
  auto right_of_middle = [](const std::vector<Segment>& v) {
    return std::count_if(v.begin(), v.end(), [](const Segment& s) { return s.a.x > 320 || s.b.x > 320; });
  };
  EXPECT_GT(right_of_middle(all), 0);
  ASSERT_FALSE(left.empty());
  EXPECT_EQ(right_of_middle(left), 0);
  // Rings are searched only when their centre is inside the region.
  cv::circle(gray, {520, 240}, 46, cv::Scalar(20), 8);
  Ellipse ring;
  ring.center = {520, 240};
  ring.axes = {100, 100};
  p.scope = SegmentScope::Ellipses;
  EXPECT_FALSE(SegmentFinder(p).in_ellipses(gray, {ring}).empty()) << "the bar's edges inside the ring";
  EXPECT_TRUE(SegmentFinder(p, {{0.f, 0.f}, {0.5f, 0.f}, {0.5f, 1.f}}).in_ellipses(gray, {ring}).empty());
}

// --------------------------------------------------------------- LineJoiner

namespace {

// One region of radius 100 (tolerances scale with it), no refinement on the
// blank image: the joiner's geometry alone.
struct JoinFixture {
  std::vector<Ellipse> ellipses{Ellipse{{200, 200}, {200, 200}, 0.f}};
  cv::Mat gray = cv::Mat(400, 400, CV_8UC1, cv::Scalar(255));
  LineJoiner joiner{[] {
    JoinParams j;
    j.refine = false;
    return j;
  }()};
};

}  // namespace

TEST(LineJoiner, JoinsTwoCollinearSegments) {
  JoinFixture f;
  const std::vector<Segment> segments = {{{120, 180}, {170, 180}, 0}, {{185, 180}, {260, 180}, 0}};
  const JoinResult r = f.joiner.run(segments, f.ellipses, f.gray);
  ASSERT_EQ(r.lines.size(), 1u);
  EXPECT_EQ(r.lines[0].segments.size(), 2u);
  EXPECT_NEAR(r.lines[0].length(), 140.f, 0.01f);
  EXPECT_EQ(r.lines[0].region, 0);
}

TEST(LineJoiner, KeepsParallelLinesTenPixelsApart) {
  JoinFixture f;
  const std::vector<Segment> segments = {{{120, 180}, {260, 180}, 0}, {{120, 190}, {260, 190}, 0}};
  const JoinResult r = f.joiner.run(segments, f.ellipses, f.gray);
  EXPECT_EQ(r.lines.size(), 2u);
  EXPECT_TRUE(r.intersections.empty()) << "parallel lines do not intersect";
}

TEST(LineJoiner, IntersectsHorizontalAndVerticalAtTheCrossing) {
  JoinFixture f;
  const std::vector<Segment> segments = {{{130.25f, 190.5f}, {270.25f, 190.5f}, 0},
                                         {{210.75f, 120.f}, {210.75f, 260.f}, 0}};
  const JoinResult r = f.joiner.run(segments, f.ellipses, f.gray);
  ASSERT_EQ(r.lines.size(), 2u);
  ASSERT_EQ(r.intersections.size(), 1u);
  const Intersection& x = r.intersections[0];
  EXPECT_NEAR(x.point.x, 210.75f, 0.01f);
  EXPECT_NEAR(x.point.y, 190.5f, 0.01f);
  EXPECT_NEAR(x.angle_deg, 90.f, 0.01f);
  EXPECT_EQ(x.region, 0);
}

// ---------------------------------------------- PatternMatcher and the chain

namespace {

struct Case {
  Pattern pattern;
  float diameter, rotation, tilt;
};

std::string case_name(const Case& c) {
  return std::string(pattern_name(c.pattern)) + "_d" + std::to_string(int(c.diameter)) + "_r" +
         std::to_string(int(c.rotation)) + "_t" + std::to_string(int(c.tilt));
}

void expect_found(const Case& c) {
  const SceneParams p = clean_scene(c.pattern, c.diameter, c.rotation, c.tilt);
  const media::SceneTruth truth = media::scene_truth(p);
  const std::vector<Detection> found = detect(gray_of(p));
  ASSERT_EQ(found.size(), 1u) << case_name(c);
  const Detection& d = found[0];
  EXPECT_EQ(d.pattern, c.pattern) << case_name(c);
  EXPECT_LE(cv::norm(d.center - truth.center), 0.5) << case_name(c) << ": found " << d.center << " truth "
                                                     << truth.center;
  ASSERT_TRUE(d.radius_px.has_value()) << case_name(c) << ": the ring is in view";
  // A pixel or 3%: at 40 px the blurred mask's ring is ~0.7 px thin of the truth.
  EXPECT_NEAR(*d.radius_px, truth.radius_px, std::max(1.f, 0.03f * truth.radius_px)) << case_name(c);
  EXPECT_GE(d.score, 0.f);
  EXPECT_LE(d.score, 1.f);
  if (c.pattern == Pattern::Triangles) {
    ASSERT_TRUE(d.heading_deg.has_value()) << case_name(c);
    EXPECT_LE(heading_error(*d.heading_deg, *truth.heading_deg), 1.0)
        << case_name(c) << ": found " << *d.heading_deg << " truth " << *truth.heading_deg;
  } else {
    EXPECT_FALSE(d.heading_deg.has_value()) << case_name(c) << ": the cross has no heading";
  }
}

}  // namespace

// The mask rings' stand-in (LandingDetector::set_mask_rings, which another
// device's rings take): given the finder's own, the chain's ellipses and
// detections are run()'s, far pads' small rings included; given another
// list, that is what the chain sees.
TEST(LandingDetector, AMaskRingsStandInOfTheFindersOwnChangesNothing) {
  const LandingParams params;
  LandingDetector plain(params), stood_in(params);
  const EllipseFinder finder(params.ellipses);
  int calls = 0;
  stood_in.set_mask_rings([&](const cv::Mat& mask) {
    ++calls;
    return finder.mask_rings(mask);
  });
  int found = 0;
  for (float diameter : {18.f, 26.f, 90.f, 300.f}) {
    SceneParams p = clean_scene(diameter < 30.f ? Pattern::Cross : Pattern::Triangles, diameter, 23.f, 20.f);
    p.noise_sigma = 4.f;
    p.seed = uint32_t(diameter);
    const cv::Mat gray = gray_of(p);
    LandingResult a, b;
    plain.run(gray, a);
    stood_in.run(gray, b);
    ASSERT_EQ(a.ellipses.size(), b.ellipses.size()) << diameter;
    for (size_t k = 0; k < a.ellipses.size(); ++k) {
      EXPECT_EQ(a.ellipses[k].center, b.ellipses[k].center) << diameter;
      EXPECT_EQ(a.ellipses[k].axes, b.ellipses[k].axes) << diameter;
    }
    ASSERT_EQ(a.detections.size(), b.detections.size()) << diameter;
    for (size_t k = 0; k < a.detections.size(); ++k) EXPECT_EQ(a.detections[k].center, b.detections[k].center);
    found += int(a.detections.size());
  }
  EXPECT_EQ(calls, 4);
  EXPECT_GE(found, 4);
  // No mask rings at all: the 300 px pad's ring is gone, only the small-ring
  // search's small rings remain.
  LandingDetector none(params);
  none.set_mask_rings([](const cv::Mat&) { return std::vector<Ellipse>{}; });
  LandingResult r;
  none.run(gray_of(clean_scene(Pattern::Triangles, 300.f)), r);
  for (const Ellipse& e : r.ellipses) EXPECT_LE(e.mean_radius(), params.ellipses.small_ring_radius + 1.f);
  LandingResult with;
  plain.run(gray_of(clean_scene(Pattern::Triangles, 300.f)), with);
  EXPECT_TRUE(std::any_of(with.ellipses.begin(), with.ellipses.end(),
                          [](const Ellipse& e) { return e.mean_radius() > 100.f; }));
}

TEST(LandingDetector, FindsCrossAtSeveralSizesAndRotations) {
  for (float diameter : {40.f, 120.f, 300.f})
    for (float rotation : {0.f, 17.f, 45.f, 71.f}) expect_found({Pattern::Cross, diameter, rotation, 0});
}

TEST(LandingDetector, FindsTrianglesHeadingAtSeveralSizesAndRotations) {
  for (float diameter : {40.f, 120.f, 300.f})
    for (float rotation : {37.f, 90.f, 200.f, 333.f}) expect_found({Pattern::Triangles, diameter, rotation, 0});
  // Heading straight up (the base horizontal, legs symmetric about the axis).
  expect_found({Pattern::Triangles, 120, 0, 0});
}

TEST(LandingDetector, FindsTrianglesHeadingWhenTiltedForty) {
  for (float rotation : {0.f, 30.f, 180.f, 250.f}) expect_found({Pattern::Triangles, 120, rotation, 40});
}

TEST(LandingDetector, FindsCrossWhenTiltedForty) { expect_found({Pattern::Cross, 120, 30, 40}); }

TEST(LandingDetector, FindsCloseRangeCrossWithoutItsRing) {
  const SceneParams p = clean_scene(Pattern::Cross, 1.3f * 480, 15);
  const media::SceneTruth truth = media::scene_truth(p);
  ASSERT_FALSE(truth.ring_visible);
  const std::vector<Detection> found = detect(gray_of(p));
  ASSERT_EQ(found.size(), 1u);
  EXPECT_EQ(found[0].pattern, Pattern::Cross);
  // Found from the cross alone (radius_px null), or with the ring's arcs that
  // are in the frame: then with their radius.
  if (found[0].radius_px) {
    EXPECT_NEAR(*found[0].radius_px, truth.radius_px, 0.03f * truth.radius_px);
  }
  EXPECT_LE(cv::norm(found[0].center - truth.center), 0.5) << found[0].center << " truth " << truth.center;
}

// Frame `index` of the quality benchmark's set `seed` (1000 frames at
// 640x480): one detection, the truth's pattern, its centre within
// `centre_px` and (triangles) its heading within a degree; `found` is it.
static void expect_the_benchmark_pad(uint32_t seed, size_t index, double centre_px, Detection* found = nullptr) {
  SCOPED_TRACE("seed " + std::to_string(seed) + " frame " + std::to_string(index));
  const media::Scene scene = media::render_scene(media::make_benchmark_set(seed, 1000, {640, 480}).at(index));
  cv::Mat gray;
  cv::cvtColor(scene.image, gray, cv::COLOR_BGR2GRAY);
  const std::vector<Detection> detections = detect(gray);
  ASSERT_EQ(detections.size(), 1u);
  const Detection& d = detections[0];
  EXPECT_EQ(d.pattern, scene.truth.pattern);
  EXPECT_LE(cv::norm(d.center - scene.truth.center), centre_px);
  if (scene.truth.heading_deg) {
    ASSERT_TRUE(d.heading_deg.has_value());
    const float e = std::abs(*d.heading_deg - *scene.truth.heading_deg);
    EXPECT_LE(std::min(e, 360.f - e), 1.f);
  }
  if (found) *found = d;
}

TEST(LandingDetector, FindsCloseRangeTrianglesWhoseHeadingTriangleRunsOffTheFrame) {
  // Frames 477, 973 and 991 of the benchmark's second set: triangles pads
  // 530-590 px across in a 640x480 frame, two of them half in a cast shadow.
  // The heading triangle's base is out of view, so it is seen by its legs
  // alone, both cut by the frame's edge: shorter than a whole leg, and no
  // base to check the paper along. Its heading is the legs' bisector.
  for (size_t index : {477u, 973u, 991u}) expect_the_benchmark_pad(2, index, 1.0);
}

TEST(LandingDetector, FindsCloseRangeTrianglesWithoutTheirRingByTheCutHeadingTriangle) {
  // Frame 569 of the benchmark's fourth set: a triangles pad 583 px across,
  // its ring's arcs too short to fit, its heading triangle cut by the
  // frame's left edge. Without a ring the frame's figure search takes the
  // heading triangle by its two cut legs, confirmed by a small triangle.
  Detection found;
  expect_the_benchmark_pad(4, 569, 1.0, &found);
  EXPECT_FALSE(found.radius_px.has_value()) << "found without a ring";
}

TEST(LandingDetector, FindsACloseSteeplyTiltedTrianglesPadWhoseSmallTrianglesThePerspectiveShrinks) {
  // Frame 585 of the benchmark's second set: a triangles pad 583 px across
  // at 48 degrees of tilt. In the ring's affine frame the small triangle on
  // the far side looks 0.44 of the heading triangle (0.65 on the pad).
  expect_the_benchmark_pad(2, 585, 1.0);
}

TEST(LandingDetector, ACloseRingAtASteepTiltIsOffThePatternsCentreByThePerspective) {
  // Pads 470-560 px across at 51-57 degrees of tilt (frames of the
  // benchmark's second and third sets): the ring's ellipse centre lies 0.35-0.45
  // of its radius from the pattern's, past center-tolerance (0.35); the
  // tolerance grows by the perspective's shift, r sin(t) cos(t) / f.
  expect_the_benchmark_pad(2, 507, 2.0);
  expect_the_benchmark_pad(3, 246, 2.0);
  expect_the_benchmark_pad(3, 315, 2.0);
}

TEST(LandingDetector, NothingInAFrameWithOnlyDistractors) {
  for (uint32_t seed : {1u, 2u, 3u}) {
    SceneParams p;
    p.pattern = std::nullopt;
    p.distractors = 12;
    p.seed = seed;
    EXPECT_TRUE(detect(gray_of(p)).empty()) << "seed " << seed;
  }
}

TEST(LandingDetector, NothingInAPlainFrame) {
  SceneParams p;
  p.pattern = std::nullopt;
  EXPECT_TRUE(detect(gray_of(p)).empty());
}

TEST(PatternMatcher, RingsWithoutACrossGiveNothing) {
  // Plain rings drawn in the pad's proportions (outer 0.50 D, inner 0.42 D) on white.
  cv::Mat gray(480, 640, CV_8UC1, cv::Scalar(235));
  for (auto [c, d] : {std::pair{cv::Point(160, 160), 120}, {cv::Point(450, 300), 200}, {cv::Point(120, 400), 60}})
    cv::circle(gray, c, int(0.46 * d), cv::Scalar(20), int(0.08 * d), cv::LINE_AA);
  LandingDetector detector;
  LandingResult result;
  detector.run(gray, result);
  EXPECT_GE(result.ellipses.size(), 3u) << "the rings themselves are found";
  EXPECT_TRUE(result.detections.empty());
  // The matcher alone, on the chain's lines, agrees.
  EXPECT_TRUE(PatternMatcher()
                  .run(result.joined.lines, result.joined.intersections, result.ellipses, gray)
                  .empty());
}

TEST(PatternMatcher, CrossOnlyParamsIgnoreTriangles) {
  const SceneParams p = clean_scene(Pattern::Triangles, 160, 30);
  LandingParams params;
  params.match.triangles = false;
  EXPECT_TRUE(detect(gray_of(p), params).empty());
}

// frame-hough=peaks (the deterministic Hough a GPU runs too) finds the
// close-range pads the probabilistic one finds, at the same place.
TEST(LandingDetector, TheHoughByPeaksFindsCloseRangePadsToo) {
  LandingParams peaks;
  peaks.segments.frame_hough = FrameHough::Peaks;
  const LandingDetector with_peaks(peaks), with_default;
  int found = 0;
  for (const SceneParams& p : {clean_scene(Pattern::Cross, 1.3f * 480, 15), clean_scene(Pattern::Triangles, 1.25f * 480, 40),
                               clean_scene(Pattern::Cross, 1.5f * 480, 70)}) {
    const cv::Mat gray = gray_of(p);
    LandingResult a, b;
    with_default.run(gray, a);
    with_peaks.run(gray, b);
    ASSERT_EQ(a.detections.size(), b.detections.size());
    for (size_t k = 0; k < a.detections.size(); ++k) {
      EXPECT_EQ(a.detections[k].pattern, b.detections[k].pattern);
      EXPECT_LE(cv::norm(a.detections[k].center - b.detections[k].center), 0.5);
    }
    found += int(b.detections.size());
  }
  EXPECT_GE(found, 2);
}
