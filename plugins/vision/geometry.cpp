#include "geometry.h"

#include <algorithm>

namespace vg {
namespace {

bool fit_tls(const std::vector<cv::Point2f>& pts, cv::Point2f& point, cv::Point2f& dir) {
  if (pts.empty()) return false;
  double mx = 0, my = 0;
  for (const auto& p : pts) mx += p.x, my += p.y;
  mx /= double(pts.size());
  my /= double(pts.size());
  double cxx = 0, cxy = 0, cyy = 0;
  for (const auto& p : pts) {
    const double x = p.x - mx, y = p.y - my;
    cxx += x * x, cxy += x * y, cyy += y * y;
  }
  const double angle = 0.5 * std::atan2(2 * cxy, cxx - cyy);
  point = {float(mx), float(my)};
  dir = {float(std::cos(angle)), float(std::sin(angle))};
  return true;
}

}  // namespace

bool fit_line_robust(std::vector<cv::Point2f>& points, float outlier, size_t min_points, cv::Point2f& point,
                     cv::Point2f& dir) {
  if (points.size() < min_points || !fit_tls(points, point, dir)) return false;
  const cv::Point2f n(-dir.y, dir.x);
  const cv::Point2f first = point;
  points.erase(std::remove_if(points.begin(), points.end(),
                              [&](const cv::Point2f& p) { return std::abs((p - first).dot(n)) > outlier; }),
               points.end());
  return points.size() >= min_points && fit_tls(points, point, dir);
}

}  // namespace vg
