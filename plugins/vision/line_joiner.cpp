#include "line_joiner.h"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace vg {
namespace {

float region_scale(int region, const std::vector<Ellipse>& ellipses, cv::Size frame) {
  if (region >= 0 && size_t(region) < ellipses.size()) return ellipses[size_t(region)].mean_radius();
  return 0.5f * float(std::min(frame.width, frame.height));
}

float cross2(cv::Point2f a, cv::Point2f b) { return a.x * b.y - a.y * b.x; }

// Total least squares through the segments' points, each segment weighted by
// its length (its two ends and midpoint stand for it).
void fit_line(const std::vector<Segment>& segments, JoinedLine& line) {
  double sw = 0, sx = 0, sy = 0;
  for (int i : line.segments) {
    const Segment& s = segments[size_t(i)];
    const double w = s.length();
    sw += w;
    sx += w * 0.5 * (s.a.x + s.b.x);
    sy += w * 0.5 * (s.a.y + s.b.y);
  }
  const double mx = sx / sw, my = sy / sw;
  double cxx = 0, cxy = 0, cyy = 0;
  for (int i : line.segments) {
    const Segment& s = segments[size_t(i)];
    // A segment's scatter about the centre: its endpoints' and its own length's.
    const double w = s.length();
    for (const cv::Point2f& p : {s.a, s.b, 0.5f * (s.a + s.b)}) {
      const double x = p.x - mx, y = p.y - my;
      cxx += w * x * x;
      cxy += w * x * y;
      cyy += w * y * y;
    }
  }
  const double angle = 0.5 * std::atan2(2 * cxy, cxx - cyy);
  line.point = {float(mx), float(my)};
  line.dir = {float(std::cos(angle)), float(std::sin(angle))};
  float t0 = 1e9f, t1 = -1e9f;
  for (int i : line.segments) {
    const Segment& s = segments[size_t(i)];
    for (const cv::Point2f& p : {s.a, s.b}) {
      const float t = (p - line.point).dot(line.dir);
      t0 = std::min(t0, t);
      t1 = std::max(t1, t);
    }
  }
  line.t0 = t0;
  line.t1 = t1;
}

}  // namespace

JoinResult LineJoiner::run(const std::vector<Segment>& segments, const std::vector<Ellipse>& ellipses,
                           cv::Size frame) const {
  JoinResult out;
  const float cos_tol = std::cos(params_.angle_tolerance_deg * float(CV_PI) / 180.f);

  // Longest segments first: they fix a line's direction best.
  std::vector<int> order(segments.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    return segments[size_t(a)].length() > segments[size_t(b)].length();
  });

  for (int si : order) {
    const Segment& s = segments[size_t(si)];
    const float len = s.length();
    if (len <= 0.f) continue;
    const cv::Point2f dir = (s.b - s.a) / len;
    const float tol = params_.distance_tolerance * region_scale(s.region, ellipses, frame);
    JoinedLine* home = nullptr;
    for (JoinedLine& l : out.lines) {
      if (l.region != s.region) continue;
      if (std::abs(l.dir.dot(dir)) < cos_tol) continue;
      if (std::abs(cross2(l.dir, s.a - l.point)) > tol || std::abs(cross2(l.dir, s.b - l.point)) > tol)
        continue;
      home = &l;
      break;
    }
    if (!home) {
      out.lines.push_back({});
      home = &out.lines.back();
      home->region = s.region;
    }
    home->segments.push_back(si);
    fit_line(segments, *home);
  }

  // Pairwise intersections of the lines of one region.
  const float sin_min = std::sin(params_.min_intersection_angle_deg * float(CV_PI) / 180.f);
  for (size_t i = 0; i < out.lines.size(); ++i) {
    const JoinedLine& a = out.lines[i];
    for (size_t j = i + 1; j < out.lines.size(); ++j) {
      const JoinedLine& b = out.lines[j];
      if (a.region != b.region) continue;
      const float sn = cross2(a.dir, b.dir);
      if (std::abs(sn) < sin_min) continue;
      // a.point + ta * a.dir = b.point + tb * b.dir
      const cv::Point2f d = b.point - a.point;
      const float ta = cross2(d, b.dir) / sn;
      const float tb = cross2(d, a.dir) / sn;
      const float ea = params_.extension * a.length(), eb = params_.extension * b.length();
      if (ta < a.t0 - ea || ta > a.t1 + ea || tb < b.t0 - eb || tb > b.t1 + eb) continue;
      const cv::Point2f p = a.point + ta * a.dir;
      if (a.region >= 0) {
        const Ellipse& e = ellipses[size_t(a.region)];
        const cv::Point2f q = p - e.center;
        const float th = e.angle_deg * float(CV_PI) / 180.f;
        const float u = (q.x * std::cos(th) + q.y * std::sin(th)) / (0.5f * e.axes.width);
        const float v = (-q.x * std::sin(th) + q.y * std::cos(th)) / (0.5f * e.axes.height);
        if (u * u + v * v > 1.f) continue;
      } else if (p.x < -0.5f || p.y < -0.5f || p.x > frame.width - 0.5f || p.y > frame.height - 0.5f) {
        continue;
      }
      const float angle = std::asin(std::min(1.f, std::abs(sn))) * 180.f / float(CV_PI);
      out.intersections.push_back({p, int(i), int(j), a.region, angle});
    }
  }
  return out;
}

}  // namespace vg
