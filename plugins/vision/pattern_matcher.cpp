#include "pattern_matcher.h"

#include "figure_template.h"
#include "geometry.h"
#include "ring_valleys.h"

#include <algorithm>
#include <cmath>
#include <unordered_map>

namespace vg {
namespace {

constexpr float kDeg = float(CV_PI) / 180.f;
// A line ending this close to the frame's border (px) runs off it (the
// segment search leaves a few pixels at the border).
constexpr float kCutMargin = 8.f;
// Rings larger than this (px, the geometric mean of the semi-axes) are close
// enough for the perspective to distort their figure in the ring's frame.
constexpr float kCloseRingRadius = 100.f;

float cross2(cv::Point2f a, cv::Point2f b) { return a.x * b.y - a.y * b.x; }
cv::Point2f unit(cv::Point2f v) {
  const float n = float(cv::norm(v));
  return n > 0 ? v / n : v;
}

// Maps a region to a normalised plane: an ellipse to the unit circle (so the
// rules hold at any tilt), the frame to units of half its smaller side.
struct Normalizer {
  cv::Point2f center;
  float c = 1.f, s = 0.f, a = 1.f, b = 1.f;

  static Normalizer for_ellipse(const Ellipse& e) {
    const float th = e.angle_deg * kDeg;
    return {e.center, std::cos(th), std::sin(th), 0.5f * e.axes.width, 0.5f * e.axes.height};
  }
  static Normalizer for_frame(cv::Size f) {
    const float h = 0.5f * float(std::min(f.width, f.height));
    return {{0.5f * float(f.width - 1), 0.5f * float(f.height - 1)}, 1.f, 0.f, h, h};
  }
  cv::Point2f to_norm(cv::Point2f p) const {
    const cv::Point2f q = p - center;
    return {(q.x * c + q.y * s) / a, (-q.x * s + q.y * c) / b};
  }
  cv::Point2f to_image(cv::Point2f q) const {
    const float x = q.x * a, y = q.y * b;
    return center + cv::Point2f(x * c - y * s, x * s + y * c);
  }
};

struct NormLine {
  int index;
  cv::Point2f p, d;  // point and unit direction
  float t0, t1;
  float length() const { return t1 - t0; }
  float param(cv::Point2f q) const { return (q - p).dot(d); }
};

class RegionMatcher {
 public:
  RegionMatcher(const MatchParams& params, int region, const Normalizer& norm, const cv::Mat& gray,
                const std::vector<JoinedLine>& lines, const std::vector<Intersection>& intersections,
                cv::Size frame)
      : p_(params), region_(region), norm_(norm), gray_(gray), intersections_(intersections), frame_(frame) {
    // A ring the frame's edge cuts (a pad leaving the view): only part of its
    // cross can be seen, and a quarter of it (three ink and three paper
    // points at least) must do. The triangles' heading needs the whole figure.
    if (region >= 0) {
      const float reach = std::max(norm.a, norm.b);
      const bool cut = norm.center.x - reach < 0.f || norm.center.y - reach < 0.f ||
                       norm.center.x + reach > float(frame.width - 1) || norm.center.y + reach > float(frame.height - 1);
      if (cut) cut_ = true;
      // The ring's centre is off the pattern's by the perspective shift of a
      // circle's centre, about r sin(t) cos(t) / f of its radius r at tilt t
      // (f taken as the frame's width, as fuse_with_ring_center takes it):
      // nothing on a far ring, a fifth of the radius on a close one at 50
      // degrees.
      const float minor = std::min(norm.a, norm.b), major = std::max(norm.a, norm.b);
      const float cos_tilt = major > 0.f ? minor / major : 1.f;
      const float sin_tilt = std::sqrt(std::max(0.f, 1.f - cos_tilt * cos_tilt));
      tolerance_ += 0.5f * (norm.a + norm.b) * sin_tilt * cos_tilt / float(frame.width);
    }
    for (size_t i = 0; i < lines.size(); ++i) {
      const JoinedLine& l = lines[i];
      if (l.region != region) continue;
      const cv::Point2f a = norm.to_norm(l.end0()), b = norm.to_norm(l.end1());
      const float len = float(cv::norm(b - a));
      if (!(len > 1e-6f)) continue;  // a NaN too
      lines_.push_back({int(i), a, (b - a) / len, 0.f, len});
    }
    // The figure's edges are a region's longest lines; bounding their number
    // bounds the pair and triple searches below on cluttered regions.
    constexpr size_t kMaxLines = 40;
    if (lines_.size() > kMaxLines) {
      // Stable: ties keep the lines' order (the device's choice, cuda/kernels/match_ops.h, is the same).
      std::stable_sort(lines_.begin(), lines_.end(),
                       [](const NormLine& a, const NormLine& b) { return a.length() > b.length(); });
      lines_.resize(kMaxLines);
    }
    for (size_t k = 0; k < intersections.size(); ++k) {
      const Intersection& x = intersections[k];
      if (x.region == region) pair_[key(x.line_a, x.line_b)] = int(k);
    }
  }

