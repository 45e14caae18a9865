#include "lane_finder.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <utility>

namespace vg {

const char* lane_color_name(LaneColor color) { return color == LaneColor::Yellow ? "yellow" : "white"; }
const char* lane_type_name(LaneType type) { return type == LaneType::Dashed ? "dashed" : "solid"; }
const char* steering_hint_name(SteeringHint hint) {
  switch (hint) {
    case SteeringHint::Left: return "left";
    case SteeringHint::Right: return "right";
    default: return "straight";
  }
}

struct LaneFinder::Side {
  std::optional<Polynomial2> fit_px;  // x in bird's-eye pixels of rows up from the bottom
  std::vector<cv::Point2f> points;    // the paint it was fitted to (x, rows up)
  float lowest = 0.f, highest = 0.f;  // the rows the paint spans
  int n_pixels = 0;
  float painted = 0.f;
  float yellow = 0.f;
};

namespace {

// Least squares x = a*t^2 + b*t + c (or a = 0 when `quadratic` is false).
std::optional<Polynomial2> fit_polynomial(const std::vector<cv::Point2f>& points, bool quadratic,
                                          double scale) {
  const int n = quadratic ? 3 : 2;
  cv::Matx33d normal = cv::Matx33d::zeros();
  cv::Vec3d rhs(0, 0, 0);
  for (const auto& p : points) {
    const double t = p.y * scale;  // scaled rows keep the normal equations well conditioned
    const double basis[3] = {1.0, t, t * t};
    for (int i = 0; i < n; ++i) {
      rhs[i] += basis[i] * p.x;
      for (int j = 0; j < n; ++j) normal(i, j) += basis[i] * basis[j];
    }
  }
  if (!quadratic) normal(2, 2) = 1.0;
  cv::Vec3d solution;
  if (!cv::solve(normal, rhs, solution, cv::DECOMP_CHOLESKY)) return std::nullopt;
  return Polynomial2{solution[2] * scale * scale, solution[1] * scale, solution[0]};
}

}  // namespace

LaneFinder::LaneFinder(const BirdsEyeWarp& warp, const LaneFinderOptions& options)
    : warp_(warp), options_(options) {
  plan_.birds_eye_options = options.mask;
  plan_.birds_eye_options.ridge_min = options.ridge_min;
  plan_.birds_eye_options.ridge_reach_px =
      std::max(2, static_cast<int>(std::lround(options.ridge_reach_m / warp.metres_per_px_x)));
  plan_.birds_eye_size = warp.size;
  cv::Mat map_x(warp.size, CV_32F), map_y(warp.size, CV_32F);
  for (int v = 0; v < warp.size.height; ++v) {
    for (int u = 0; u < warp.size.width; ++u) {
      const cv::Point2f p = warp.birds_eye_to_frame({static_cast<float>(u), static_cast<float>(v)});
      map_x.at<float>(v, u) = p.x;
      map_y.at<float>(v, u) = p.y;
    }
  }
  cv::convertMaps(map_x, map_y, plan_.map1, plan_.map2, CV_16SC2);
  // The near field: the source quadrilateral's bounding box at half
  // resolution, the quad itself as the region of interest.
  plan_.near_options = options.mask;
  std::vector<cv::Point> quad;
  for (const auto& p : warp_.source) quad.emplace_back(cvRound(p.x), cvRound(p.y));
  const cv::Rect box = cv::boundingRect(quad) & cv::Rect({0, 0}, warp_.frame_size);
  if (box.width >= 8 && box.height >= 8) {
    plan_.near_box = box;
    plan_.near_size = {box.width / 2, box.height / 2};
    plan_.near_region = cv::Mat::zeros(plan_.near_size, CV_8U);
    for (auto& p : quad) p = (p - box.tl()) / 2;
    cv::fillConvexPoly(plan_.near_region, quad, 255);
  }
}

void LaneFinder::make_masks(const cv::Mat& bgr, cv::Mat& birds_eye_mask, cv::Mat& near_mask) const {
  CV_Assert(bgr.type() == CV_8UC3 && bgr.size() == warp_.frame_size);
  cv::remap(bgr, birds_eye_, plan_.map1, plan_.map2, cv::INTER_LINEAR, cv::BORDER_CONSTANT);
  make_lane_mask(birds_eye_, plan_.birds_eye_options, birds_eye_mask);
  if (plan_.near_box.empty()) {
    near_mask.release();
    return;
  }
  cv::resize(bgr(plan_.near_box), near_bgr_, plan_.near_size, 0, 0, cv::INTER_NEAREST);
  make_lane_mask(near_bgr_, plan_.near_options, near_mask);
  near_mask &= plan_.near_region;
}

void LaneFinder::reset() {
  left_ = {};
  right_ = {};
  frames_held_ = 0;
  has_lane_ = false;
}

Polynomial2 LaneFinder::to_metres(const Polynomial2& px) const {
  const double sx = warp_.metres_per_px_x, sy = warp_.metres_per_px_y;
  return {sx * px.a / (sy * sy), sx * px.b / sy, sx * (px.c - warp_.vehicle_x_px)};
}

void LaneFinder::find_near_field(const cv::Mat& near_mask, Lanes& lanes) {
  if (plan_.near_box.empty() || near_mask.empty()) return;
  CV_Assert(near_mask.type() == CV_8UC1 && near_mask.size() == plan_.near_size);
  const cv::Rect box = plan_.near_box;
  std::vector<cv::Vec4i> segments;
  cv::HoughLinesP(near_mask, segments, 1, CV_PI / 180, options_.hough_threshold,
                  options_.hough_min_length_px, options_.hough_max_gap_px);

  // x = m*y + q per side, each segment weighted by its length.
  struct Sums { double w = 0, y = 0, x = 0, yy = 0, xy = 0; int n = 0; } sums[2];
  // The camera column splits the sides, in half-resolution region pixels.
  const float centre_x = 0.5f * (0.5f * (warp_.frame_size.width - 1) - box.x);
  for (const auto& s : segments) {
    const cv::Point2f a(s[0], s[1]), b(s[2], s[3]);
    const float dx = b.x - a.x, dy = b.y - a.y;
    if (std::abs(dx) < 1e-3f || std::abs(dy / dx) < options_.min_abs_slope) continue;
    // Image y grows down: the left line rises to the right (negative slope).
    const int side = dy / dx < 0 ? 0 : 1;
    if ((side == 0) != (0.5f * (a.x + b.x) < centre_x)) continue;  // on the wrong half
    const double w = std::hypot(dx, dy);
    for (const auto& p : {a, b}) {
      auto& sum = sums[side];
      sum.w += w; sum.y += w * p.y; sum.x += w * p.x; sum.yy += w * p.y * p.y; sum.xy += w * p.x * p.y;
    }
    ++sums[side].n;
  }
  const float y_bottom = std::max(warp_.source[0].y, warp_.source[3].y);
  const float y_top = std::min(warp_.source[1].y, warp_.source[2].y);
  for (int side = 0; side < 2; ++side) {
    const auto& s = sums[side];
    if (s.n < 2) continue;
    const double det = s.w * s.yy - s.y * s.y;
    if (std::abs(det) < 1e-9) continue;
    const double m = (s.w * s.xy - s.y * s.x) / det, q = (s.x - m * s.y) / s.w;
    auto at = [&](float frame_y) {
      const double y = (frame_y - box.y) / 2.0;
      return cv::Point2f(static_cast<float>(2 * (m * y + q) + box.x), frame_y);
    };
    StraightLaneLine line{at(y_bottom), at(y_top), s.n};
    (side == 0 ? lanes.near_left : lanes.near_right) = line;
  }
}

LaneFinder::Side LaneFinder::search(const std::optional<Polynomial2>& prior, double seed_x) const {
  const cv::Mat& mask = birds_eye_mask_;
  const int h = mask.rows, w = mask.cols, margin = options_.window_margin_px;
  const int window_rows = std::max(1, h / std::max(1, options_.windows));
  std::vector<cv::Point2f> points;  // (x, rows up from the bottom)
  int yellow = 0, coloured = 0;  // paint pixels by colour (ridge-only pixels have none)
  double guess = seed_x, step = 0;  // the course so far, per window
  int last_found = -1;
  double last_found_x = 0;
  for (int i = 0; i * window_rows < h; ++i) {
    const int up0 = i * window_rows, up1 = std::min(h, up0 + window_rows);
    const double centre = prior ? prior->at(0.5 * (up0 + up1)) : guess;
    const int x0 = std::max(0, cvRound(centre) - margin), x1 = std::min(w, cvRound(centre) + margin + 1);
    int count = 0;
    double sum_x = 0;
    const size_t first = points.size();
    for (int up = up0; up < up1 && x0 < x1; ++up) {
      const uint8_t* row = mask.ptr<uint8_t>(h - 1 - up);
      for (int x = x0; x < x1; ++x) {
        if (!row[x]) continue;
        points.emplace_back(static_cast<float>(x), static_cast<float>(up));
        if (row[x] & kLaneMaskYellow) ++yellow;
        if (row[x] & (kLaneMaskYellow | kLaneMaskWhite)) ++coloured;
        sum_x += x;
        ++count;
      }
    }
    if (count >= options_.min_window_pixels) {
      const double found = sum_x / count;
      if (last_found >= 0) step = (found - last_found_x) / (i - last_found);
      last_found = i;
      last_found_x = found;
      guess = found + step;
    } else {
      // Too little paint (a dash's gap): drop the stray pixels, keep the course.
      points.resize(first);
      guess = centre + step;
    }
  }

  Side side;
  if (static_cast<int>(points.size()) < options_.min_line_pixels) return side;
  float lowest = h, highest = 0;
  for (const auto& p : points) {
    lowest = std::min(lowest, p.y);
    highest = std::max(highest, p.y);
  }
  // A short stretch of paint cannot tell a bend: fit a straight line then.
  const bool quadratic = highest - lowest > 0.4f * h;
  auto fit = fit_polynomial(points, quadratic, 1.0 / h);
  if (fit) {  // one pass without the far outliers (other paint in the window)
    std::vector<cv::Point2f> inliers;
    for (const auto& p : points)
      if (std::abs(fit->at(p.y) - p.x) < 0.5 * margin) inliers.push_back(p);
    if (static_cast<int>(inliers.size()) >= options_.min_line_pixels) {
      fit = fit_polynomial(inliers, quadratic, 1.0 / h);
      side.n_pixels = static_cast<int>(inliers.size());
    }
  }
  if (!fit || side.n_pixels == 0) return side;
  side.fit_px = fit;
  side.lowest = lowest;
  side.highest = highest;
  side.points.clear();
  for (const auto& p : points)
    if (std::abs(fit->at(p.y) - p.x) < 0.5 * margin) side.points.push_back(p);
  side.yellow = coloured ? static_cast<float>(yellow) / coloured : 0.f;

  // Painted fraction: bands of rows with paint within a few pixels of the fit.
  constexpr int kBand = 4, kReach = 3;
  int bands = 0, painted = 0;
  for (int up0 = 0; up0 + kBand <= h; up0 += kBand) {
    const int x = cvRound(fit->at(up0 + 0.5 * kBand));
    if (x < kReach || x >= w - kReach) continue;
    ++bands;
    bool paint = false;
    for (int up = up0; up < up0 + kBand && !paint; ++up) {
      const uint8_t* row = mask.ptr<uint8_t>(h - 1 - up);
      for (int dx = -kReach; dx <= kReach && !paint; ++dx) paint = row[x + dx] != 0;
    }
    painted += paint;
  }
  side.painted = bands ? static_cast<float>(painted) / bands : 0.f;
  return side;
}

LaneLine LaneFinder::make_line(const Track& track) const {
  LaneLine line;
  const Polynomial2& px = *track.fit_px;
  line.fit_m = to_metres(px);
  line.color = track.yellow >= options_.yellow_min_fraction ? LaneColor::Yellow : LaneColor::White;
  line.type = track.painted >= options_.solid_min_painted ? LaneType::Solid : LaneType::Dashed;
  line.painted_fraction = track.painted;
  line.n_pixels = track.n_pixels;
  const int h = warp_.size.height;
  constexpr int kPoints = 20;
  for (int i = 0; i < kPoints; ++i) {
    const double up = (h - 1) * i / (kPoints - 1.0);
    line.points.push_back(warp_.birds_eye_to_frame(
        {static_cast<float>(px.at(up)), static_cast<float>(h - 1 - up)}));
  }
  const double scale = 1.0 / std::max(1, warp_.frame_size.height);
  // The points are (x, y): fitted as x of y, like the bird's-eye fit.
  if (auto fit = fit_polynomial(line.points, true, scale)) line.fit_image = *fit;
  return line;
}

std::optional<Lanes> LaneFinder::find(const cv::Mat& frame) {
  cv::Mat bgr = frame;
  if (frame.channels() == 1) cv::cvtColor(frame, bgr, cv::COLOR_GRAY2BGR);
  CV_Assert(bgr.type() == CV_8UC3);
  CV_Assert(bgr.size() == warp_.frame_size);

  make_masks(bgr, birds_eye_mask_, near_mask_);
  return find_in_masks(birds_eye_mask_, near_mask_);
}

std::optional<Lanes> LaneFinder::find_in_masks(const cv::Mat& birds_eye_mask, const cv::Mat& near_mask) {
  CV_Assert(birds_eye_mask.type() == CV_8UC1 && birds_eye_mask.size() == plan_.birds_eye_size);
  birds_eye_mask_ = birds_eye_mask;  // a header: the search reads it, no copy
  Lanes lanes;
  find_near_field(near_mask, lanes);

  // Seeds: the near-field line's foot, else the paint nearest the car in the
  // near half of the view, else a nominal lane.
  const int w = birds_eye_mask_.cols, h = birds_eye_mask_.rows;
  const double vehicle = warp_.vehicle_x_px, reach = 1.5 * warp_.lane_px;
  double seeds[2] = {vehicle - 0.5 * warp_.lane_px, vehicle + 0.5 * warp_.lane_px};
  {
    std::vector<int> columns(w, 0);
    for (int y = h / 2; y < h; ++y) {
      const uint8_t* row = birds_eye_mask_.ptr<uint8_t>(y);
      for (int x = 0; x < w; ++x) columns[x] += row[x] != 0;
    }
    for (int side = 0; side < 2; ++side) {
      const int from = std::max(0, cvRound(side ? vehicle : vehicle - reach));
      const int to = std::min(w, cvRound(side ? vehicle + reach : vehicle));
      // The paint nearest the car that is strong enough, not the strongest:
      // the neighbouring lane's line may show more paint than a worn ego line.
      int strongest = 0;
      for (int x = from; x < to; ++x) strongest = std::max(strongest, columns[x]);
      const int enough = std::max(1, strongest / 3);
      int best = -1;
      if (side == 0) {
        for (int x = to - 1; x >= from && best < 0; --x)
          if (columns[x] >= enough) best = x;
      } else {
        for (int x = from; x < to && best < 0; ++x)
          if (columns[x] >= enough) best = x;
      }
      // The column with the most paint of that stroke, a line's width on.
      if (best >= 0) {
        const int stroke_end = side == 0 ? std::max(from, best - 8) : std::min(to - 1, best + 8);
        int peak = best;
        for (int x = std::min(best, stroke_end); x <= std::max(best, stroke_end); ++x)
          if (columns[x] > columns[peak]) peak = x;
        seeds[side] = peak;
      }
      const auto& near = side ? lanes.near_right : lanes.near_left;
      if (near) {
        const double foot = warp_.frame_to_birds_eye(near->bottom).x;
        if (foot >= from && foot < to) seeds[side] = foot;
      }
    }
  }

  auto plausible = [&](const Side& l, const Side& r) {
    if (!l.fit_px || !r.fit_px) return false;
    // The ego lane has the car between its lines.
    if (!(l.fit_px->c < vehicle && vehicle < r.fit_px->c)) return false;
    const double sx = warp_.metres_per_px_x;
    double near_width = 0, far_width = 0;
    for (int k = 0; k <= 2; ++k) {
      const double up = (h - 1) * k / 2.0;
      const double width = (r.fit_px->at(up) - l.fit_px->at(up)) * sx;
      if (width < options_.min_lane_width_m || width > options_.max_lane_width_m) return false;
      (k == 0 ? near_width : far_width) = width;
    }
    return std::abs(far_width - near_width) <= options_.max_width_change_m;
  };

  // A search, then a second one around its own fit: the windows follow the
  // line, the second pass gathers all of its paint (far dashes included).
  auto search_refined = [&](const std::optional<Polynomial2>& prior, double seed) {
    Side side = search(prior, seed);
    if (side.fit_px) {
      Side refined = search(side.fit_px, seed);
      if (refined.fit_px) side = refined;
    }
    return side;
  };
  // Lines are parallel: the stronger line, shifted by the lane's width, is
  // where to look for the weaker one (a dashed line on a bend).
  // Each line in turn is kept and the other sought beside it; the plausible
  // pair with more paint wins.
  auto pair_up = [&](Side& left_side, Side& right_side) {
    std::optional<std::pair<Side, Side>> best;
    for (int keep = 0; keep < 2; ++keep) {
      const Side& kept = keep == 0 ? left_side : right_side;
      if (!kept.fit_px) continue;
      Polynomial2 guess = *kept.fit_px;
      guess.c += (keep == 0 ? 1 : -1) * warp_.lane_px;
      const Side other = search_refined(guess, guess.c);
      const Side& l = keep == 0 ? kept : other;
      const Side& r = keep == 0 ? other : kept;
      if (plausible(l, r) && (!best || l.n_pixels + r.n_pixels > best->first.n_pixels + best->second.n_pixels))
        best = std::make_pair(l, r);
    }
    if (best) left_side = best->first, right_side = best->second;
  };

  const bool tracking = has_lane_;
  Side left = search_refined(tracking ? left_.fit_px : std::nullopt, seeds[0]);
  Side right = search_refined(tracking ? right_.fit_px : std::nullopt, seeds[1]);
  if (tracking && !plausible(left, right)) {  // lost the track: search afresh
    left = search_refined(std::nullopt, seeds[0]);
    right = search_refined(std::nullopt, seeds[1]);
  }
  if (!plausible(left, right)) pair_up(left, right);

  // A line with little paint, or paint over a short stretch only (a dashed
  // line with a dash or two in view, the rest in a shadow), cannot tell the
  // road's bend; its own quadratic swings off where it has no paint. Lines
  // are parallel: it takes the other line's shape, placed on its own paint
  // (the median offset of its pixels).
  auto follow = [&](Side& weak, const Side& strong) {
    const float span = weak.highest - weak.lowest, strong_span = strong.highest - strong.lowest;
    const bool little = weak.n_pixels < options_.weak_line_ratio * strong.n_pixels;
    const bool short_span = span < options_.weak_line_ratio * strong_span;
    if ((!little && !short_span) || weak.points.empty()) return;
    Polynomial2 f = *strong.fit_px;
    std::vector<double> offsets;
    offsets.reserve(weak.points.size());
    for (const auto& p : weak.points) offsets.push_back(p.x - (f.at(p.y) - f.c));
    std::nth_element(offsets.begin(), offsets.begin() + long(offsets.size() / 2), offsets.end());
    f.c = offsets[offsets.size() / 2];
    weak.fit_px = f;
  };
  if (plausible(left, right) && options_.weak_line_ratio > 0) {
    Side l = left, r = right;
    if (left.n_pixels < right.n_pixels) follow(l, right); else follow(r, left);
    if (plausible(l, r)) left = l, right = r;
  }

  if (plausible(left, right)) {
    const double a = has_lane_ ? options_.smoothing : 1.0;
    auto update = [a](Track& track, const Side& side) {
      if (!track.fit_px) track.fit_px = side.fit_px, track.painted = side.painted, track.yellow = side.yellow;
      auto& f = *track.fit_px;
      const auto& n = *side.fit_px;
      f = {a * n.a + (1 - a) * f.a, a * n.b + (1 - a) * f.b, a * n.c + (1 - a) * f.c};
      track.painted = static_cast<float>(a * side.painted + (1 - a) * track.painted);
      track.yellow = static_cast<float>(a * side.yellow + (1 - a) * track.yellow);
      track.n_pixels = side.n_pixels;
    };
    if (!has_lane_) left_ = {}, right_ = {};
    update(left_, left);
    update(right_, right);
    has_lane_ = true;
    frames_held_ = 0;
  } else if (has_lane_ && frames_held_ < options_.hold_frames) {
    ++frames_held_;
    lanes.held = true;
  } else {
    reset();
    // One line alone, fresh: reported, never completed into an invented lane.
    const Side& only = left.fit_px ? left : right;
    if (!only.fit_px || (left.fit_px && right.fit_px)) return std::nullopt;
    Track track{only.fit_px, only.painted, only.yellow, only.n_pixels};
    (left.fit_px ? lanes.left : lanes.right) = make_line(track);
    const LaneLine& line = left.fit_px ? *lanes.left : *lanes.right;
    lanes.score = 0.5f * std::min(1.f, line.n_pixels / 200.f);
    return lanes;
  }

  lanes.left = make_line(left_);
  lanes.right = make_line(right_);
  const Polynomial2& l = lanes.left->fit_m;
  const Polynomial2& r = lanes.right->fit_m;
  const double a = 0.5 * (l.a + r.a), b = 0.5 * (l.b + r.b);
  const double radius = std::pow(1 + b * b, 1.5) / std::max(1e-12, std::abs(2 * a));
  if (radius <= options_.straight_radius_m) lanes.radius_m = radius;
  lanes.offset_m = -0.5 * (l.c + r.c);
  if (lanes.radius_m && radius < options_.hint_radius_m) {
    lanes.hint = a > 0 ? SteeringHint::Right : SteeringHint::Left;  // x grows to the right ahead
  } else if (std::abs(*lanes.offset_m) > options_.hint_offset_m) {
    lanes.hint = *lanes.offset_m > 0 ? SteeringHint::Left : SteeringHint::Right;
  }
  const float found = 0.5f * (std::min(1.f, left_.n_pixels / 200.f) + std::min(1.f, right_.n_pixels / 200.f));
  lanes.score = lanes.held ? found * std::pow(0.7f, static_cast<float>(frames_held_)) : found;
  return lanes;
}

}  // namespace vg
