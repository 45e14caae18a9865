#include "lane_score.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace vgroad {

namespace {

constexpr float kPointTolerancePx = 20.f;
constexpr double kLineMatch = 0.85;

// The found line's x at frame row y, from its points (bottom to top); NaN
// outside their span.
float x_at(const vg::LaneLine& line, float y) {
  const auto& p = line.points;
  for (size_t i = 1; i < p.size(); ++i) {
    const float y0 = p[i - 1].y, y1 = p[i].y;
    if ((y <= y0 && y >= y1) || (y >= y0 && y <= y1)) {
      const float t = y1 == y0 ? 0.f : (y - y0) / (y1 - y0);
      return p[i - 1].x + t * (p[i].x - p[i - 1].x);
    }
  }
  return std::nanf("");
}

}  // namespace

double median(std::vector<double> values) {
  if (values.empty()) return std::nan("");
  std::sort(values.begin(), values.end());
  const size_t n = values.size();
  return n % 2 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
}

void LaneScore::add(const RoadTruth& truth, const std::optional<vg::Lanes>& lanes) {
  ++frames;
  for (int side = 0; side < 2; ++side) {
    const auto& truth_x = side ? truth.right_x : truth.left_x;
    const std::optional<vg::LaneLine>* found = lanes ? (side ? &lanes->right : &lanes->left) : nullptr;
    int points = 0, right = 0;
    for (size_t i = 0; i < truth.rows.size(); ++i) {
      if (std::isnan(truth_x[i])) continue;
      ++points;
      if (found && *found) {
        const float x = x_at(**found, truth.rows[i]);
        right += !std::isnan(x) && std::abs(x - truth_x[i]) < kPointTolerancePx;
      }
    }
    truth_points += points;
    correct_points += right;
    ++truth_lines;
    const bool matched = points > 0 && right >= kLineMatch * points;
    if (found && *found) {
      ++found_lines;
      if (!matched) ++false_lines;
    }
    if (!matched) {
      ++missed_lines;
      continue;
    }
    ++classified;
    colour_right += (*found)->color == (side ? truth.right_color : truth.left_color);
    type_right += (*found)->type == (side ? truth.right_type : truth.left_type);
  }
  if (lanes && lanes->left && lanes->right && lanes->offset_m)
    offset_errors_m.push_back(std::abs(*lanes->offset_m - truth.offset_m));
  if (truth.radius_m > 0 && truth.radius_m < 1000 && lanes && lanes->left && lanes->right) {
    const double found_radius = lanes->radius_m.value_or(1e9);
    radius_errors.push_back(std::abs(found_radius - truth.radius_m) / truth.radius_m);
  }
}

std::string LaneScore::summary() const {
  char text[1024];
  std::snprintf(text, sizeof text,
                "frames                     %d\n"
                "accuracy (20 px)           %.2f%%   (target >= 97%%)\n"
                "false lanes                %.2f%%   (%d of %d found; target <= 2%%)\n"
                "missed lanes               %.2f%%   (%d of %d; target <= 2%%)\n"
                "offset error median        %.3f m  (p90 %.3f m over %zu frames; target <= 0.05 m)\n"
                "radius error median        %.1f%%   (%zu frames under 1 km; target <= 10%%)\n"
                "colour right               %.2f%%   (target >= 98%%)\n"
                "type right                 %.2f%%   (target >= 98%%)\n",
                frames, 100 * accuracy(), found_lines ? 100.0 * false_lines / found_lines : 0.0, false_lines,
                found_lines, truth_lines ? 100.0 * missed_lines / truth_lines : 0.0, missed_lines, truth_lines,
                median(offset_errors_m),
                [&] {
                  auto v = offset_errors_m;
                  if (v.empty()) return std::nan("");
                  std::sort(v.begin(), v.end());
                  return v[static_cast<size_t>(0.9 * (v.size() - 1))];
                }(),
                offset_errors_m.size(), 100 * median(radius_errors), radius_errors.size(),
                classified ? 100.0 * colour_right / classified : 0.0,
                classified ? 100.0 * type_right / classified : 0.0);
  return text;
}

}  // namespace vgroad
