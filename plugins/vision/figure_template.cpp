#include "figure_template.h"

#include "geometry.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

namespace vg {
namespace {

constexpr float kDeg = float(CV_PI) / 180.f;
constexpr int kSide = 25;           // template samples across the compared disc
constexpr float kReach = 0.8f;      // compared disc radius, in ring radii (inside the ring's hole)
constexpr float kStepDeg = 4.f;     // rotation step of the templates

// Sample positions of the compared disc, in ring radii.
const std::vector<cv::Point2f>& disc_points() {
  static const std::vector<cv::Point2f> points = [] {
    std::vector<cv::Point2f> p;
    for (int y = 0; y < kSide; ++y)
      for (int x = 0; x < kSide; ++x) {
        const cv::Point2f q((float(x) - 0.5f * (kSide - 1)) * 2.f * kReach / (kSide - 1),
                            (float(y) - 0.5f * (kSide - 1)) * 2.f * kReach / (kSide - 1));
        if (q.dot(q) <= kReach * kReach) p.push_back(q);
      }
    return p;
  }();
  return points;
}

bool in_triangle(cv::Point2f p, cv::Point2f a, cv::Point2f b, cv::Point2f c) {
  auto side = [](cv::Point2f o, cv::Point2f u, cv::Point2f v) { return (u - o).cross(v - o); };
  const float d1 = side(a, b, p), d2 = side(b, c, p), d3 = side(c, a, p);
  return !((d1 < 0 || d2 < 0 || d3 < 0) && (d1 > 0 || d2 > 0 || d3 > 0));
}

// A pattern's figure at one rotation, its shapes placed once; lengths in ring
// radii (PATTERNS.md's D = 2).
class Drawing {
 public:
  Drawing(Pattern pattern, float rotation_deg) : cross_(pattern == Pattern::Cross) {
    if (cross_) {
      c_ = std::cos(rotation_deg * kDeg), s_ = std::sin(rotation_deg * kDeg);
      return;
    }
    place(0, {0, 0}, rotation_deg, 0.68f, 0.34f);
    int k = 1;
    for (float side : {135.f, 225.f}) {
      const float axis = rotation_deg + side;
      place(k++, cv::Point2f(0.16f * std::sin(axis * kDeg), -0.16f * std::cos(axis * kDeg)), axis, 0.44f, 0.22f);
    }
  }
  bool ink(cv::Point2f p) const {
    if (cross_) {
      const float x = p.x * c_ + p.y * s_, y = -p.x * s_ + p.y * c_;
      return (std::abs(x) <= 0.64f && std::abs(y) <= 0.14f) || (std::abs(y) <= 0.64f && std::abs(x) <= 0.14f);
    }
    for (const auto& t : triangles_)
      if (in_triangle(p, t[0], t[1], t[2])) return true;
    return false;
  }