  void match_cross(std::vector<Detection>& out) const;
  void match_triangles(std::vector<Detection>& out) const;

 private:
  struct Bar {
    int l1, l2;          // indices into lines_; l2 < 0 for a thin (one-line) bar
    cv::Point2f d;       // direction
    float width;         // normalised
    float extent;        // normalised length
  };
  struct Triangle {
    cv::Point2f apex, base1, base2;  // normalised
    int ix_apex, ix_b1, ix_b2;        // intersection indices
    float leg, base;
    bool cut = false;  // by its legs: both run to the frame's edge, so `leg` is what is seen of them
    cv::Point2f axis() const { return unit(0.5f * (base1 + base2) - apex); }
  };

  static long long key(int a, int b) {
    if (a > b) std::swap(a, b);
    return (static_cast<long long>(a) << 32) | static_cast<unsigned>(b);
  }
  int intersection(int la, int lb) const {
    auto it = pair_.find(key(lines_[size_t(la)].index, lines_[size_t(lb)].index));
    return it == pair_.end() ? -1 : it->second;
  }
  cv::Point2f norm_point(int ix) const { return norm_.to_norm(intersections_[size_t(ix)].point); }
  bool in_ellipse() const { return region_ >= 0; }
  // The figure's own test: where the pattern has ink the image must be dark,
  // where it has paper light, with a clear step between the two. Returns the
  // fraction of points on the right side of the midpoint, 0 without contrast.
  // `partial`: a cross on a ring the frame's edge cuts, of which a part may do.
  float verify(const std::vector<std::pair<cv::Point2f, bool>>& samples, bool partial = false) const {
    std::vector<float> grey(samples.size());
    float ink = 0, paper = 0;
    int n_ink = 0, n_paper = 0;
    for (size_t i = 0; i < samples.size(); ++i) {
      grey[i] = bilinear(gray_, norm_.to_image(samples[i].first));
      if (grey[i] < 0.f) continue;
      (samples[i].second ? ink : paper) += grey[i];
      ++(samples[i].second ? n_ink : n_paper);
    }
    if (n_ink == 0 || n_paper == 0) return 0.f;
    if (partial && (n_ink < 3 || n_paper < 3)) return 0.f;  // a part of the figure, but a real part
    ink /= float(n_ink);
    paper /= float(n_paper);
    // Without a ring to vouch for it, a figure must be printed-black on white.
    const float needed = in_ellipse() ? p_.min_contrast : 2.f * p_.min_contrast;
    if (paper - ink < needed) return 0.f;
    const float mid = 0.5f * (ink + paper);
    // Points off the frame say nothing (a pad leaving the view), but most of
    // the figure must be seen.
    int ok = 0, seen = 0;
    for (size_t i = 0; i < samples.size(); ++i) {
      if (grey[i] < 0.f) continue;
      ++seen;
      ok += (grey[i] < mid) == samples[i].second;
    }
    if (float(seen) < (partial ? 0.25f : 0.75f) * float(samples.size())) return 0.f;
    return float(ok) / float(seen);
  }
  std::vector<Bar> bars() const;
  std::vector<Triangle> triangles() const;
  std::vector<Triangle> two_leg_triangles() const;

