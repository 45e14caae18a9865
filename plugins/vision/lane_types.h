// Value types of the lane stages. Plain C++ and OpenCV: no GStreamer.
#pragma once

#include <opencv2/core.hpp>

#include <optional>
#include <string>
#include <vector>

namespace vg {

enum class LaneColor { White, Yellow };
enum class LaneType { Solid, Dashed };
enum class SteeringHint { Straight, Left, Right };

const char* lane_color_name(LaneColor color);
const char* lane_type_name(LaneType type);
const char* steering_hint_name(SteeringHint hint);

// x = a*y^2 + b*y + c.
struct Polynomial2 {
  double a = 0, b = 0, c = 0;
  double at(double y) const { return (a * y + b) * y + c; }
  double slope(double y) const { return 2 * a * y + b; }
};

// One lane line.
struct LaneLine {
  LaneColor color = LaneColor::White;
  LaneType type = LaneType::Solid;
  // Bird's-eye fit in metres: x lateral (positive right of the vehicle),
  // y forward from the near edge of the bird's-eye view (bottom of the frame).
  Polynomial2 fit_m;
  // The same line in the input frame: x = a*y^2 + b*y + c in pixels.
  Polynomial2 fit_image;
  std::vector<cv::Point2f> points;  // input frame pixels, bottom to top
  float painted_fraction = 0.f;     // how much of its length has paint: ~1 solid, ~0.25 dashed
  int n_pixels = 0;                 // mask pixels the fit was made from
};

// A straight near-field line from the Hough segments of one side.
struct StraightLaneLine {
  cv::Point2f bottom, top;  // input frame pixels
  int n_segments = 0;
};

// The ego lane in one frame.
struct Lanes {
  std::optional<LaneLine> left, right;
  std::optional<StraightLaneLine> near_left, near_right;
  std::optional<double> radius_m;  // none when straight within the fit's noise
  std::optional<double> offset_m;  // positive: the vehicle is right of the lane centre
  SteeringHint hint = SteeringHint::Straight;
  bool held = false;  // carried over from earlier frames, not found in this one
  float score = 0.f;  // [0, 1]
};

}  // namespace vg