 private:
  // An isosceles triangle with its apex at `apex`, its axis (apex to base)
  // along `axis_deg` clockwise from up.
  void place(int k, cv::Point2f apex, float axis_deg, float leg, float base) {
    const cv::Point2f u(std::sin(axis_deg * kDeg), -std::cos(axis_deg * kDeg)), n(-u.y, u.x);
    const float h = std::sqrt(leg * leg - 0.25f * base * base);
    const cv::Point2f mid = apex + h * u;
    triangles_[k] = {apex, mid + 0.5f * base * n, mid - 0.5f * base * n};
  }
  bool cross_;
  float c_ = 1.f, s_ = 0.f;
  std::array<std::array<cv::Point2f, 3>, 3> triangles_{};
};

// Zero-mean, unit-norm template: paper 1, ink 0, each sample the coverage of
// a 3x3 grid within its cell (the figure's edges are soft at this size).
std::vector<float> render(Pattern pattern, float rotation_deg) {
  const Drawing drawing(pattern, rotation_deg);
  const auto& points = disc_points();
  const float cell = 2.f * kReach / (kSide - 1);
  std::vector<float> t(points.size());
  double sum = 0;
  for (size_t i = 0; i < points.size(); ++i) {
    int paper = 0;
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx)
        paper += !drawing.ink(points[i] + cv::Point2f(dx * cell / 3.f, dy * cell / 3.f));
    t[i] = float(paper) / 9.f;
    sum += t[i];
  }
  const float mean = float(sum / double(t.size()));
  double norm = 0;
  for (float& v : t) v -= mean, norm += double(v) * v;
  const float inv = norm > 0 ? float(1.0 / std::sqrt(norm)) : 0.f;
  for (float& v : t) v *= inv;
  return t;
}

// The blurred bank's drawings: the pattern, ring included, as paper coverage
// on a grid of the disc's spacing reaching 1.5 ring radii (past the ring and
// its blur), each cell the coverage of a 3 x 3 grid within it.
constexpr float kRingInner = 0.84f;   // the ring's inner radius, in ring radii (PATTERNS.md)
constexpr float kRasterReach = 1.5f;  // ring radii
constexpr int kRasterHalf = (kSide - 1) / 2 + 11;  // cells: (1.5 - 0.8) / (1.6 / 24) rounded up
cv::Mat pattern_raster(const Drawing& drawing) {
  const float cell = 2.f * kReach / (kSide - 1);
  static_assert(float(kRasterHalf) * (2.f * kReach / (kSide - 1)) >= kRasterReach, "the raster reaches past the ring");
  const int side = 2 * kRasterHalf + 1;
  cv::Mat raster(side, side, CV_32F);
  for (int y = 0; y < side; ++y)
    for (int x = 0; x < side; ++x) {
      const cv::Point2f at(float(x - kRasterHalf) * cell, float(y - kRasterHalf) * cell);
      int paper = 0;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const cv::Point2f p = at + cv::Point2f(dx * cell / 3.f, dy * cell / 3.f);
          const float r2 = p.dot(p);
          paper += !((r2 >= kRingInner * kRingInner && r2 <= 1.f) || drawing.ink(p));
        }
      raster.at<float>(y, x) = float(paper) / 9.f;
    }
  return raster;
}

// A raster seen through a blur of `sigma` ring radii, sampled at the disc's
// points (grid nodes), less its mean, of unit norm (zero when flat).
std::vector<float> blurred_template(const cv::Mat& raster, float sigma) {
  const float cell = 2.f * kReach / (kSide - 1);
  cv::Mat blurred;
  cv::GaussianBlur(raster, blurred, cv::Size(0, 0), sigma / cell, sigma / cell, cv::BORDER_REPLICATE);
  const auto& points = disc_points();
  std::vector<float> t(points.size());
  double sum = 0, norm = 0;
  for (size_t i = 0; i < points.size(); ++i) {
    t[i] = blurred.at<float>(kRasterHalf + int(std::lround(points[i].y / cell)),
                             kRasterHalf + int(std::lround(points[i].x / cell)));
    sum += t[i];
  }
  const float mean = float(sum / double(t.size()));
  for (float& v : t) v -= mean, norm += double(v) * v;
  const float inv = norm > 1e-12 ? float(1.0 / std::sqrt(norm)) : 0.f;
  for (float& v : t) v *= inv;
  return t;
}

// The disc's points in radial bands one sample spacing wide, out from the
// centre, with each point's radius less its band's mean radius.
struct RadialBands {
  std::vector<int> band;       // per point
  std::vector<float> offset;   // per point: radius - the band's mean radius
  std::vector<double> spread;  // per band: the sum of offset^2 (0: one radius)
  int count = 0;
  double plane_norm = 0;       // the sum of x^2 over the points (the same as of y^2)
};
const RadialBands& radial_bands() {
  static const RadialBands bands = [] {
    const float cell = 2.f * kReach / (kSide - 1);
    RadialBands b;
    std::vector<float> radius;
    for (const cv::Point2f& p : disc_points()) {
      b.plane_norm += double(p.x) * p.x;
      radius.push_back(std::sqrt(p.dot(p)));
      b.band.push_back(int(radius.back() / cell + 0.5f));
      b.count = std::max(b.count, b.band.back() + 1);
    }
    std::vector<double> sum(size_t(b.count), 0.0);
    std::vector<int> n(size_t(b.count), 0);
    for (size_t i = 0; i < radius.size(); ++i) sum[size_t(b.band[i])] += radius[i], ++n[size_t(b.band[i])];
    b.spread.assign(size_t(b.count), 0.0);
    for (size_t i = 0; i < radius.size(); ++i) {
      b.offset.push_back(radius[i] - float(sum[size_t(b.band[i])] / n[size_t(b.band[i])]));
      b.spread[size_t(b.band[i])] += double(b.offset.back()) * b.offset.back();
    }
    return b;
  }();
  return bands;
}

