#include "road.h"

#include <opencv2/imgproc.hpp>

#include <cmath>
#include <limits>
#include <random>

namespace vgroad {

namespace {

constexpr double kPaintHalfWidthM = 0.075;  // 15 cm lines

// The lane centre's lateral position Z metres ahead (a parabola: the finder's
// own model, and within millimetres of the arc over 30 m for R >= 100 m).
double centre_x(const RoadScene& s, double z) {
  const double bend = s.radius_m == 0 ? 0 : z * z / (2 * s.radius_m);
  return -s.offset_m + bend;
}

struct Shadow {
  double x, z, rx, rz;
};

}  // namespace

cv::Mat render_road(const RoadScene& s, double near_m, double far_m, RoadTruth* truth) {
  constexpr int kSuper = 2;  // supersampling, against aliased far paint
  const cv::Size big(s.size.width * kSuper, s.size.height * kSuper);
  vg::RoadCamera camera = s.camera;
  camera.focal_px *= kSuper;
  cv::Mat image(big, CV_8UC3);
  std::mt19937 random(s.seed);
  std::uniform_real_distribution<double> unit(0, 1);

  std::vector<Shadow> shadows;
  if (s.tree_shadows) {
    const int n = 6 + static_cast<int>(unit(random) * 6);
    for (int i = 0; i < n; ++i) {
      // In road coordinates, so they stay put while the car moves.
      shadows.push_back({(unit(random) - 0.5) * 12, s.travelled_m + 5 + unit(random) * 35, 1 + unit(random) * 2.5,
                         0.8 + unit(random) * 3});
    }
  }
  const double pavement_from = 8 + unit(random) * 10, pavement_to = pavement_from + 6 + unit(random) * 15;
  const uint32_t wear_seed = s.seed * 2654435761u;
  // Worn paint: 0.5 m pieces of a line dropped at random, the same for the same road.
  auto worn = [&](int line, double road_z) {
    if (s.wear <= 0) return false;
    const uint32_t piece = static_cast<uint32_t>(std::floor(road_z / 0.5)) * 73856093u ^ (line * 19349663u) ^ wear_seed;
    return (piece % 1000) < s.wear * 1000;
  };

  const double half = 0.5 * s.lane_width_m;
  for (int v = 0; v < big.height; ++v) {
    cv::Vec3b* row = image.ptr<cv::Vec3b>(v);
    double x0, z;
    if (!camera.back_project(big, {0, static_cast<double>(v)}, x0, z) || z > 400) {
      for (int u = 0; u < big.width; ++u) row[u] = cv::Vec3b(235, 200, 170);  // sky
      continue;
    }
    double x1, z1;
    camera.back_project(big, {1, static_cast<double>(v)}, x1, z1);
    const double step = x1 - x0;  // metres per pixel along this row (Z is the row's)
    const double road_z = z + s.travelled_m;
    const double centre = centre_x(s, z);
    const bool concrete = s.pavement_change && z > pavement_from && z < pavement_to;
    for (int u = 0; u < big.width; ++u) {
      const double x = x0 + u * step;
      const double lateral = x - centre;  // from the lane centre
      cv::Vec3d colour = concrete ? cv::Vec3d(150, 152, 155) : cv::Vec3d(92, 94, 98);
      if (std::abs(lateral) > 3 * half + 1.5) colour = {60, 120, 95};  // verge
      // Paint: the ego lines, and the neighbouring lanes' dashed lines.
      const double lines[4] = {-half, half, -3 * half, 3 * half};
      for (int i = 0; i < 4; ++i) {
        if (std::abs(lateral - lines[i]) > kPaintHalfWidthM) continue;
        const bool ego = i < 2;
        const vg::LaneType type = i == 0 ? s.left_type : i == 1 ? s.right_type : vg::LaneType::Dashed;
        const vg::LaneColor paint = i == 0 ? s.left_color : i == 1 ? s.right_color : vg::LaneColor::White;
        if (type == vg::LaneType::Dashed && std::fmod(road_z + (ego ? 0 : 4), kDashPeriodM) > kDashLengthM) continue;
        if (worn(i, road_z)) continue;
        colour = paint == vg::LaneColor::Yellow ? cv::Vec3d(40, 190, 225) : cv::Vec3d(225, 225, 225);
      }
      for (const Shadow& sh : shadows) {
        const double dx = (x - sh.x) / sh.rx, dz = (road_z - sh.z) / sh.rz;
        if (dx * dx + dz * dz < 1) {
          colour *= 0.45;
          break;
        }
      }
      row[u] = cv::Vec3b(cv::saturate_cast<uint8_t>(colour[0]), cv::saturate_cast<uint8_t>(colour[1]),
                         cv::saturate_cast<uint8_t>(colour[2]));
    }
  }
  if (s.car_ahead) {
    // A dark car 15-25 m ahead in the ego lane, its rear as a box.
    const double z = 15 + unit(random) * 10, cx = centre_x(s, z);
    const cv::Point2d bl = camera.project(big, cx - 0.9, z), br = camera.project(big, cx + 0.9, z);
    const double height_px = (br.x - bl.x) * 1.4 / 1.8;
    const cv::Rect body(cv::Point(cvRound(bl.x), cvRound(bl.y - height_px)), cv::Point(cvRound(br.x), cvRound(bl.y)));
    cv::rectangle(image, body, cv::Scalar(40, 35, 45), cv::FILLED);
    const int light = std::max(2, body.width / 8);
    cv::rectangle(image, cv::Rect(body.x, body.y + body.height / 3, light, light), cv::Scalar(30, 30, 220), cv::FILLED);
    cv::rectangle(image, cv::Rect(body.br().x - light, body.y + body.height / 3, light, light), cv::Scalar(30, 30, 220),
                  cv::FILLED);
  }
  cv::Mat out;
  cv::resize(image, out, s.size, 0, 0, cv::INTER_AREA);
  cv::Mat noise(out.size(), CV_16SC3);
  cv::randn(noise, 0, 4);
  out.convertTo(out, CV_16SC3);
  out += noise;
  out.convertTo(out, CV_8UC3);

  if (truth) {
    const double inv_r = s.radius_m == 0 ? 0 : 1 / s.radius_m;
    // x(y) = centre_x(near + y) -/+ half, expanded in y.
    const double a = 0.5 * inv_r, b = near_m * inv_r, c = near_m * near_m * 0.5 * inv_r - s.offset_m;
    truth->left_m = {a, b, c - half};
    truth->right_m = {a, b, c + half};
    truth->radius_m = s.radius_m == 0 ? 0 : std::pow(1 + b * b, 1.5) / std::abs(2 * a);
    truth->offset_m = -c;
    truth->left_color = s.left_color, truth->right_color = s.right_color;
    truth->left_type = s.left_type, truth->right_type = s.right_type;
    truth->rows.clear(), truth->left_x.clear(), truth->right_x.clear();
    const double row_near = s.camera.project(s.size, 0, near_m).y, row_far = s.camera.project(s.size, 0, far_m).y;
    for (double row = std::min<double>(s.size.height - 1, std::floor(row_near)); row >= row_far; row -= 10) {
      double xr, z;
      s.camera.back_project(s.size, {0.5 * (s.size.width - 1), row}, xr, z);
      truth->rows.push_back(static_cast<float>(row));
      for (int side = 0; side < 2; ++side) {
        const double x = centre_x(s, z) + (side ? half : -half);
        const double u = s.camera.project(s.size, x, z).x;
        const bool inside = u >= 0 && u <= s.size.width - 1;
        (side ? truth->right_x : truth->left_x)
            .push_back(inside ? static_cast<float>(u) : std::numeric_limits<float>::quiet_NaN());
      }
    }
  }
  return out;
}

std::vector<RoadScene> road_set(int count, uint32_t seed) {
  std::mt19937 random(seed);
  std::uniform_real_distribution<double> unit(0, 1);
  std::vector<RoadScene> scenes;
  for (int i = 0; i < count; ++i) {
    RoadScene s;
    // Radii log-uniform 100 m .. 10 km either way, a fifth straight.
    if (unit(random) < 0.2) {
      s.radius_m = 0;
    } else {
      s.radius_m = std::exp(std::log(100.0) + unit(random) * (std::log(10000.0) - std::log(100.0)));
      if (unit(random) < 0.5) s.radius_m = -s.radius_m;
    }
    s.offset_m = (unit(random) * 2 - 1) * 1.0;
    s.left_color = unit(random) < 0.5 ? vg::LaneColor::Yellow : vg::LaneColor::White;
    s.right_color = unit(random) < 0.2 ? vg::LaneColor::Yellow : vg::LaneColor::White;
    s.left_type = unit(random) < 0.5 ? vg::LaneType::Solid : vg::LaneType::Dashed;
    s.right_type = unit(random) < 0.5 ? vg::LaneType::Solid : vg::LaneType::Dashed;
    s.travelled_m = unit(random) * kDashPeriodM;
    s.wear = unit(random) < 0.3 ? static_cast<float>(0.1 + 0.2 * unit(random)) : 0.f;
    s.tree_shadows = unit(random) < 0.3;
    s.car_ahead = unit(random) < 0.3;
    s.pavement_change = unit(random) < 0.2;
    s.seed = seed * 1000 + i;
    scenes.push_back(s);
  }
  return scenes;
}

}  // namespace vgroad
