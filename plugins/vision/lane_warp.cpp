#include "lane_warp.h"

#include <opencv2/imgproc.hpp>

#include <cmath>

namespace vg {

namespace {

cv::Point2f apply(const cv::Matx33d& h, cv::Point2f p) {
  const cv::Vec3d q = h * cv::Vec3d(p.x, p.y, 1.0);
  return {static_cast<float>(q[0] / q[2]), static_cast<float>(q[1] / q[2])};
}

// The warp for a source quadrilateral in pixels; checks it lies in the frame
// and is a convex, bottom-wider trapezoid-like shape.
BirdsEyeWarp make_warp(cv::Size frame_size, const std::array<cv::Point2f, 4>& source,
                       double length_m, double lane_width_m, std::string* error) {
  BirdsEyeWarp warp;
  warp.frame_size = frame_size;
  warp.source = source;
  auto fail = [&](const std::string& message) {
    if (error) *error = message;
    return warp;
  };
  if (error) error->clear();
  for (const auto& p : source) {
    if (p.x < -0.5f || p.y < -0.5f || p.x > frame_size.width - 0.5f ||
        p.y > frame_size.height - 0.5f)
      return fail("the warp's source quadrilateral falls outside the " +
                  std::to_string(frame_size.width) + "x" + std::to_string(frame_size.height) +
                  " frame");
  }
  const auto& [bl, tl, tr, br] = source;
  if (!(tl.y < bl.y && tr.y < br.y && tl.x < tr.x && bl.x < br.x))
    return fail("the warp's source quadrilateral must be bottom-left, top-left, top-right, "
                "bottom-right, with its top above its bottom");
  if (length_m <= 0 || lane_width_m <= 0) return fail("the warp needs a positive length and lane width");

  const float w = static_cast<float>(warp.size.width), h = static_cast<float>(warp.size.height);
  const float left = 0.5f * (w - warp.lane_px), right = 0.5f * (w + warp.lane_px);
  const cv::Point2f src[4] = {bl, tl, tr, br};
  const cv::Point2f dst[4] = {{left, h - 1}, {left, 0}, {right, 0}, {right, h - 1}};
  warp.to_birds_eye = cv::Matx33d(cv::getPerspectiveTransform(src, dst));
  warp.to_frame = warp.to_birds_eye.inv();
  warp.metres_per_px_x = lane_width_m / warp.lane_px;
  warp.metres_per_px_y = length_m / (h - 1);
  warp.vehicle_x_px =
      apply(warp.to_birds_eye, {0.5f * (frame_size.width - 1), frame_size.height - 1.f}).x;
  return warp;
}

}  // namespace

cv::Point2f BirdsEyeWarp::birds_eye_to_frame(cv::Point2f p) const { return apply(to_frame, p); }
cv::Point2f BirdsEyeWarp::frame_to_birds_eye(cv::Point2f p) const { return apply(to_birds_eye, p); }

BirdsEyeWarp warp_from_quad(cv::Size frame_size, const std::array<cv::Point2f, 4>& quad_fractions,
                            double length_m, double lane_width_m, std::string* error) {
  std::array<cv::Point2f, 4> source;
  for (int i = 0; i < 4; ++i) {
    source[i] = {quad_fractions[i].x * (frame_size.width - 1),
                 quad_fractions[i].y * (frame_size.height - 1)};
  }
  return make_warp(frame_size, source, length_m, lane_width_m, error);
}

BirdsEyeWarp warp_from_vanishing_point(cv::Size frame_size, cv::Point2f vanishing_point,
                                       float bottom_left_x, float bottom_right_x, float bottom_y,
                                       float top_fraction, double length_m, double lane_width_m,
                                       std::string* error) {
  const cv::Point2f bl(bottom_left_x, bottom_y), br(bottom_right_x, bottom_y);
  const cv::Point2f tl = bl + top_fraction * (vanishing_point - bl);
  const cv::Point2f tr = br + top_fraction * (vanishing_point - br);
  return warp_from_quad(frame_size, {bl, tl, tr, br}, length_m, lane_width_m, error);
}

cv::Point2d RoadCamera::project(cv::Size frame, double x_m, double z_m) const {
  const double pitch = pitch_deg * CV_PI / 180.0;
  const cv::Point2d c = principal_point == cv::Point2d() ? cv::Point2d(0.5 * (frame.width - 1), 0.5 * (frame.height - 1))
                                                         : principal_point;
  const double depth = height_m * std::sin(pitch) + z_m * std::cos(pitch);
  const double down = height_m * std::cos(pitch) - z_m * std::sin(pitch);
  return {c.x + focal_px * x_m / depth, c.y + focal_px * down / depth};
}

bool RoadCamera::back_project(cv::Size frame, cv::Point2d pixel, double& x_m, double& z_m) const {
  const double pitch = pitch_deg * CV_PI / 180.0;
  const cv::Point2d c = principal_point == cv::Point2d() ? cv::Point2d(0.5 * (frame.width - 1), 0.5 * (frame.height - 1))
                                                         : principal_point;
  // The ray in camera axes (right, down, forward), turned into road axes.
  const double rx = (pixel.x - c.x) / focal_px, ry = (pixel.y - c.y) / focal_px;
  const double s = std::sin(pitch), co = std::cos(pitch);
  const double down = ry * co + s;      // downward component of the ray (per unit forward in camera)
  const double forward = co - ry * s;
  if (down <= 1e-6) return false;
  const double t = height_m / down;
  x_m = rx * t;
  z_m = forward * t;
  return true;
}

BirdsEyeWarp warp_from_camera(cv::Size frame_size, const RoadCamera& camera, double near_m,
                              double far_m, double lane_width_m, std::string* error) {
  const double half = 0.5 * lane_width_m;
  auto pixel = [&](double x, double z) {
    const cv::Point2d p = camera.project(frame_size, x, z);
    return cv::Point2f(static_cast<float>(p.x), static_cast<float>(p.y));
  };
  if (far_m <= near_m || near_m <= 0) {
    if (error) *error = "the camera warp needs 0 < near < far";
    return {};
  }
  return make_warp(frame_size, {pixel(-half, near_m), pixel(-half, far_m), pixel(half, far_m), pixel(half, near_m)},
                   far_m - near_m, lane_width_m, error);
}

}  // namespace vg
