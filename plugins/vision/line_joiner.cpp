#include "line_joiner.h"

#include "geometry.h"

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

// Fits the line to the image's edge: at every pixel along it, the position of
// the strongest intensity step across it (sub-pixel, from a parabola through
// the derivative's peak), then a least-squares line through those positions
// without the ones far off it. Hough's segments are quantised to a pixel and a
// degree; the pattern's centre needs a tenth of a pixel.
EdgeSearch edge_search(const JoinedLine& line, float search) {
  EdgeSearch s;
  s.normal = cv::Point2f(-line.dir.y, line.dir.x);
  s.half = std::max(2, int(std::ceil(search / kEdgeStep)));
  // Stay off the ends: corners bend the edge there.
  const float margin = std::min(4.f, 0.15f * line.length());
  // A pixel apart along short lines; at most 64 samples along long ones.
  const float step = std::max(1.f, (line.length() - 2.f * margin) / 64.f);
  for (float t = line.t0 + margin; t <= line.t1 - margin; t += step) s.ts.push_back(t);
  return s;
}

bool edge_peak(const cv::Mat& gray, const JoinedLine& line, const EdgeSearch& s, float t, cv::Point2f& peak,
               float& sign) {
  const int half = s.half;
  const cv::Point2f& n = s.normal;
  float profile[2 * kMaxEdgeHalf + 3];
  CV_Assert(half <= kMaxEdgeHalf);
  const cv::Point2f p = line.point + t * line.dir;
  for (int k = -half - 1; k <= half + 1; ++k) {
    const cv::Point2f q = p + (float(k) * kEdgeStep) * n;
    profile[k + half + 1] = bilinear(gray, q);
    if (profile[k + half + 1] < 0.f) return false;
  }
  float best = 0.f;
  int best_k = 0;
  for (int k = -half; k <= half; ++k) {
    const float d = profile[k + half + 2] - profile[k + half];
    if (std::abs(d) > std::abs(best)) best = d, best_k = k;
  }
  if (best_k == -half || best_k == half || std::abs(best) < 4.f) return false;
  auto deriv = [&](int k) { return std::abs(profile[k + half + 2] - profile[k + half]); };
  const float l = deriv(best_k - 1), c = deriv(best_k), r = deriv(best_k + 1);
  const float den = l - 2.f * c + r;
  const float off = den < 0.f ? 0.5f * (l - r) / den : 0.f;
  peak = p + ((float(best_k) + off) * kEdgeStep) * n;
  sign = best > 0.f ? 1.f : -1.f;
  return true;
}

void refit_on_peaks(const std::vector<cv::Point2f>& peaks, const std::vector<float>& signs, JoinedLine& line) {
  if (peaks.size() < 4) return;
  // One edge has one polarity: drop the peaks of the other.
  float polarity = 0.f;
  for (float s : signs) polarity += s;
  std::vector<cv::Point2f> kept;
  for (size_t i = 0; i < peaks.size(); ++i)
    if (signs[i] * polarity > 0.f) kept.push_back(peaks[i]);
  cv::Point2f point, dir;
  if (!fit_line_robust(kept, 1.0f, 4, point, dir)) return;
  if (dir.dot(line.dir) < 0.f) dir = -dir;
  // Keep the extent: the old ends projected on the new line.
  const cv::Point2f e0 = line.end0(), e1 = line.end1();
  line.point = point;
  line.dir = dir;
  line.t0 = (e0 - point).dot(dir);
  line.t1 = (e1 - point).dot(dir);
}

void refine_on_image(const cv::Mat& gray, float search, JoinedLine& line) {
  const EdgeSearch s = edge_search(line, search);
  std::vector<cv::Point2f> peaks;
  std::vector<float> signs;
  for (float t : s.ts) {
    cv::Point2f peak;
    float sign;
    if (edge_peak(gray, line, s, t, peak, sign)) peaks.push_back(peak), signs.push_back(sign);
  }
  refit_on_peaks(peaks, signs, line);
}