// `t` less its radially symmetric part and its plane, of unit norm; returns
// the norm of what was left (for a unit `t`, its share), 0 when nothing is.
// The symmetric part is, on each band, `t`'s mean and its slope across the
// band: any ring, whatever its width, blur and steepness, and a round speck
// or blob in its middle, are that part. The plane is a lighting gradient
// across the pad. What is left is a figure's arms and points.
float without_symmetric(std::vector<float>& t) {
  const RadialBands& b = radial_bands();
  thread_local std::vector<double> sum, slope;
  thread_local std::vector<int> n;
  sum.assign(size_t(b.count), 0.0);
  slope.assign(size_t(b.count), 0.0);
  n.assign(size_t(b.count), 0);
  CV_Assert(b.band.size() == t.size());
  for (size_t i = 0; i < t.size(); ++i) {
    const size_t k = size_t(b.band[i]);
    sum[k] += t[i], slope[k] += double(t[i]) * b.offset[i], ++n[k];
  }
  for (int k = 0; k < b.count; ++k) {
    sum[size_t(k)] /= std::max(1, n[size_t(k)]);
    slope[size_t(k)] = b.spread[size_t(k)] > 1e-9 ? slope[size_t(k)] / b.spread[size_t(k)] : 0.0;
  }
  double norm = 0;
  for (size_t i = 0; i < t.size(); ++i) {
    const size_t k = size_t(b.band[i]);
    t[i] -= float(sum[k] + slope[k] * b.offset[i]);
  }
  // ...and its plane: x and y are orthogonal to every band's mean and
  // slope (the disc's points are symmetric), and to each other.
  const auto& points = disc_points();
  double tx = 0, ty = 0;
  for (size_t i = 0; i < t.size(); ++i) tx += double(t[i]) * points[i].x, ty += double(t[i]) * points[i].y;
  for (size_t i = 0; i < t.size(); ++i)
    t[i] -= float(tx / b.plane_norm * points[i].x + ty / b.plane_norm * points[i].y);
  for (size_t i = 0; i < t.size(); ++i) norm += double(t[i]) * t[i];
  if (norm < 1e-12) return 0.f;
  const float inv = float(1.0 / std::sqrt(norm));
  for (float& v : t) v *= inv;
  return float(std::sqrt(norm));
}

// Four lanes of dot product (the bank is a few hundred templates of a few
// hundred samples).
float dot(const float* a, const float* b, size_t n) {
  float l0 = 0, l1 = 0, l2 = 0, l3 = 0;
  size_t i = 0;
  for (; i + 4 <= n; i += 4) l0 += a[i] * b[i], l1 += a[i + 1] * b[i + 1], l2 += a[i + 2] * b[i + 2], l3 += a[i + 3] * b[i + 3];
  for (; i < n; ++i) l0 += a[i] * b[i];
  return (l0 + l1) + (l2 + l3);
}

}  // namespace

const BlurredFigureBank& blurred_figure_bank() {
  static const BlurredFigureBank b = [] {
    BlurredFigureBank k;
    k.blurs = {0.12f, 0.20f, 0.28f};
    k.step_deg = kStepDeg;
    k.cross.resize(k.blurs.size());
    k.triangles.resize(k.blurs.size());
    auto add = [&](Pattern pattern, float rotation, std::vector<std::vector<std::vector<float>>>& out) {
      const Drawing drawing(pattern, rotation);
      const cv::Mat raster = pattern_raster(drawing);
      for (size_t l = 0; l < k.blurs.size(); ++l) {
        std::vector<float> t = blurred_template(raster, k.blurs[l]);
        CV_Assert(without_symmetric(t) > 0.f);
        out[l].push_back(std::move(t));
      }
    };
    for (float r = 0.f; r < 90.f; r += kStepDeg) add(Pattern::Cross, r, k.cross);
    for (float r = 0.f; r < 360.f; r += kStepDeg) add(Pattern::Triangles, r, k.triangles);
    const RadialBands& bands = radial_bands();
    k.band = bands.band;
    k.offset = bands.offset;
    k.spread = bands.spread;
    k.plane_norm = bands.plane_norm;
    return k;
  }();
  return b;
}

