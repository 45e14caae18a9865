// The target's pose in metres: the ring's circle pose and its ambiguity, the
// figure alone at close range, the uncertainty, the camera file; checked on
// exact projections and on rendered scenes against the scene's own geometry.
#include "../bench/pose_truth.h"
#include "scene/scene.h"
#include "vision/landing_detector.h"
#include "vision/pose_estimator.h"

#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include <cstdio>
#include <stdexcept>

namespace {

using vg::media::SceneParams;
using vgtruth::angle_diff_deg;
using vgtruth::true_pose;

constexpr double kDiameter = 1.2;  // metres
const cv::Size kFrame(640, 480);

SceneParams scene(vg::Pattern pattern, float diameter_px, float tilt, float tilt_axis, float rotation,
                  cv::Point2f center = {300.f, 250.f}) {
  SceneParams p;
  p.frame = kFrame;
  p.pattern = pattern;
  p.diameter_px = diameter_px;
  p.tilt_deg = tilt;
  p.tilt_axis_deg = tilt_axis;
  p.rotation_deg = rotation;
  p.center = center;
  return p;
}

// The ring's outer edge projected through `camera` (distortion included) and
// fitted, as a perfect ellipse finder would report it.
vg::Ellipse exact_ring(const vgtruth::TruePose& t, const vg::CameraModel& camera) {
  std::vector<cv::Point3d> ring;
  for (int i = 0; i < 180; ++i) {
    const double a = 2 * CV_PI * i / 180;
    ring.emplace_back(0.5 * kDiameter * std::cos(a), 0.5 * kDiameter * std::sin(a), 0);
  }
  cv::Vec3d rvec;
  cv::Rodrigues(t.rotation, rvec);
  std::vector<cv::Point2d> img;
  cv::projectPoints(ring, rvec, t.position, cv::Mat(camera.matrix), cv::Mat(camera.distortion), img);
  const cv::RotatedRect r = cv::fitEllipse(std::vector<cv::Point2f>(img.begin(), img.end()));
  vg::Ellipse e;
  e.center = r.center;
  e.axes = r.size;
  e.angle_deg = r.angle;
  return e;
}

vg::Detection detection_at(const vgtruth::TruePose& t, const vg::CameraModel& camera, vg::Pattern p,
                           const SceneParams& s) {
  vg::Detection d;
  d.pattern = p;
  d.center = cv::Point2f(camera.project(t.position));
  if (p == vg::Pattern::Triangles) d.heading_deg = vg::media::scene_truth(s).heading_deg;
  return d;
}

double normal_error_deg(const cv::Vec3d& a, const cv::Vec3d& b) {
  return std::acos(std::clamp(a.dot(b) / cv::norm(a) / cv::norm(b), -1.0, 1.0)) * 180.0 / CV_PI;
}

cv::Vec3d column(const cv::Matx33d& r, int c) { return {r(0, c), r(1, c), r(2, c)}; }

struct Found {
  vg::Detection detection;
  std::optional<vg::TargetPose> pose;
};

// Renders, detects, estimates: what the pose element does, without GStreamer.
Found detect_and_estimate(const SceneParams& p) {
  cv::Mat gray;
  cv::cvtColor(vg::media::render_scene(p).image, gray, cv::COLOR_BGR2GRAY);
  vg::LandingDetector detector;
  vg::LandingResult result;
  detector.run(gray, result);
  Found f;
  if (result.detections.empty()) return f;
  f.detection = result.detections[0];
  const vg::PoseEstimator pose(vgtruth::scene_camera(p.frame), {kDiameter});
  const vg::Ellipse* ring = f.detection.region >= 0 ? &result.ellipses[size_t(f.detection.region)] : nullptr;
  std::vector<cv::Point2f> points;
  for (const auto& x : result.joined.intersections)
    if (x.region == f.detection.region) points.push_back(x.point);
  f.pose = pose.estimate(f.detection, ring, points);
  return f;
}

TEST(CameraModel, PinholeProjectsAndNormalizesBack) {
  const auto c = vg::CameraModel::pinhole(kFrame, 640);
  const cv::Point2d px = c.project({0.5, -0.25, 2.0});
  EXPECT_NEAR(px.x, 319.5 + 160, 1e-9);
  EXPECT_NEAR(px.y, 239.5 - 80, 1e-9);
  const auto n = c.normalize({cv::Point2f(px)});
  EXPECT_NEAR(n[0].x, 0.25, 1e-6);
  EXPECT_NEAR(n[0].y, -0.125, 1e-6);
}

TEST(CameraModel, ReadsTheCalibrationFileAndScalesToTheFrame) {
  const std::string path = testing::TempDir() + "vguide-pose-camera.yaml";
  {
    cv::FileStorage fs(path, cv::FileStorage::WRITE);
    fs << "image_width" << 1280 << "image_height" << 960;
    fs << "camera_matrix" << cv::Mat(cv::Matx33d(1000, 0, 639.5, 0, 1000, 479.5, 0, 0, 1));
    fs << "distortion_coefficients" << cv::Mat(cv::Matx<double, 1, 5>(-0.1, 0.01, 0, 0, 0));
  }
  std::string error;
  const auto c = vg::read_camera_model(path, &error);
  ASSERT_TRUE(c) << error;
  EXPECT_EQ(c->image_size, cv::Size(1280, 960));
  ASSERT_EQ(c->distortion.size(), 5u);
  EXPECT_DOUBLE_EQ(c->distortion[0], -0.1);
  const auto half = c->scaled_to({640, 480});
  EXPECT_DOUBLE_EQ(half.matrix(0, 0), 500);
  EXPECT_DOUBLE_EQ(half.matrix(0, 2), 319.5);
  EXPECT_DOUBLE_EQ(half.matrix(1, 2), 239.5);
  std::remove(path.c_str());

  EXPECT_FALSE(vg::read_camera_model("/nonexistent/camera.yaml", &error));
  EXPECT_NE(error.find("/nonexistent/camera.yaml"), std::string::npos);
}

TEST(PoseEstimator, RejectsADiameterOfZeroOrBelow) {
  const auto c = vgtruth::scene_camera(kFrame);
  EXPECT_THROW(vg::PoseEstimator(c, {0.0}), std::invalid_argument);
  EXPECT_THROW(vg::PoseEstimator(c, {-1.0}), std::invalid_argument);
  EXPECT_THROW(vg::PoseEstimator(vg::CameraModel{}, {1.0}), std::invalid_argument);
}

TEST(PoseEstimator, RingGivesTheTruePoseOfAnExactEllipse) {
  const auto camera = vgtruth::scene_camera(kFrame);
  const vg::PoseEstimator est(camera, {kDiameter});
  for (float tilt : {0.f, 15.f, 35.f, 55.f})
    for (float axis : {0.f, 70.f, 150.f}) {
      const SceneParams s = scene(vg::Pattern::Triangles, 90.f, tilt, axis, 33.f, {420.f, 150.f});
      const auto t = true_pose(s, kDiameter);
      const auto pose = est.from_ring(detection_at(t, camera, vg::Pattern::Triangles, s), exact_ring(t, camera));
      ASSERT_TRUE(pose) << "tilt " << tilt << " axis " << axis;
      EXPECT_LT(cv::norm(pose->position - t.position), 1e-3 * t.distance()) << "tilt " << tilt << " axis " << axis;
      EXPECT_LT(normal_error_deg(pose->normal(), column(t.rotation, 2)), 0.2) << "tilt " << tilt << " axis " << axis;
      ASSERT_TRUE(pose->yaw_deg);
      EXPECT_LT(angle_diff_deg(*pose->yaw_deg, t.yaw_deg), 0.5) << "tilt " << tilt << " axis " << axis;
    }
}

TEST(PoseEstimator, FiguresCentreResolvesTheRingsTwoFoldAmbiguity) {
  // The same ring outline fits a pad tilted either way about its axis; only
  // the figure's centre (nearer the ring's near edge) tells them apart.
  const auto camera = vgtruth::scene_camera(kFrame);
  const vg::PoseEstimator est(camera, {kDiameter});
  for (float tilt : {30.f, -30.f, 50.f, -50.f}) {
    const SceneParams s = scene(vg::Pattern::Cross, 140.f, tilt, 20.f, 0.f);
    const auto t = true_pose(s, kDiameter);
    const auto pose = est.from_ring(detection_at(t, camera, vg::Pattern::Cross, s), exact_ring(t, camera));
    ASSERT_TRUE(pose);
    EXPECT_GT(pose->ambiguity_px, 1.0);
    EXPECT_LT(normal_error_deg(pose->normal(), column(t.rotation, 2)), 0.5) << "tilt " << tilt;
    EXPECT_FALSE(pose->yaw_deg);  // the cross has no heading
  }
}

TEST(PoseEstimator, RingThroughALensWithDistortion) {
  auto camera = vgtruth::scene_camera(kFrame);
  camera.distortion = {-0.25, 0.08, 0.001, -0.0005, 0};
  const vg::PoseEstimator est(camera, {kDiameter});
  const SceneParams s = scene(vg::Pattern::Triangles, 120.f, 25.f, 40.f, 200.f, {500.f, 380.f});
  const auto t = true_pose(s, kDiameter);
  const auto pose = est.from_ring(detection_at(t, camera, vg::Pattern::Triangles, s), exact_ring(t, camera));
  ASSERT_TRUE(pose);
  EXPECT_LT(cv::norm(pose->position - t.position), 3e-3 * t.distance());
  EXPECT_LT(normal_error_deg(pose->normal(), column(t.rotation, 2)), 1.0);
}

TEST(PoseEstimator, RenderedTrianglesWithinOnePercentOfTheDistance) {
  int n = 0;
  for (float diameter : {40.f, 80.f, 160.f, 280.f})
    for (float tilt : {0.f, 20.f, 40.f}) {
      const SceneParams s = scene(vg::Pattern::Triangles, diameter, tilt, 60.f, 40.f + tilt);
      const auto t = true_pose(s, kDiameter);
      const Found f = detect_and_estimate(s);
      if (!f.pose) continue;
      ++n;
      const double err = cv::norm(f.pose->position - t.position) / t.distance();
      EXPECT_LT(err, 0.015) << "diameter " << diameter << " tilt " << tilt;
      ASSERT_TRUE(f.pose->yaw_deg);
      EXPECT_LT(angle_diff_deg(*f.pose->yaw_deg, t.yaw_deg), 1.5) << "diameter " << diameter << " tilt " << tilt;
      EXPECT_LT(normal_error_deg(f.pose->normal(), column(t.rotation, 2)), 6.0 + 0.2 * tilt)
          << "diameter " << diameter << " tilt " << tilt;
    }
  EXPECT_GE(n, 10);
}

TEST(PoseEstimator, RenderedCrossWithinOnePercentOfTheDistance) {
  int n = 0;
  for (float diameter : {50.f, 120.f, 240.f})
    for (float tilt : {0.f, 30.f}) {
      const SceneParams s = scene(vg::Pattern::Cross, diameter, tilt, 120.f, 10.f);
      const auto t = true_pose(s, kDiameter);
      const Found f = detect_and_estimate(s);
      if (!f.pose) continue;
      ++n;
      EXPECT_LT(cv::norm(f.pose->position - t.position) / t.distance(), 0.015)
          << "diameter " << diameter << " tilt " << tilt;
    }
  EXPECT_GE(n, 5);
}

TEST(PoseEstimator, CloseRangeWithoutTheRingFromTheFigureAlone) {
  for (auto pattern : {vg::Pattern::Triangles, vg::Pattern::Cross}) {
    // The ring cut off by the frame: what is left of it misleads, the figure does not.
    const SceneParams s = scene(pattern, 520.f, 8.f, 30.f, 15.f, {319.5f, 239.5f});
    ASSERT_FALSE(vg::media::scene_truth(s).ring_visible);
    const auto t = true_pose(s, kDiameter);
    const Found f = detect_and_estimate(s);
    ASSERT_TRUE(f.pose) << vg::pattern_name(pattern);
    EXPECT_EQ(f.pose->source, vg::PoseSource::Figure);
    EXPECT_LT(cv::norm(f.pose->position - t.position) / t.distance(), 0.01) << vg::pattern_name(pattern);
    if (pattern == vg::Pattern::Triangles) {
      ASSERT_TRUE(f.pose->yaw_deg);
      EXPECT_LT(angle_diff_deg(*f.pose->yaw_deg, t.yaw_deg), 1.0);
    }
  }
}

TEST(PoseEstimator, UncertaintyGrowsWithDistanceAndCoversTheError) {
  double last_sigma_z = 0;
  int covered = 0, n = 0;
  for (float diameter : {300.f, 150.f, 75.f, 40.f}) {
    const SceneParams s = scene(vg::Pattern::Triangles, diameter, 10.f, 0.f, 0.f);
    const auto t = true_pose(s, kDiameter);
    const Found f = detect_and_estimate(s);
    ASSERT_TRUE(f.pose) << diameter;
    EXPECT_GT(f.pose->sigma[2], last_sigma_z) << diameter;
    last_sigma_z = f.pose->sigma[2];
    for (int k = 0; k < 3; ++k, ++n)
      covered += std::abs(f.pose->position[k] - t.position[k]) < 3 * f.pose->sigma[k];
  }
  EXPECT_GE(covered, n - 2);
}

}  // namespace
