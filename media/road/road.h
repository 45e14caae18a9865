// Synthetic road scenes with ground truth for the lane finder: a flat road
// seen by a pinhole dash camera (vg::RoadCamera), the ego lane's two lines as
// curves of a chosen radius, the car offset in the lane, white or yellow,
// solid or dashed paint, worn paint, tree shadows, a car ahead and a change
// of pavement. Stills, and clips (the car moving forward frame by frame).
#pragma once

#include "vision/lane_types.h"
#include "vision/lane_warp.h"

#include <opencv2/core.hpp>

#include <cstdint>
#include <vector>

namespace vgroad {

struct RoadScene {
  cv::Size size{960, 540};
  vg::RoadCamera camera{900, 1.3, 2.0, {}};
  double lane_width_m = 3.7;
  double radius_m = 0;        // signed: > 0 bends right, < 0 left; 0 = straight
  double offset_m = 0;        // the vehicle's offset from the lane centre, > 0 right of it
  vg::LaneColor left_color = vg::LaneColor::Yellow, right_color = vg::LaneColor::White;
  vg::LaneType left_type = vg::LaneType::Solid, right_type = vg::LaneType::Dashed;
  double travelled_m = 0;     // how far the car has driven: moves dashes and shadows
  float wear = 0.f;           // fraction of the paint worn away, 0..1
  bool tree_shadows = false;
  bool car_ahead = false;
  bool pavement_change = false;
  uint32_t seed = 1;          // shadows, wear, noise
};

// US dashes: 3 m of paint every 12 m.
constexpr double kDashLengthM = 3.0, kDashPeriodM = 12.0;

// The truth, in the coordinates of a bird's-eye warp that starts `near_m`
// ahead of the camera (y = 0 there), like vg::warp_from_camera.
struct RoadTruth {
  vg::Polynomial2 left_m, right_m;  // x = a*y^2 + b*y + c, metres right of the vehicle
  double radius_m = 0;              // at y = 0; 0 = straight
  double offset_m = 0;              // at y = 0, > 0 right of the lane centre
  vg::LaneColor left_color{}, right_color{};
  vg::LaneType left_type{}, right_type{};
  // TuSimple-style: frame rows, and each line's x at them (NaN outside the frame).
  std::vector<float> rows, left_x, right_x;
};

// Renders the scene (BGR). Truth for the warp from near_m to far_m.
cv::Mat render_road(const RoadScene& scene, double near_m, double far_m, RoadTruth* truth = nullptr);

// A varied set: radii 100 m to straight, offsets up to 1 m, both colours and
// types, wear, shadows, cars and pavement changes, reproducible from `seed`.
std::vector<RoadScene> road_set(int count, uint32_t seed = 7);

}  // namespace vgroad