JoinResult LineJoiner::run(const std::vector<Segment>& segments, const std::vector<Ellipse>& ellipses,
                           const cv::Mat& gray) const {
  const cv::Size frame = gray.size();
  JoinResult out;
  const float cos_tol = std::cos(params_.angle_tolerance_deg * float(CV_PI) / 180.f);

  // Longest segments first: they fix a line's direction best.
  std::vector<int> order(segments.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    return segments[size_t(a)].length() > segments[size_t(b)].length();
  });

  auto collinear = [&](const JoinedLine& l, cv::Point2f a, cv::Point2f b, float tol) {
    const float len = float(cv::norm(b - a));
    if (len <= 0.f || std::abs(l.dir.dot((b - a) / len)) < cos_tol) return false;
    return std::abs(cross2(l.dir, a - l.point)) <= tol && std::abs(cross2(l.dir, b - l.point)) <= tol;
  };
  for (int si : order) {
    const Segment& s = segments[size_t(si)];
    if (s.length() <= 0.f) continue;
    const float tol = std::max(params_.min_distance_tolerance, params_.distance_tolerance * region_scale(s.region, ellipses, frame));
    JoinedLine* home = nullptr;
    for (JoinedLine& l : out.lines)
      if (l.region == s.region && collinear(l, s.a, s.b, tol)) {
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
  // A line's direction settles as segments join it, so two lines begun from
  // short segments may turn out to be one: merge those. Once refined, lines
  // are exact, and pieces of one edge cut apart by another figure (a leg
  // crossed by nothing, a bar's edge interrupted by the other bar) line up.
  auto merge_collinear = [&](bool refined) {
    std::vector<bool> merged(out.lines.size(), false);
    for (size_t i = 0; i < out.lines.size(); ++i) {
      for (size_t j = i + 1; j < out.lines.size();) {
        JoinedLine& a = out.lines[i];
        const JoinedLine& b = out.lines[j];
        const float tol = std::max(params_.min_distance_tolerance,
                                   params_.distance_tolerance * region_scale(a.region, ellipses, frame));
        if (a.region != b.region || !collinear(a, b.end0(), b.end1(), tol)) {
          ++j;
          continue;
        }
        a.segments.insert(a.segments.end(), b.segments.begin(), b.segments.end());
        if (refined) {  // keep the refined geometry; widen the extent over both
          for (const cv::Point2f& e : {b.end0(), b.end1()}) {
            const float t = (e - a.point).dot(a.dir);
            a.t0 = std::min(a.t0, t);
            a.t1 = std::max(a.t1, t);
          }
        } else {
          fit_line(segments, a);
        }
        merged[i] = true;
        out.lines.erase(out.lines.begin() + long(j));
        merged.erase(merged.begin() + long(j));
      }
    }
    return merged;
  };
  merge_collinear(false);

  if (params_.refine && !gray.empty()) {
    // The search reaches as far as Hough's error: a pixel of the region's
    // resampled image, which is more than one of the frame's for near rings.
    auto refine_all = [&](std::vector<JoinedLine*>& batch) {
      if (batch.empty()) return;
      std::vector<float> searches;
      for (JoinedLine* l : batch)
        searches.push_back(std::min(std::max(1.5f, 2.5f * region_scale(l->region, ellipses, frame) / 48.f), 6.f));
      for (size_t i = 0; i < batch.size(); ++i) refine_on_image(gray, searches[i], *batch[i]);
    };
    std::vector<JoinedLine*> batch;
    for (JoinedLine& l : out.lines) batch.push_back(&l);
    refine_all(batch);
    const std::vector<bool> merged = merge_collinear(true);
    batch.clear();
    for (size_t i = 0; i < out.lines.size(); ++i)
      if (merged[i]) batch.push_back(&out.lines[i]);
    refine_all(batch);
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
      const float ea = params_.extension * a.length() + params_.extension_px;
      const float eb = params_.extension * b.length() + params_.extension_px;
      const cv::Point2f p = a.point + ta * a.dir;
      // Beyond the frame's edge nothing was seen: a line that runs to the
      // edge (a pad leaving the view) may meet another anywhere off the frame.
      const bool off_frame = p.x < -0.5f || p.y < -0.5f || p.x > frame.width - 0.5f || p.y > frame.height - 0.5f;
      auto reaches = [&](const JoinedLine& l, float t, float e) {
        if (t >= l.t0 - e && t <= l.t1 + e) return true;
        if (!off_frame) return false;
        const cv::Point2f end = l.point + (t < l.t0 ? l.t0 : l.t1) * l.dir;
        return end.x < 2.f || end.y < 2.f || end.x > frame.width - 3.f || end.y > frame.height - 3.f;
      };
      if (!reaches(a, ta, ea) || !reaches(b, tb, eb)) continue;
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