const FigureBank& figure_bank() {
  static const FigureBank b = [] {
    FigureBank k;
    k.points = disc_points();
    k.step_deg = kStepDeg;
    for (float r = 0.f; r < 90.f; r += kStepDeg) k.cross.push_back(render(Pattern::Cross, r));
    for (float r = 0.f; r < 360.f; r += kStepDeg) k.triangles.push_back(render(Pattern::Triangles, r));
    return k;
  }();
  return b;
}

namespace {

// The ring's affine frame: a point in ring radii (the disc's, the axis') to
// the image.
struct RingFrame {
  explicit RingFrame(const Ellipse& ring)
      : center(ring.center), a(0.5f * ring.axes.width), b(0.5f * ring.axes.height),
        c(std::cos(ring.angle_deg * kDeg)), s(std::sin(ring.angle_deg * kDeg)) {}
  cv::Point2f operator()(cv::Point2f q) const {
    const float x = q.x * a, y = q.y * b;
    return center + cv::Point2f(x * c - y * s, x * s + y * c);
  }
  cv::Point2f center;
  float a, b, c, s;
};

// The best of a bank's correlations, refined between steps by a parabola
// through the best and its neighbours (the bank wraps round).
void best_of(const std::vector<float>& c, float& score, float& rotation_deg) {
  size_t best = 0;
  for (size_t k = 0; k < c.size(); ++k)
    if (c[k] > c[best]) best = k;
  const size_t n = c.size();
  const float l = c[(best + n - 1) % n], m = c[best], r = c[(best + 1) % n];
  const float den = l - 2.f * m + r;
  const float off = den < 0.f ? 0.5f * (l - r) / den : 0.f;
  score = m;
  rotation_deg = (float(best) + off) * kStepDeg;
}

std::vector<float> correlations(const std::vector<std::vector<float>>& bank, const std::vector<float>& patch) {
  std::vector<float> c(bank.size());
  for (size_t k = 0; k < bank.size(); ++k) {
    float dot = 0;
    for (size_t i = 0; i < patch.size(); ++i) dot += patch[i] * bank[k][i];
    c[k] = dot;
  }
  return c;
}

}  // namespace

namespace {

// The disc's samples inside `ring`, less their mean and of unit norm; false
// when the ring runs off the frame or the inside spreads less than
// `min_contrast` grey levels.
bool disc_patch(const cv::Mat& gray, const Ellipse& ring, float min_contrast, std::vector<float>& patch,
                float* rms = nullptr) {
  const RingFrame to_image(ring);
  const auto& points = disc_points();
  patch.resize(points.size());
  float lo = 255.f, hi = 0.f;
  double sum = 0;
  for (size_t i = 0; i < points.size(); ++i) {
    const float v = bilinear(gray, to_image(points[i]));
    if (v < 0.f) return false;  // the ring runs off the frame
    patch[i] = v;
    lo = std::min(lo, v), hi = std::max(hi, v);
    sum += v;
  }
  if (hi - lo < min_contrast) return false;  // a plain inside: a ring without a figure
  const float mean = float(sum / double(patch.size()));
  double norm = 0;
  for (float& v : patch) v -= mean, norm += double(v) * v;
  for (float& v : patch) v *= float(1.0 / std::sqrt(norm));
  if (rms) *rms = float(std::sqrt(norm / double(patch.size())));
  return true;
}

// The heading of a triangles template's rotation, mapped into the image by
// the ring's affine frame.
float image_heading(const Ellipse& ring, float rotation_deg) {
  const RingFrame to_image(ring);
  const cv::Point2f axis(std::sin(rotation_deg * kDeg), -std::cos(rotation_deg * kDeg));
  const cv::Point2f image_axis = to_image(axis) - ring.center;
  float heading = std::atan2(image_axis.x, -image_axis.y) / kDeg;
  if (heading < 0.f) heading += 360.f;
  return heading >= 360.f ? heading - 360.f : heading;
}

}  // namespace

std::optional<FigureMatch> match_figure(const cv::Mat& gray, const Ellipse& ring, bool cross, bool triangles,
                                        float min_contrast) {
  CV_Assert(gray.type() == CV_8UC1);
  if (!cross && !triangles) return std::nullopt;
  std::vector<float> patch;
  if (!disc_patch(gray, ring, min_contrast, patch)) return std::nullopt;
  FigureCorrelations found;
  if (cross) found.cross = correlations(figure_bank().cross, patch);
  if (triangles) found.triangles = correlations(figure_bank().triangles, patch);
  return figure_from_correlations(ring, found, cross, triangles);
}