  const MatchParams& p_;
  int region_;
  Normalizer norm_;
  const cv::Mat& gray_;
  const std::vector<Intersection>& intersections_;
  cv::Size frame_;
  float tolerance_ = p_.center_tolerance;  // center_tolerance, and the perspective's shift on a close ring
  bool cut_ = false;        // a ring the frame's edge cuts
  std::vector<NormLine> lines_;
  std::unordered_map<long long, int> pair_;
};

std::vector<RegionMatcher::Bar> RegionMatcher::bars() const {
  std::vector<Bar> out;
  const float sin_parallel = std::sin(8.f * kDeg);
  for (size_t i = 0; i < lines_.size(); ++i) {
    const NormLine& a = lines_[i];
    // A line that crosses the whole ring is a bar drawn as a thin stroke.
    if (in_ellipse() && a.length() >= 0.8f) out.push_back({int(i), -1, a.d, 0.f, a.length()});
    for (size_t j = i + 1; j < lines_.size(); ++j) {
      const NormLine& b = lines_[j];
      if (std::abs(cross2(a.d, b.d)) > sin_parallel) continue;
      const float width = std::abs(cross2(a.d, b.p - a.p));
      // The two edges of one bar overlap along their length.
      const float b0 = a.param(b.p + b.t0 * b.d), b1 = a.param(b.p + b.t1 * b.d);
      const float overlap = std::min(a.t1, std::max(b0, b1)) - std::max(a.t0, std::min(b0, b1));
      const float extent = std::max(a.length(), b.length());
      if (overlap < 0.5f * std::min(a.length(), b.length())) continue;
      if (width < 0.08f * extent || width > 0.6f * extent) continue;
      if (in_ellipse() && (width < 0.06f || width > 0.75f)) continue;
      out.push_back({int(i), int(j), a.d, width, extent});
    }
  }
  return out;
}

void RegionMatcher::match_cross(std::vector<Detection>& out) const {
  const std::vector<Bar> all = bars();
  const float min_extent_px = p_.frame_min_size * float(std::min(frame_.width, frame_.height));
  Detection best;
  best.score = -1.f;
  for (size_t i = 0; i < all.size(); ++i) {
    for (size_t j = i + 1; j < all.size(); ++j) {
      const Bar& u = all[i];
      const Bar& v = all[j];
      const float sn = std::abs(cross2(u.d, v.d));
      if (sn < std::sin(40.f * kDeg)) continue;
      const bool thin_u = u.l2 < 0, thin_v = v.l2 < 0;
      if (thin_u != thin_v) continue;
      if (!thin_u && std::max(u.width, v.width) > 2.5f * std::min(u.width, v.width)) continue;
      if (!in_ellipse() && (thin_u || std::min(u.extent, v.extent) * norm_.a < min_extent_px)) continue;

      std::vector<int> corners;
      for (int lu : {u.l1, u.l2})
        for (int lv : {v.l1, v.l2})
          if (lu >= 0 && lv >= 0) corners.push_back(intersection(lu, lv));
      if (std::find(corners.begin(), corners.end(), -1) != corners.end()) continue;
      cv::Point2f center_img(0, 0);
      for (int c : corners) center_img += intersections_[size_t(c)].point;
      center_img /= float(corners.size());
      const cv::Point2f c = norm_.to_norm(center_img);
      const float offset = float(cv::norm(c));
      if (in_ellipse() && offset > tolerance_) continue;

      // Every edge runs on both sides of the centre: a cross, not a corner or a T.
      const float arm_min = in_ellipse() ? 0.25f : 1.0f * std::max(u.width, v.width);
      // On a ring the frame's edge cuts, an arm may run off the frame.
      auto off_frame = [&](const NormLine& nl, float t) {
        const cv::Point2f q = norm_.to_image(nl.p + t * nl.d);
        return q.x < 0.f || q.y < 0.f || q.x > float(frame_.width - 1) || q.y > float(frame_.height - 1);
      };
      bool arms = true;
      for (int l : {u.l1, u.l2, v.l1, v.l2}) {
        if (l < 0) continue;
        const NormLine& nl = lines_[size_t(l)];
        const float tc = nl.param(c);
        const bool before = tc - nl.t0 >= arm_min || (cut_ && off_frame(nl, tc - arm_min));
        const bool after = nl.t1 - tc >= arm_min || (cut_ && off_frame(nl, tc + arm_min));
        arms = arms && before && after;
      }
      if (!arms) continue;

      const float half_u = 0.5f * u.extent, half_v = 0.5f * v.extent;
      const float w = 0.5f * (u.width + v.width);
      std::vector<std::pair<cv::Point2f, bool>> samples{{c, true}};
      for (const Bar* bar : {&u, &v}) {
        const float half = 0.5f * bar->extent;
        const cv::Point2f across(-bar->d.y, bar->d.x);
        // Beside a thick bar, the paper starts at its edge; a thin one has no width.
        const float beside = bar->width > 0.f ? 0.5f * bar->width + 0.3f * w : 0.12f;
        for (float sgn : {-1.f, 1.f})
          for (float f : {0.35f, 0.6f, 0.85f}) {
            const cv::Point2f on = c + sgn * f * half * bar->d;
            samples.push_back({on, true});
            if (f == 0.6f) {
              samples.push_back({on + beside * across, false});
              samples.push_back({on - beside * across, false});
            }
          }
      }
      // Between the bars: the pad's white.
      const float reach = (0.5f * w + 0.15f * std::min(half_u, half_v) * 1.3f) * 1.42f;
      for (float su : {-1.f, 1.f})
        for (float sv : {-1.f, 1.f}) samples.push_back({c + reach * unit(su * u.d + sv * v.d), false});
      const float evidence = verify(samples, cut_);
      if (evidence < 0.85f) continue;
      float score = evidence * (0.6f + 0.4f * sn);
      if (in_ellipse()) score *= 1.f - 0.25f * offset / tolerance_;
      if (score <= best.score) continue;
      best.pattern = Pattern::Cross;
      best.center = center_img;
      best.heading_deg.reset();
      best.region = region_;
      best.intersections = corners;
      best.score = score;
    }
  }
  if (best.score >= p_.min_score) out.push_back(best);
}

std::vector<RegionMatcher::Triangle> RegionMatcher::triangles() const {
  std::vector<Triangle> out;
  const size_t n = lines_.size();
  const float sin_min = std::sin(8.f * kDeg);
  for (size_t i = 0; i < n; ++i)
    for (size_t j = i + 1; j < n; ++j) {
      if (std::abs(cross2(lines_[i].d, lines_[j].d)) < sin_min) continue;
      const int ij = intersection(int(i), int(j));
      if (ij < 0) continue;
      for (size_t k = j + 1; k < n; ++k) {
        const int ik = intersection(int(i), int(k)), jk = intersection(int(j), int(k));
        if (ik < 0 || jk < 0) continue;
        // Vertex opposite each line, and the side on each line.
        struct Corner { int ix; int opposite; };
        const Corner corners[3] = {{jk, int(i)}, {ik, int(j)}, {ij, int(k)}};
        cv::Point2f v[3];
        for (int c = 0; c < 3; ++c) v[c] = norm_point(corners[c].ix);
        // A triangle's corners must all be seen: lines that run off the frame
        // meet anywhere out there, and a cut triangle is no measure of one.
        bool seen = true;
        for (int c = 0; c < 3; ++c) {
          const cv::Point2f q = intersections_[size_t(corners[c].ix)].point;
          seen = seen && q.x >= -0.5f && q.y >= -0.5f && q.x <= float(frame_.width) - 0.5f &&
                 q.y <= float(frame_.height) - 0.5f;
        }
        if (!seen) continue;
        float side[3];
        bool supported = true;
        for (int c = 0; c < 3; ++c) {
          const cv::Point2f a = v[(c + 1) % 3], b = v[(c + 2) % 3];
          side[c] = float(cv::norm(b - a));
          // The side must be drawn: its line's segments cover most of it.
          const NormLine& l = lines_[size_t(corners[c].opposite)];
          const float ta = l.param(a), tb = l.param(b);
          const float cover = std::min(l.t1, std::max(ta, tb)) - std::max(l.t0, std::min(ta, tb));
          supported = supported && side[c] > 1e-4f && cover >= 0.6f * side[c];
        }
        if (!supported) continue;
        const int apex = int(std::min_element(side, side + 3) - side);
        const float leg1 = side[(apex + 1) % 3], leg2 = side[(apex + 2) % 3], base = side[apex];
        if (std::max(leg1, leg2) > 1.6f * std::min(leg1, leg2)) continue;
        const float leg = 0.5f * (leg1 + leg2);
        const float ratio = base / leg;
        if (ratio < 0.25f || ratio > 0.9f) continue;
        out.push_back({v[apex], v[(apex + 1) % 3], v[(apex + 2) % 3], corners[apex].ix,
                       corners[(apex + 1) % 3].ix, corners[(apex + 2) % 3].ix, leg, base});
      }
    }
  return out;
}

// Heading triangles seen by their two legs alone (the base lost in a shadow or
// blur: it is the shortest side): two lines from a common apex, 18 to 42
// degrees apart, of about the same length; the base joins their ends at the
// shorter leg's length, so its midpoint lies on the legs' bisector.
std::vector<RegionMatcher::Triangle> RegionMatcher::two_leg_triangles() const {
  std::vector<Triangle> out;
  const size_t n = lines_.size();
  const float sin_lo = std::sin(18.f * kDeg), sin_hi = std::sin(42.f * kDeg);
  for (size_t i = 0; i < n; ++i)
    for (size_t j = i + 1; j < n; ++j) {
      const float sn = std::abs(cross2(lines_[i].d, lines_[j].d));
      if (sn < sin_lo || sn > sin_hi) continue;
      const int ij = intersection(int(i), int(j));
      if (ij < 0) continue;
      const cv::Point2f apex = norm_point(ij);
      cv::Point2f dir[2];
      float length[2];
      bool cut[2];
      bool ok = true;
      for (int k = 0; k < 2; ++k) {
        const NormLine& l = lines_[k ? j : i];
        const float ta = l.param(apex);
        const float near_t = std::abs(l.t0 - ta) < std::abs(l.t1 - ta) ? l.t0 : l.t1;
        const float far_t = near_t == l.t0 ? l.t1 : l.t0;
        length[k] = std::abs(far_t - ta);
        dir[k] = far_t > ta ? l.d : -l.d;
        // The leg starts at the apex.
        ok = ok && std::abs(near_t - ta) <= 0.15f * length[k];
        // ...and ends at the base, or where the frame cuts it.
        const cv::Point2f end = norm_.to_image(apex + length[k] * dir[k]);
        cut[k] = std::min({end.x, end.y, float(frame_.width - 1) - end.x, float(frame_.height - 1) - end.y}) <
                 kCutMargin;
      }
      if (!ok || dir[0].dot(dir[1]) <= 0.f) continue;  // the legs leave the apex the same way
      // Legs of one length (within 1.3), or a cut one at most 1.3 of the
      // whole one (whose length is the leg's); both cut, the shorter's length
      // is what is known of both.
      float leg = std::min(length[0], length[1]);
      if (cut[0] != cut[1]) {
        const int whole = cut[0] ? 1 : 0;
        if (length[1 - whole] > 1.3f * length[whole]) continue;
        leg = length[whole];
      } else if (!cut[0] && std::max(length[0], length[1]) > 1.3f * leg) {
        continue;
      }
      const cv::Point2f b1 = apex + leg * dir[0], b2 = apex + leg * dir[1];
      Triangle t{apex, b1, b2, ij, -1, -1, leg, float(cv::norm(b2 - b1))};
      t.cut = cut[0] && cut[1];
      out.push_back(t);
    }
  return out;
}

void RegionMatcher::match_triangles(std::vector<Detection>& out) const {
  const std::vector<Triangle> all = triangles();
  auto evidence = [&](const Triangle& t) {
    const cv::Point2f mid = 0.5f * (t.base1 + t.base2);
    const cv::Point2f centroid = (t.apex + t.base1 + t.base2) / 3.f;
    const float margin = 0.25f * t.base;
    std::vector<std::pair<cv::Point2f, bool>> samples{
        {centroid, true}, {t.apex + 0.45f * (mid - t.apex), true}, {t.apex + 0.8f * (mid - t.apex), true}};
    // Paper just outside each side, at three places along it; not along
    // the base of a triangle whose legs the frame cuts (it is not seen).
    const cv::Point2f corners[3] = {t.apex, t.base1, t.base2};
    for (int k = 0; k < 3; ++k) {
      if (t.cut && k == 1) continue;
      const cv::Point2f a = corners[k], b = corners[(k + 1) % 3];
      for (float f : {0.3f, 0.55f, 0.8f}) {
        const cv::Point2f on = a + f * (b - a);
        samples.push_back({on + margin * unit(on - centroid), false});
      }
    }
    return verify(samples);
  };
  // A smaller triangle that points at the heading triangle's apex from the
  // side: whole, or seen by its two legs (its short base is often too short
  // for Hough when the figure is searched over the whole frame).
  // Built when first needed: most regions have no candidate heading triangle.
  std::optional<std::vector<Triangle>> by_legs;
  std::vector<Triangle> smaller;
  auto legs = [&]() -> const std::vector<Triangle>& {
    if (!by_legs) {
      by_legs = two_leg_triangles();
      smaller = all;
      smaller.insert(smaller.end(), by_legs->begin(), by_legs->end());
    }
    return *by_legs;
  };
  auto companions = [&](const Triangle& h) {
    legs();
    std::vector<cv::Point2f> counted;  // one small triangle seen whole and by its legs counts once
    for (const Triangle& s : smaller) {
      bool again = false;
      for (const cv::Point2f& c : counted) again = again || cv::norm(c - s.apex) < 0.05f * h.leg;
      if (again) continue;
      const float size = s.leg / h.leg;
      const float dist = float(cv::norm(s.apex - h.apex)) / h.leg;
      const float turn = std::acos(std::clamp(s.axis().dot(h.axis()), -1.f, 1.f)) / kDeg;
      const bool outward = s.axis().dot(unit(s.apex - h.apex)) > 0.8f;
      // A heading triangle cut by the frame's edge is longer than seen: the
      // small one may look as large, and as far, as it is.
      const float size_hi = h.cut ? 1.6f : 0.85f, dist_hi = h.cut ? 0.8f : 0.45f;
      // On a close ring the perspective shrinks a small triangle on the
      // pad's far side in the ring's affine frame (seen at steep tilts).
      const float size_lo =
          in_ellipse() && norm_.a * norm_.b > kCloseRingRadius * kCloseRingRadius ? 0.38f : 0.45f;
      if (size > size_lo && size < size_hi && dist > 0.1f && dist < dist_hi && turn > 105.f && turn < 165.f &&
          outward && evidence(s) >= 0.8f)
        counted.push_back(s.apex);
    }
    return std::min(int(counted.size()), 2);
  };

  Detection best;
  best.score = -1.f;
  // The heading triangle's apex is the pattern's centre; the heading runs from
  // it to the base's midpoint (the affine map keeps midpoints).
  auto take = [&](const Triangle& t, float score) {
    const cv::Point2f apex = intersections_[size_t(t.ix_apex)].point;
    const cv::Point2f mid = norm_.to_image(0.5f * (t.base1 + t.base2));
    float heading = std::atan2(mid.x - apex.x, -(mid.y - apex.y)) / kDeg;
    if (heading < 0.f) heading += 360.f;
    if (heading >= 360.f) heading -= 360.f;
    best.pattern = Pattern::Triangles;
    best.center = apex;
    best.heading_deg = heading;
    best.region = region_;
    best.intersections.clear();
    for (int ix : {t.ix_apex, t.ix_b1, t.ix_b2})
      if (ix >= 0) best.intersections.push_back(ix);
    best.score = std::min(1.f, score);
  };
  const float min_leg_px = 0.5f * p_.frame_min_size * float(std::min(frame_.width, frame_.height));
  for (const Triangle& t : all) {
    const float offset = float(cv::norm(t.apex));
    if (in_ellipse()) {
      // The heading triangle's legs are 0.68 of the radius, the small ones' 0.44:
      // the line between keeps a small triangle from passing for the heading one.
      if (offset > tolerance_ || t.leg < 0.55f || t.leg > 1.1f) continue;
    } else if (t.leg * norm_.a < min_leg_px) {
      continue;
    }
    const float ev = evidence(t);
    if (ev < 0.8f) continue;
    const int partners = companions(t);
    if (!in_ellipse() && partners < 1) continue;  // without a ring, a small triangle must confirm the heading one
    // On a far ring the heading triangle is a few pixels: its size alone does
    // not tell it from a small one, so one of the small ones must confirm it.
    if (in_ellipse() && norm_.a * norm_.b < 12.f * 12.f && partners < 1) continue;
    const float shape = 1.f - std::min(1.f, std::abs(t.base / t.leg - 0.5f) / 0.28f) * 0.5f;
    float score = ev * (0.55f * shape + 0.15f + 0.15f * float(partners));
    if (in_ellipse()) score *= 1.f - 0.2f * offset / tolerance_;
    // Alone, a heading triangle must be clearly one: random texture inside a
    // ring can pass the ink test just above the bar.
    if (partners == 0 && score < p_.min_score + 0.05f) continue;
    if (score <= best.score) continue;
    take(t, score);
  }
  if (best.score < p_.min_score && in_ellipse()) {
    // No whole heading triangle: one by its legs, confirmed by a small one.
    for (const Triangle& t : legs()) {
      const float offset = float(cv::norm(t.apex));
      // Both legs cut by the frame's edge: what is seen of them is shorter
      // (the pad fills the view), a third of the heading triangle's at least.
      if (offset > tolerance_ || t.leg < (t.cut ? 0.25f : 0.55f) || t.leg > 1.1f) continue;
      if (norm_.a * norm_.b < 20.f * 20.f) continue;  // legs of a few pixels say too little
      const float ev = evidence(t);
      if (ev < 0.85f || companions(t) < 1) continue;
      const float score = ev * (0.55f * 0.8f + 0.3f) * (1.f - 0.2f * offset / tolerance_);
      if (score <= best.score || score < p_.min_score) continue;
      take(t, score);
    }
  }
  if (best.score < p_.min_score && !in_ellipse()) {
    // Close range without a ring: a heading triangle the frame cuts, by its
    // legs, confirmed by a small one.
    for (const Triangle& t : legs()) {
      if (!t.cut || t.leg * norm_.a < min_leg_px) continue;
      const float ev = evidence(t);
      if (ev < 0.85f || companions(t) < 1) continue;
      const float score = ev * (0.55f * 0.8f + 0.3f);
      if (score <= best.score || score < p_.min_score) continue;
      take(t, score);
    }
  }
  if (best.score >= p_.min_score) out.push_back(best);
}

// The figure's centre comes from intersecting lines, a few tenths of a pixel
// off on small rings (a triangle's apex from two legs 29 degrees apart); the
// ring's ellipse centre is off by the perspective shift of a circle's centre,
// about R^2 sin(t) cos(t) / f for tilt t, tiny on small rings. Each is weighted
// by its expected error (f taken as the frame's width, a common wide lens).
cv::Point2f fuse_with_ring_center(const Detection& d, const Ellipse& ring, cv::Size frame) {
  const float r = ring.mean_radius();
  const float minor = std::min(ring.axes.width, ring.axes.height), major = std::max(ring.axes.width, ring.axes.height);
  const float cos_tilt = major > 0.f ? minor / major : 1.f;
  const float sin_tilt = std::sqrt(std::max(0.f, 1.f - cos_tilt * cos_tilt));
  const float ring_error = std::max(0.05f, r * r * sin_tilt * cos_tilt / float(frame.width));
  const float figure_error = d.pattern == Pattern::Triangles ? 0.4f : 0.15f;
  const float wf = 1.f / (figure_error * figure_error), wr = 1.f / (ring_error * ring_error);
  // Only when the two agree: a ring centre far from the figure is a shifted
  // ring (perspective at close range), not a better estimate.
  if (cv::norm(d.center - ring.center) > 3.f * (figure_error + ring_error)) return d.center;
  return (wf * d.center + wr * ring.center) / (wf + wr);
}

}  // namespace

PatternMatcher::PatternMatcher(MatchParams params) : params_(params) {
  if (params_.far_ring_radius > 0.f) figure_bank();
  if (params_.far_ring_radius > 0.f && params_.blurred_min_correlation > 0.f) blurred_figure_bank();
}

std::vector<std::vector<Detection>> line_rule_detections(const MatchParams& params,
                                                         const std::vector<JoinedLine>& lines,
                                                         const std::vector<Intersection>& intersections,
                                                         const std::vector<Ellipse>& ellipses, const cv::Mat& gray) {
  CV_Assert(gray.type() == CV_8UC1);
  std::vector<std::vector<Detection>> out(ellipses.size() + 1);
  for (size_t e = 0; e <= ellipses.size(); ++e) {
    const bool frame = e == ellipses.size();
    const RegionMatcher m(params, frame ? kFrameRegion : int(e),
                          frame ? Normalizer::for_frame(gray.size()) : Normalizer::for_ellipse(ellipses[e]), gray,
                          lines, intersections, gray.size());
    if (params.cross) m.match_cross(out[e]);
    if (params.triangles) m.match_triangles(out[e]);
  }
  return out;
}

std::vector<Detection> PatternMatcher::run(const std::vector<JoinedLine>& lines,
                                           const std::vector<Intersection>& intersections,
                                           const std::vector<Ellipse>& ellipses, const cv::Mat& gray,
                                           const FigureFunc& figure, const FigureFunc& blurred,
                                           const RulesFunc& rules) const {
  CV_Assert(gray.type() == CV_8UC1);
  // The line rules from another device, every region's at once; else each
  // region's here, when it is needed.
  std::vector<std::vector<Detection>> ruled;
  if (rules) ruled = rules();
  const bool from_rules = ruled.size() == ellipses.size() + 1;
  auto compare = [&](const Ellipse& ring, bool cross, bool triangles) {
    return figure ? figure(ring, cross, triangles) : match_figure(gray, ring, cross, triangles, params_.min_contrast);
  };
  std::vector<Detection> found;
  std::vector<int> seen_through_blur;  // the regions whose figure only match_blurred_figure accepted
  const cv::Size frame = gray.size();
  for (size_t e = 0; e < ellipses.size(); ++e) {
    std::vector<Detection> here;
    if (from_rules) {
      here = ruled[e];
    } else {
      const RegionMatcher m(params_, int(e), Normalizer::for_ellipse(ellipses[e]), gray, lines, intersections, frame);
      if (params_.cross) m.match_cross(here);
      if (params_.triangles) m.match_triangles(here);
    }
    if (here.empty() && ellipses[e].mean_radius() < params_.far_ring_radius) {
      // A far ring: its figure's edges are too short for lines, so the figure
      // is compared with the drawing; at this size the ring's centre is the
      // pattern's to a fraction of a pixel (perspective shifts it by r^2/f).
      const auto m = compare(ellipses[e], params_.cross, params_.triangles);
      bool accepted = m && m->correlation >= params_.min_correlation;
      if (m && !accepted && params_.cross && params_.triangles && params_.min_relative_correlation > 0.f &&
          m->correlation >= params_.min_relative_correlation) {
        // The other figure's best, for the margin.
        const auto other = compare(ellipses[e], m->pattern == Pattern::Triangles, m->pattern == Pattern::Cross);
        accepted = other && m->correlation - other->correlation >= params_.min_correlation_margin;
        if (accepted && params_.margin_min_contrast > 0.f)
          accepted = figure_contrast(gray, ellipses[e]) >= params_.margin_min_contrast;
      }
      std::optional<FigureMatch> found_by = accepted ? m : std::nullopt;
      if (!accepted && params_.blurred_min_correlation > 0.f) {
        // The drawing seen through blur: a blurred far figure.
        const auto b = blurred ? blurred(ellipses[e], params_.cross, params_.triangles)
                               : match_blurred_figure(gray, ellipses[e], params_.cross, params_.triangles,
                                                      params_.min_contrast);
        if (b && b->correlation >= params_.blurred_min_correlation) {
          found_by = b;
          seen_through_blur.push_back(int(e));
        }
      }
      if (found_by) {
        Detection d;
        d.pattern = found_by->pattern;
        d.center = ellipses[e].center;
        if (found_by->pattern == Pattern::Triangles) d.heading_deg = found_by->heading_deg;
        d.region = int(e);
        d.score = found_by->correlation;
        here.push_back(d);
      }
    }
    if (!here.empty() && ellipses[e].mean_radius() < params_.far_ring_radius) {
      // A far ring's heading from lines rests on triangles a few pixels long:
      // a small triangle can pass for the heading one. The drawing compared at
      // every rotation is a second opinion when it correlates at least
      // min_relative_correlation (0 = min_correlation). When the two disagree
      // by more than 30 degrees, the drawing's heading is reported if it
      // correlates better than the lines scored; else, if it is sure
      // (min_correlation), no heading is reported, and below that the lines'
      // stands.
      const float second_opinion =
          params_.min_relative_correlation > 0.f ? std::min(params_.min_relative_correlation, params_.min_correlation)
                                                 : params_.min_correlation;
      for (size_t k = 0; k < here.size(); ++k) {
        if (here[k].pattern != Pattern::Triangles || !here[k].heading_deg) continue;
        const auto m = compare(ellipses[e], false, true);
        if (!m || m->correlation < second_opinion) continue;
        float diff = std::abs(m->heading_deg - *here[k].heading_deg);
        diff = std::min(diff, 360.f - diff);
        if (diff <= 30.f) continue;
        if (m->correlation > here[k].score) {
          here[k].heading_deg = m->heading_deg;
          here[k].score = m->correlation;
        } else if (m->correlation >= params_.min_correlation) {
          here.erase(here.begin() + long(k--));
        }
      }
    }
    for (Detection& d : here) {
      d.radius_px = ellipses[e].mean_radius();
      d.center = fuse_with_ring_center(d, ellipses[e], frame);
    }
    found.insert(found.end(), here.begin(), here.end());
  }
  if (found.empty()) {
    // Close range: the ring is cut off or unseen; the figure alone must do.
    if (from_rules) {
      found = ruled.back();
    } else {
      const RegionMatcher m(params_, kFrameRegion, Normalizer::for_frame(frame), gray, lines, intersections, frame);
      if (params_.cross) m.match_cross(found);
      if (params_.triangles) m.match_triangles(found);
    }
  }

  // One pattern, one detection: rings seen twice (nested contours) agree.
  std::sort(found.begin(), found.end(), [](const Detection& a, const Detection& b) { return a.score > b.score; });
  std::vector<Detection> kept;
  for (const Detection& d : found) {
    const float near = 0.3f * d.radius_px.value_or(0.1f * float(std::min(frame.width, frame.height)));
    bool duplicate = false;
    for (const Detection& k : kept) duplicate = duplicate || cv::norm(k.center - d.center) < near;
    if (!duplicate) kept.push_back(d);
  }
  // A blurred pad's ring, fitted to a part of its ring and figure, is a
  // smaller ring inside it, off its centre, whose blurred inside can pass for
  // a figure: a figure seen through blur inside another pad's ring is a part
  // of that pad.
  auto part_of_another = [&](const Detection& d) {
    if (std::find(seen_through_blur.begin(), seen_through_blur.end(), d.region) == seen_through_blur.end()) return false;
    return std::any_of(kept.begin(), kept.end(), [&](const Detection& k) {
      return &k != &d && k.radius_px && d.radius_px && *k.radius_px > *d.radius_px &&
             cv::norm(k.center - d.center) < *k.radius_px;
    });
  };
  std::vector<Detection> out;
  for (const Detection& d : kept)
    if (!part_of_another(d)) out.push_back(d);
  return out;
}

}  // namespace vg
