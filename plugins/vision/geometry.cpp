#include "geometry.h"

#include <algorithm>
#include <limits>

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

BandStats ring_band(const cv::Mat& gray, const Ellipse& ring, float fraction, int samples) {
  const float th = ring.angle_deg * float(CV_PI) / 180.f, c = std::cos(th), s = std::sin(th);
  const float a = 0.5f * ring.axes.width * fraction, b = 0.5f * ring.axes.height * fraction;
  std::vector<float> g;
  g.reserve(size_t(samples));
  for (int k = 0; k < samples; ++k) {
    const float t = 2.f * float(CV_PI) * float(k) / float(samples);
    const float u = a * std::cos(t), v = b * std::sin(t);
    const float level = bilinear(gray, ring.center + cv::Point2f(u * c - v * s, u * s + v * c));
    if (level >= 0.f) g.push_back(level);
  }
  BandStats out;
  if (g.size() < size_t(samples / 2) || g.size() < 3) return out;
  // Neighbours round the circle; a gap where points fell off the frame counts
  // as one step, which a median does not mind.
  std::vector<float> steps(g.size());
  for (size_t k = 0; k < g.size(); ++k) steps[k] = std::abs(g[(k + 1) % g.size()] - g[k]);
  const auto mid = [](std::vector<float>& v) {
    std::nth_element(v.begin(), v.begin() + long(v.size() / 2), v.end());
    return v[v.size() / 2];
  };
  out.step = mid(steps);
  out.level = mid(g);
  return out;
}

float ring_interior_roughness(const cv::Mat& gray, const Ellipse& ring) {
  constexpr float kMinRingContrast = 12.f;  // grey levels
  const BandStats band = ring_band(gray, ring, 0.76f);
  if (band.step < 0.f) return -1.f;
  // The ring's ink: the darkest (or lightest) of a few circles across where
  // the ring can be (a printed ring from 0.84 to 1; a ring drawn as a line just
  // inside the outer edge the contour followed).
  const float r = ring.mean_radius();
  float dark = 256.f, light = -1.f;
  for (float f : {0.88f, 0.92f, 0.96f, r > 2.f ? 1.f - 1.f / r : 0.5f}) {
    const BandStats b = ring_band(gray, ring, f, 24);
    if (b.level < 0.f) continue;
    dark = std::min(dark, b.level);
    light = std::max(light, b.level);
  }
  if (light < 0.f) return -1.f;
  // Dark ink on paper, or light ink on a dark pad (invert).
  const float contrast = std::max(band.level - dark, light - band.level);
  // The inside as dark as the ring is no ring with paper inside: the hole an
  // adaptive threshold leaves in the middle of a thick bar, for one.
  if (contrast < kMinRingContrast) return std::numeric_limits<float>::infinity();
  // The first 3 grey levels of a step are the sensor's noise.
  return std::max(0.f, band.step - 3.f) / contrast;
}

}  // namespace vg
