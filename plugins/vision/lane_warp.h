// The bird's-eye view of the road: a homography from a quadrilateral on the
// road in the input frame to a rectangle, and the metres each bird's-eye pixel
// spans. Plain C++ and OpenCV.
//
// The source quadrilateral is taken to be a rectangle on a flat road, one lane
// wide (lane_width_m) and length_m long: its bottom corners lie on the lane's
// lines near the car, its top corners on the same lines further on. So the
// metres per pixel follow from the warp itself, for any frame size.
#pragma once

#include <opencv2/core.hpp>

#include <array>
#include <string>

namespace vg {

struct BirdsEyeWarp {
  // Bottom-left, top-left, top-right, bottom-right, input frame pixels.
  std::array<cv::Point2f, 4> source;
  cv::Size frame_size;
  // The bird's-eye image: about 5.8 m either side of the lane centre, so
  // that a 100 m bend stays in view to the top.
  cv::Size size{400, 320};
  float lane_px = 128.f;     // the quadrilateral's width there (centred)
  double metres_per_px_x = 0, metres_per_px_y = 0;
  double vehicle_x_px = 200;  // where the frame's bottom centre lands (the camera's column)
  cv::Matx33d to_birds_eye, to_frame;

  // x metres right of the vehicle, y metres forward of the view's near edge.
  double x_metres(double u) const { return (u - vehicle_x_px) * metres_per_px_x; }
  double y_metres(double v) const { return (size.height - 1 - v) * metres_per_px_y; }
  double u_pixels(double x_m) const { return x_m / metres_per_px_x + vehicle_x_px; }
  double v_pixels(double y_m) const { return size.height - 1 - y_m / metres_per_px_y; }

  cv::Point2f birds_eye_to_frame(cv::Point2f p) const;
  cv::Point2f frame_to_birds_eye(cv::Point2f p) const;
};

// From a quadrilateral in fractions of the frame (bottom-left, top-left,
// top-right, bottom-right). Empty `error` when it is valid.
BirdsEyeWarp warp_from_quad(cv::Size frame_size, const std::array<cv::Point2f, 4>& quad_fractions,
                            double length_m, double lane_width_m, std::string* error = nullptr);

// From a vanishing point and the lane's two bottom corners (fractions of the
// frame): the top corners lie on the lines to the vanishing point, at
// `top_fraction` of the way from the bottom row to it.
BirdsEyeWarp warp_from_vanishing_point(cv::Size frame_size, cv::Point2f vanishing_point,
                                       float bottom_left_x, float bottom_right_x, float bottom_y,
                                       float top_fraction, double length_m, double lane_width_m,
                                       std::string* error = nullptr);

// A pinhole camera above a flat road.
struct RoadCamera {
  double focal_px = 900;         // focal length, pixels of the frame
  double height_m = 1.3;         // above the road
  double pitch_deg = 2;          // down from horizontal
  cv::Point2d principal_point;   // (0,0): the frame centre
  cv::Point2d project(cv::Size frame, double x_m, double z_m) const;  // road point -> pixel
  // Pixel -> road point (x right, z forward); false above the horizon.
  bool back_project(cv::Size frame, cv::Point2d pixel, double& x_m, double& z_m) const;
};

// From the camera: the rectangle one lane wide from near_m to far_m ahead.
BirdsEyeWarp warp_from_camera(cv::Size frame_size, const RoadCamera& camera, double near_m,
                              double far_m, double lane_width_m, std::string* error = nullptr);

}  // namespace vg

namespace vg {

// The default source quadrilateral, fractions of the frame: a dash camera at
// the car's centre line looking level down a 3.7 m lane, as in the Udacity
// clips (960x540 and 1280x720 alike); its top reaches about 20 m ahead.
inline const std::array<cv::Point2f, 4> kDefaultLaneQuad = {
    cv::Point2f(0.14f, 1.0f), cv::Point2f(0.429f, 0.65f), cv::Point2f(0.571f, 0.65f),
    cv::Point2f(0.86f, 1.0f)};
constexpr double kDefaultWarpLengthM = 20.0;
constexpr double kLaneWidthM = 3.7;  // US highway lanes

}  // namespace vg
