// The true pose of a rendered landing scene, computed from its SceneParams
// the way media/scene/scene.cpp places the pad: a pinhole camera with focal =
// frame width and principal point ((W-1)/2, (H-1)/2), the pad centre at depth
// 1 on the ray through params.center, its diameter diameter_px / f there, the
// pad rotated by tilt (Rodrigues about the tilt axis) after the in-plane spin.
// With a physical diameter D, everything scales by D / (diameter_px / f).
// Shared by the pose tests and benchmarks.
#pragma once

#include "scene/scene.h"
#include "vision/pose_estimator.h"

#include <opencv2/calib3d.hpp>

#include <cmath>

namespace vgtruth {

struct TruePose {
  cv::Vec3d position;    // metres, camera frame
  cv::Matx33d rotation;  // columns: pattern right, down, normal (as vg::TargetPose)
  double yaw_deg = 0;    // as vg::TargetPose::yaw_deg
  double distance() const { return cv::norm(position); }
};

inline vg::CameraModel scene_camera(cv::Size frame) {
  return vg::CameraModel::pinhole(frame, double(frame.width));
}

inline TruePose true_pose(const vg::media::SceneParams& p, double diameter_m) {
  const double f = p.frame.width;
  const cv::Point2d pp(0.5 * (p.frame.width - 1), 0.5 * (p.frame.height - 1));
  const cv::Vec3d centre((p.center.x - pp.x) / f, (p.center.y - pp.y) / f, 1.0);
  const double d_world = p.diameter_px / f;
  const double axis = p.tilt_axis_deg * CV_PI / 180.0;
  cv::Matx33d tilt;
  cv::Rodrigues(cv::Vec3d(std::cos(axis), std::sin(axis), 0) * (p.tilt_deg * CV_PI / 180.0), tilt);
  const double r = p.rotation_deg * CV_PI / 180.0;
  const cv::Matx33d spin(std::cos(r), -std::sin(r), 0, std::sin(r), std::cos(r), 0, 0, 0, 1);
  TruePose t;
  t.position = centre * (diameter_m / d_world);
  t.rotation = tilt * spin;
  t.yaw_deg = vg::yaw_from_rotation(t.rotation);
  return t;
}

// Smallest difference between two angles, degrees.
inline double angle_diff_deg(double a, double b) {
  double d = std::fmod(std::abs(a - b), 360.0);
  return d > 180.0 ? 360.0 - d : d;
}

}  // namespace vgtruth
