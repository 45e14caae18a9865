#include "render/pattern_geometry.h"

#include <cmath>

namespace vg::media {

namespace {

// Isosceles triangle with its apex at `apex`, its axis (apex -> base) pointing
// `axis_deg` clockwise from up.
std::vector<cv::Point2d> isosceles(cv::Point2d apex, double axis_deg, double leg, double base) {
  const double half_base = 0.5 * base;
  const double height = std::sqrt(leg * leg - half_base * half_base);
  const cv::Point2d axis = direction_clockwise_from_up(axis_deg);
  const cv::Point2d across(-axis.y, axis.x);
  const cv::Point2d base_mid = apex + height * axis;
  return {apex, base_mid + half_base * across, base_mid - half_base * across};
}

PatternGeometry make_cross() {
  PatternGeometry g;
  const double a = 0.32;  // half the bar length
  const double w = 0.07;  // half the bar width
  // The two bars as one 12-vertex outline, so vector outputs have no overlap.
  g.polygons.push_back({{-w, -a}, {w, -a}, {w, -w}, {a, -w}, {a, w}, {w, w},
                        {w, a}, {-w, a}, {-w, w}, {-a, w}, {-a, -w}, {-w, -w}});
  return g;
}

PatternGeometry make_triangles() {
  PatternGeometry g;
  const auto heading = isosceles({0, 0}, 0.0, 0.34, 0.17);
  g.polygons.push_back(heading);
  for (double axis_deg : {135.0, 225.0}) {
    const cv::Point2d apex = 0.08 * direction_clockwise_from_up(axis_deg);
    g.polygons.push_back(isosceles(apex, axis_deg, 0.22, 0.11));
  }
  g.has_heading = true;
  g.heading_apex = heading[0];
  g.heading_base_mid = 0.5 * (heading[1] + heading[2]);
  return g;
}

}  // namespace

cv::Point2d direction_clockwise_from_up(double deg) {
  const double r = deg * CV_PI / 180.0;
  return {std::sin(r), -std::cos(r)};
}

const PatternGeometry& pattern_geometry(Pattern p) {
  static const PatternGeometry cross = make_cross();
  static const PatternGeometry triangles = make_triangles();
  return p == Pattern::Cross ? cross : triangles;
}

const char* pattern_label(Pattern p) {
  switch (p) {
    case Pattern::Cross: return "cross";
    case Pattern::Triangles: return "triangles";
  }
  return "unknown";
}

}  // namespace vg::media