std::optional<FigureMatch> match_blurred_figure(const cv::Mat& gray, const Ellipse& ring, bool cross, bool triangles,
                                                float min_contrast) {
  CV_Assert(gray.type() == CV_8UC1);
  if (!cross && !triangles) return std::nullopt;
  thread_local std::vector<float> patch;
  float rms = 0.f;
  if (!disc_patch(gray, ring, min_contrast, patch, &rms)) return std::nullopt;
  const BlurredFigureBank& bank = blurred_figure_bank();
  // Only the figure's unsymmetric part is compared (the templates' too).
  // A symmetric inside leaves grey levels' rounding and the drawing's
  // antialiasing, which correlate with anything once scaled up: what is left
  // must spread an eighth of min_contrast (RMS; a figure's leaves a quarter
  // to a third of its contrast).
  const float left = without_symmetric(patch);
  if (left <= 0.f || left * rms < bank.min_unsymmetric_share * min_contrast) return std::nullopt;
  const size_t n = patch.size();
  thread_local BlurredFigureCorrelations c;
  auto correlate = [&](const std::vector<std::vector<std::vector<float>>>& sets, std::vector<std::vector<float>>& out,
                       bool wanted) {
    out.resize(wanted ? sets.size() : 0);
    for (size_t l = 0; l < out.size(); ++l) {
      out[l].resize(sets[l].size());
      for (size_t k = 0; k < sets[l].size(); ++k) out[l][k] = dot(patch.data(), sets[l][k].data(), n);
    }
  };
  correlate(bank.cross, c.cross, cross);
  correlate(bank.triangles, c.triangles, triangles);
  return blurred_figure_from_correlations(ring, c, cross, triangles);
}

std::optional<FigureMatch> blurred_figure_from_correlations(const Ellipse& ring, const BlurredFigureCorrelations& c,
                                                            bool cross, bool triangles) {
  const BlurredFigureBank& bank = blurred_figure_bank();
  cross = cross && !c.cross.empty();
  triangles = triangles && !c.triangles.empty();
  if (!cross && !triangles) return std::nullopt;
  FigureMatch best;
  best.correlation = -2.f;
  size_t best_level = 0, best_at = 0;
  for (size_t l = 0; l < bank.blurs.size(); ++l) {
    auto scan = [&](const std::vector<float>& row, Pattern pattern) {
      for (size_t k = 0; k < row.size(); ++k)
        if (row[k] > best.correlation) best.correlation = row[k], best.pattern = pattern, best_level = l, best_at = k;
    };
    if (cross) scan(c.cross[l], Pattern::Cross);
    if (triangles) scan(c.triangles[l], Pattern::Triangles);
  }
  best.blur = bank.blurs[best_level];
  if (best.pattern == Pattern::Triangles) {
    // Refined between steps by a parabola through the best and its
    // neighbours at the same blur, as figure_from_correlations refines.
    const std::vector<float>& row = c.triangles[best_level];
    const size_t count = row.size();
    const float l = row[(best_at + count - 1) % count], r = row[(best_at + 1) % count], m = row[best_at];
    const float den = l - 2.f * m + r;
    const float off = den < 0.f ? 0.5f * (l - r) / den : 0.f;
    best.heading_deg = image_heading(ring, (float(best_at) + off) * bank.step_deg);
  }
  return best;
}

std::optional<FigureMatch> figure_from_correlations(const Ellipse& ring, const FigureCorrelations& c, bool cross,
                                                    bool triangles) {
  cross = cross && !c.cross.empty();
  triangles = triangles && !c.triangles.empty();
  if (!cross && !triangles) return std::nullopt;
  FigureMatch out;
  float cross_score = -1.f, cross_rotation = 0.f, tri_score = -1.f, tri_rotation = 0.f;
  if (cross) best_of(c.cross, cross_score, cross_rotation);
  if (triangles) best_of(c.triangles, tri_score, tri_rotation);
  if (cross_score >= tri_score) {
    out.pattern = Pattern::Cross;
    out.correlation = cross_score;
    return out;
  }
  out.pattern = Pattern::Triangles;
  out.correlation = tri_score;
  // The heading in the ring's plane, mapped into the image by the ring's affine frame.
  out.heading_deg = image_heading(ring, tri_rotation);
  return out;
}

}  // namespace vg
