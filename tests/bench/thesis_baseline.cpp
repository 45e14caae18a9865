#include "thesis_baseline.h"

#include <opencv2/imgproc.hpp>

#include <chrono>
#include <cmath>

namespace vg::bench {
namespace {

using Clock = std::chrono::steady_clock;
double us_since(Clock::time_point t) { return std::chrono::duration<double, std::micro>(Clock::now() - t).count(); }

struct Line {
  cv::Point2f a, b;
};

bool intersect(const Line& l, const Line& m, cv::Point2f& p) {
  const cv::Point2f r = l.b - l.a, s = m.b - m.a;
  const float den = r.x * s.y - r.y * s.x;
  if (std::abs(den) < 1e-6f) return false;
  const cv::Point2f d = m.a - l.a;
  const float t = (d.x * s.y - d.y * s.x) / den;
  p = l.a + t * r;
  return true;
}

}  // namespace

std::vector<Detection> thesis_detect(const cv::Mat& gray, BaselineTimes* times) {
  std::vector<Detection> out;
  auto t = Clock::now();
  cv::Mat blurred, mask;
  cv::GaussianBlur(gray, blurred, {5, 5}, 0);
  cv::threshold(blurred, mask, 0, 255, cv::THRESH_BINARY_INV | cv::THRESH_OTSU);
  if (times) times->binarize_us += us_since(t);

  t = Clock::now();
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(mask.clone(), contours, cv::RETR_LIST, cv::CHAIN_APPROX_NONE);
  std::vector<cv::RotatedRect> ellipses;
  for (const auto& c : contours) {
    if (c.size() < 20) continue;
    const cv::RotatedRect e = cv::fitEllipse(c);
    const double ea = CV_PI * e.size.width * e.size.height / 4.0;
    if (ea < 100 || std::abs(cv::contourArea(c) - ea) / ea > 0.1) continue;
    ellipses.push_back(e);
  }
  if (times) times->ellipses_us += us_since(t);

  for (const cv::RotatedRect& e : ellipses) {
    t = Clock::now();
    const cv::Rect box = e.boundingRect() & cv::Rect(0, 0, gray.cols, gray.rows);
    if (box.area() <= 0) continue;
    cv::Mat edges;
    cv::Canny(blurred(box), edges, 50, 150);
    std::vector<cv::Vec4i> raw;
    cv::HoughLinesP(edges, raw, 1, CV_PI / 180, 20, 10, 5);
    if (times) times->segments_us += us_since(t);

    t = Clock::now();
    // Join: segments with nearly the same angle and offset become one.
    std::vector<Line> lines;
    std::vector<float> angles;
    for (const cv::Vec4i& r : raw) {
      Line l{{float(r[0] + box.x), float(r[1] + box.y)}, {float(r[2] + box.x), float(r[3] + box.y)}};
      const float ang = std::atan2(l.b.y - l.a.y, l.b.x - l.a.x);
      bool merged = false;
      for (size_t i = 0; i < lines.size() && !merged; ++i) {
        float da = std::abs(ang - angles[i]);
        da = std::min(da, float(CV_PI) - da);
        const cv::Point2f dir = lines[i].b - lines[i].a;
        const float n = float(cv::norm(dir));
        const float dist = std::abs((l.a - lines[i].a).cross(dir)) / n;
        if (da < 0.05f && dist < 3.f) merged = true;
      }
      if (!merged) {
        lines.push_back(l);
        angles.push_back(ang);
      }
    }
    std::vector<cv::Point2f> points;
    for (size_t i = 0; i < lines.size(); ++i)
      for (size_t j = i + 1; j < lines.size(); ++j) {
        cv::Point2f p;
        if (intersect(lines[i], lines[j], p) && cv::norm(p - e.center) < 0.5 * e.size.width) points.push_back(p);
      }
    if (times) times->join_us += us_since(t);

    t = Clock::now();
    // Match: four or more intersections close to the ellipse's centre are a cross;
    // three forming a triangle with its apex at the centre are the triangles.
    const float r = 0.25f * (e.size.width + e.size.height);
    std::vector<cv::Point2f> near;
    for (const auto& p : points)
      if (cv::norm(p - e.center) < 0.3 * r) near.push_back(p);
    if (near.size() >= 4) {
      cv::Point2f c(0, 0);
      for (const auto& p : near) c += p;
      c /= float(near.size());
      Detection d;
      d.pattern = Pattern::Cross;
      d.center = c;
      d.radius_px = r;
      d.score = 1.f;
      out.push_back(d);
    } else if (!near.empty()) {
      // The apex is the intersection nearest the centre; the base is the far pair.
      cv::Point2f apex = near[0];
      for (const auto& p : near)
        if (cv::norm(p - e.center) < cv::norm(apex - e.center)) apex = p;
      std::vector<cv::Point2f> far;
      for (const auto& p : points) {
        const double d = cv::norm(p - apex);
        if (d > 0.5 * r && d < 0.9 * r) far.push_back(p);
      }
      if (far.size() >= 2) {
        const cv::Point2f mid = 0.5f * (far[0] + far[1]);
        Detection d;
        d.pattern = Pattern::Triangles;
        d.center = apex;
        float h = std::atan2(mid.x - apex.x, -(mid.y - apex.y)) * 180.f / float(CV_PI);
        d.heading_deg = h < 0 ? h + 360.f : h;
        d.radius_px = r;
        d.score = 1.f;
        out.push_back(d);
      }
    }
    if (times) times->match_us += us_since(t);
  }
  return out;
}

}  // namespace vg::bench
