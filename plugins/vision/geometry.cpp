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

namespace {

// Fitzgibbon's direct fit (A x^2 + B xy + C y^2 + D x + E y + F = 0 with
// 4AC - B^2 = 1), split as Halir and Flusser split it: the linear part
// (D, E, F) is eliminated, which leaves a 3 x 3 eigenproblem whose one
// eigenvector with 4AC - B^2 > 0 is the ellipse. The points are centred and
// scaled first, so the sums stay well conditioned.
template <class P>
cv::RotatedRect direct_fit(const std::vector<P>& points) {
  const size_t n = points.size();
  if (n < 5) return {};
  double mx = 0, my = 0;
  for (const P& p : points) mx += double(p.x), my += double(p.y);
  mx /= double(n), my /= double(n);
  double spread = 0;
  for (const P& p : points) spread += std::abs(double(p.x) - mx) + std::abs(double(p.y) - my);
  const double scale = spread > 0 ? 0.5 * spread / double(n) : 1.0;
  // Sums of x^i y^j, i + j <= 4, of the normalised points.
  double s[5][5] = {};
  for (const P& p : points) {
    const double x = (double(p.x) - mx) / scale, y = (double(p.y) - my) / scale;
    const double xx = x * x, yy = y * y;
    s[0][0] += 1, s[1][0] += x, s[0][1] += y;
    s[2][0] += xx, s[1][1] += x * y, s[0][2] += yy;
    s[3][0] += xx * x, s[2][1] += xx * y, s[1][2] += x * yy, s[0][3] += yy * y;
    s[4][0] += xx * xx, s[3][1] += xx * x * y, s[2][2] += xx * yy, s[1][3] += x * yy * y, s[0][4] += yy * yy;
  }
  // Quadratic terms q = (x^2, xy, y^2), linear terms l = (x, y, 1).
  const int qi[3][2] = {{2, 0}, {1, 1}, {0, 2}}, li[3][2] = {{1, 0}, {0, 1}, {0, 0}};
  cv::Matx33d s1, s2, s3;
  for (int r = 0; r < 3; ++r)
    for (int k = 0; k < 3; ++k) {
      s1(r, k) = s[qi[r][0] + qi[k][0]][qi[r][1] + qi[k][1]];
      s2(r, k) = s[qi[r][0] + li[k][0]][qi[r][1] + li[k][1]];
      s3(r, k) = s[li[r][0] + li[k][0]][li[r][1] + li[k][1]];
    }
  bool invertible = true;
  const cv::Matx33d s3_inv = s3.inv(cv::DECOMP_LU, &invertible);
  if (!invertible) return {};
  const cv::Matx33d t = -(s3_inv * s2.t());
  const cv::Matx33d m = s1 + s2 * t;
  // The constraint's inverse applied: rows (m2 / 2, -m1, m0 / 2).
  cv::Matx33d e;
  for (int k = 0; k < 3; ++k) e(0, k) = 0.5 * m(2, k), e(1, k) = -m(1, k), e(2, k) = 0.5 * m(0, k);
  // Its eigenvalues: the real roots of the characteristic cubic.
  const double tr = e(0, 0) + e(1, 1) + e(2, 2);
  const double minors = e(0, 0) * e(1, 1) - e(0, 1) * e(1, 0) + e(0, 0) * e(2, 2) - e(0, 2) * e(2, 0) +
                        e(1, 1) * e(2, 2) - e(1, 2) * e(2, 1);
  const double det = cv::determinant(e);
  cv::Vec3d roots;
  const int count = cv::solveCubic(cv::Vec4d(1.0, -tr, minors, -det), roots);
  cv::Vec3d best;
  double best_c = 0;
  for (int k = 0; k < count; ++k) {
    const cv::Matx33d a = e - roots[k] * cv::Matx33d::eye();
    const cv::Vec3d r0(a(0, 0), a(0, 1), a(0, 2)), r1(a(1, 0), a(1, 1), a(1, 2)), r2(a(2, 0), a(2, 1), a(2, 2));
    // The null vector: the longest cross product of two rows.
    cv::Vec3d v = r0.cross(r1);
    for (const cv::Vec3d& w : {r0.cross(r2), r1.cross(r2)})
      if (w.dot(w) > v.dot(v)) v = w;
    const double len = std::sqrt(v.dot(v));
    if (!(len > 0)) continue;
    v *= 1.0 / len;
    const double c = 4 * v[0] * v[2] - v[1] * v[1];
    if (c > best_c) best_c = c, best = v;
  }
  if (!(best_c > 0)) return {};
  const cv::Vec3d lin = t * best;
  const double A = best[0], B = best[1], C = best[2], D = lin[0], E = lin[1], F = lin[2];
  // The centre, and the conic's value there.
  const double den = 4 * A * C - B * B;
  const double x0 = (B * E - 2 * C * D) / den, y0 = (B * D - 2 * A * E) / den;
  const double f0 = A * x0 * x0 + B * x0 * y0 + C * y0 * y0 + D * x0 + E * y0 + F;
  // The quadratic form's eigenvalues and the first one's direction.
  const double half = 0.5 * (A + C), root = std::sqrt(0.25 * (A - C) * (A - C) + 0.25 * B * B);
  const double l1 = half - root, l2 = half + root;  // l1 <= l2: the first axis is the longer
  if (!(-f0 / l1 > 0) || !(-f0 / l2 > 0)) return {};
  // As cv::fitEllipseDirect gives it: the width is the shorter axis, its
  // direction (l2's eigenvector) the angle, in [0, 180).
  const double theta = 0.5 * std::atan2(B, A - C);
  const double angle = std::fmod(theta * 180.0 / CV_PI + 360.0, 180.0);
  const double a1 = std::sqrt(-f0 / l1) * scale, a2 = std::sqrt(-f0 / l2) * scale;
  return {cv::Point2f(float(x0 * scale + mx), float(y0 * scale + my)), cv::Size2f(float(2 * a2), float(2 * a1)),
          float(angle)};
}

}  // namespace

cv::RotatedRect fit_ellipse_direct(const std::vector<cv::Point>& points) { return direct_fit(points); }
cv::RotatedRect fit_ellipse_direct(const std::vector<cv::Point2f>& points) { return direct_fit(points); }

}  // namespace vg
