#include "segment_finder.h"

#include "edges.h"
#include "geometry.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <vector>

namespace vg {
namespace {

// Canny thresholds from the region itself: the pattern's edges are the region's
// strongest gradients, so a fraction of a high percentile adapts to contrast,
// lighting and blur without constants tied to one camera.
void auto_canny(const cv::Mat& dx, const cv::Mat& dy, const cv::Mat& region_mask, double& low,
                double& high) {
  int hist[1024] = {0};
  int count = 0;
  for (int y = 0; y < dx.rows; ++y) {
    const short* gx = dx.ptr<short>(y);
    const short* gy = dy.ptr<short>(y);
    const uint8_t* m = region_mask.empty() ? nullptr : region_mask.ptr<uint8_t>(y);
    for (int x = 0; x < dx.cols; ++x) {
      if (m && !m[x]) continue;
      const int mag = std::min(1023, (std::abs(gx[x]) + std::abs(gy[x])) >> 1);
      ++hist[mag];
      ++count;
    }
  }
  // The 98th percentile: ink edges cover a few percent of a pattern's region.
  const int target = count - count / 50;
  int acc = 0, p98 = 0;
  for (int i = 0; i < 1024; ++i) {
    acc += hist[i];
    if (acc >= target) {
      p98 = i;
      break;
    }
  }
  high = std::max(30.0, 2.0 * p98 * 0.45);
  low = 0.4 * high;
}

void hough(const cv::Mat& edges, int threshold, double angle_step_deg, double min_length, double max_gap,
           std::vector<cv::Vec4i>& out) {
  cv::HoughLinesP(edges, out, 1.0, angle_step_deg * CV_PI / 180.0, threshold, min_length, max_gap);
}


// The region as a polygon in pixels of an image of `size`.
std::vector<cv::Point> region_pixels(const RegionPolygon& region, cv::Size size) {
  std::vector<cv::Point> out;
  for (const cv::Point2f& p : region)
    out.emplace_back(int(std::lround(p.x * float(size.width - 1))), int(std::lround(p.y * float(size.height - 1))));
  return out;
}

}  // namespace

// Moves a Hough segment onto the edge it came from, to a fraction of a pixel:
// along the segment, the gradient's peak across it (a parabola through the
// three samples around the peak), then a least-squares line through the peaks.
// Hough alone is quantised to a pixel and a degree.
bool refine_on_gradients(const cv::Mat& dx, const cv::Mat& dy, const cv::Vec4i& seg_in, cv::Vec4f& out) {
  const cv::Point2f a{float(seg_in[0]), float(seg_in[1])}, b{float(seg_in[2]), float(seg_in[3])};
  const float len = float(cv::norm(b - a));
  if (len < 2.f) return false;
  const cv::Point2f d = (b - a) / len, n(-d.y, d.x);
  auto magnitude = [&](cv::Point2f p) {
    const int x = int(std::lround(p.x)), y = int(std::lround(p.y));
    if (x < 0 || y < 0 || x >= dx.cols || y >= dx.rows) return 0.f;
    // The gradient's component across the segment: an edge's, not a corner's.
    return std::abs(float(dx.at<short>(y, x)) * n.x + float(dy.at<short>(y, x)) * n.y);
  };
  std::vector<cv::Point2f> peaks;
  const int steps = std::max(3, int(len / 1.5f));
  for (int i = 1; i < steps; ++i) {
    const cv::Point2f p = a + (len * float(i) / float(steps)) * d;
    float best = -1.f;
    int best_k = 0;
    float m[7];
    for (int k = -3; k <= 3; ++k) {
      m[k + 3] = magnitude(p + float(k) * n);
      if (m[k + 3] > best) {
        best = m[k + 3];
        best_k = k;
      }
    }
    if (best_k == -3 || best_k == 3 || best <= 0.f) continue;
    const float l = m[best_k + 2], c = m[best_k + 3], r = m[best_k + 4];
    const float den = l - 2.f * c + r;
    const float off = den < 0.f ? 0.5f * (l - r) / den : 0.f;
    peaks.push_back(p + (float(best_k) + off) * n);
  }
  if (peaks.size() < 3) return false;
  cv::Point2f fp, fd;
  if (!fit_line_robust(peaks, 1.f, 3, fp, fd)) return false;
  const float ta = (a - fp).dot(fd), tb = (b - fp).dot(fd);
  const cv::Point2f ra = fp + ta * fd, rb = fp + tb * fd;
  out = {ra.x, ra.y, rb.x, rb.y};
  return true;
}

// Straight sides of the ink shapes inside a ring: the region's own Otsu
// threshold, the outlines of its blobs, and each outline's polygon. Hough
// misses short sides where figures come close (the triangles' tips near the
// centre); a blob's outline has them all. Appended to `out` as segments.
void outline_edges(const cv::Mat& patch, const cv::Mat& disc, double min_length, std::vector<cv::Vec4i>& out) {
  cv::Mat ink;
  cv::threshold(patch, ink, 0, 255, cv::THRESH_BINARY_INV | cv::THRESH_OTSU);
  ink &= disc;
  std::vector<std::vector<cv::Point>> outlines;
  cv::findContours(ink, outlines, cv::RETR_LIST, cv::CHAIN_APPROX_SIMPLE);
  std::vector<cv::Point> polygon;
  for (const auto& outline : outlines) {
    if (cv::contourArea(outline) < min_length * min_length * 0.2) continue;
    cv::approxPolyDP(outline, polygon, 1.5, true);
    if (polygon.size() < 3 || polygon.size() > 16) continue;
    for (size_t k = 0; k < polygon.size(); ++k) {
      const cv::Point a = polygon[k], b = polygon[(k + 1) % polygon.size()];
      if (cv::norm(b - a) >= min_length) out.push_back({a.x, a.y, b.x, b.y});
    }
  }
}

RegionPolygon road_trapezoid(cv::Point2f vp, float bottom_width, float top) {
  const cv::Point2f left(vp.x - 0.5f * bottom_width, 1.f), right(vp.x + 0.5f * bottom_width, 1.f);
  return {left, left + top * (vp - left), right + top * (vp - right), right};
}

std::optional<RegionPolygon> parse_region(const std::string& text, std::string& error) {
  RegionPolygon out;
  std::string rest = text;
  for (char& c : rest)
    if (c == '\t' || c == '\n' || c == ';') c = ' ';
  size_t at = 0;
  while (true) {
    at = rest.find_first_not_of(' ', at);
    if (at == std::string::npos) break;
    const size_t end = std::min(rest.find(' ', at), rest.size());
    const std::string pair = rest.substr(at, end - at);
    float x = 0, y = 0;
    char tail = 0;
    if (std::sscanf(pair.c_str(), "%f,%f%c", &x, &y, &tail) != 2) {
      error = "'" + pair + "' is not a point: write x,y (fractions of the frame)";
      return std::nullopt;
    }
    if (!(x >= 0.f && x <= 1.f && y >= 0.f && y <= 1.f)) {
      error = "point '" + pair + "' lies outside the frame: x and y are fractions from 0 to 1";
      return std::nullopt;
    }
    out.emplace_back(x, y);
    at = end;
  }
  if (!out.empty() && out.size() < 3) {
    error = "a region needs at least three points, got " + std::to_string(out.size());
    return std::nullopt;
  }
  if (out.size() > 64) {
    error = "a region has at most 64 points, got " + std::to_string(out.size());
    return std::nullopt;
  }
  return out;
}

std::vector<cv::Vec4i> hough_peak_segments(const cv::Mat& edges, int threshold, double min_length, double max_gap) {
  CV_Assert(edges.type() == CV_8UC1);
  constexpr int kAngles = 180;
  const int w = edges.cols, h = edges.rows;
  const int numrho = int(std::lrint((w + h) * 2 + 1));
  const int min_len = int(std::lrint(min_length)), gap_max = int(std::lrint(max_gap));
  float table[2 * kAngles];
  for (int n = 0; n < kAngles; ++n) {
    table[2 * n] = float(std::cos(double(n) * (CV_PI / 180.0)));
    table[2 * n + 1] = float(std::sin(double(n) * (CV_PI / 180.0)));
  }
  std::vector<int> acc(size_t(kAngles) * size_t(numrho), 0);
  for (int y = 0; y < h; ++y) {
    const uint8_t* row = edges.ptr<uint8_t>(y);
    for (int x = 0; x < w; ++x)
      if (row[x])
        for (int n = 0; n < kAngles; ++n)
          ++acc[size_t(n) * size_t(numrho) + size_t(std::lrint(double(float(x) * table[2 * n] + float(y) * table[2 * n + 1])) + (numrho - 1) / 2)];
  }
  // The lines: cells with enough votes, the largest within kHoughPeakReach.
  struct Peak {
    int n, r, votes;
  };
  std::vector<Peak> peaks;
  for (int n = 0; n < kAngles; ++n)
    for (int r = 0; r < numrho; ++r) {
      const int v = acc[size_t(n) * size_t(numrho) + size_t(r)];
      if (v < threshold) continue;
      bool peak = true;
      for (int dn = -kHoughPeakReach; dn <= kHoughPeakReach && peak; ++dn)
        for (int dr = -kHoughPeakReach; dr <= kHoughPeakReach && peak; ++dr) {
          if (!dn && !dr) continue;
          // Past either end of the angles the line is the other end's, rho negated.
          int nn = n + dn, rr = r + dr;
          if (nn < 0 || nn >= kAngles) nn = (nn + kAngles) % kAngles, rr = numrho - 1 - rr;
          if (rr < 0 || rr >= numrho) continue;
          const int o = acc[size_t(nn) * size_t(numrho) + size_t(rr)];
          peak = !(o > v || (o == v && nn * numrho + rr < n * numrho + r));
        }
      if (peak) peaks.push_back({n, r, v});
    }
  // Each line's walk: the edge pixels within a pixel across it, in order
  // along it (-1: none at that step); `visit(t, pixel)` for each.
  auto walk = [&](const Peak& pk, auto&& visit) {
    const float c = table[2 * pk.n], s = table[2 * pk.n + 1];
    const float rho = float(pk.r - (numrho - 1) / 2);
    const float px = rho * c, py = rho * s, dx = -s, dy = c;
    const int ax = std::abs(c) > 0.3827f ? (c > 0.f ? 1 : -1) : 0, ay = std::abs(s) > 0.3827f ? (s > 0.f ? 1 : -1) : 0;
    for (int t = -(w + h); t <= w + h; ++t) {
      const int x = int(std::lrint(double(px + float(t) * dx))), y = int(std::lrint(double(py + float(t) * dy)));
      for (int k = -1; k <= 1; ++k) {
        const int xx = x + k * ax, yy = y + k * ay;
        if (xx >= 0 && yy >= 0 && xx < w && yy < h && edges.at<uint8_t>(yy, xx)) visit(t, x, y, yy * w + xx);
      }
      visit(t, x, y, -1);  // the step's end
    }
  };
  // An edge pixel belongs to the strongest line through it (ties to the
  // first in scan order): a weaker line crossing or shadowing it does not
  // count it, as the probabilistic transform removes a found segment's
  // pixels from the votes.
  const uint64_t cells = uint64_t(kAngles) * uint64_t(numrho);
  std::vector<uint64_t> owner(size_t(w) * size_t(h), 0);  // 0: no line
  for (const Peak& pk : peaks) {
    const uint64_t key = uint64_t(pk.votes) * cells + (cells - 1 - (uint64_t(pk.n) * uint64_t(numrho) + uint64_t(pk.r)));
    walk(pk, [&](int, int, int, int pixel) {
      if (pixel >= 0 && owner[size_t(pixel)] < key) owner[size_t(pixel)] = key;
    });
  }
  std::vector<cv::Vec4i> out;
  for (const Peak& pk : peaks) {
    const uint64_t key = uint64_t(pk.votes) * cells + (cells - 1 - (uint64_t(pk.n) * uint64_t(numrho) + uint64_t(pk.r)));
    int sx = 0, sy = 0, lx = 0, ly = 0, gap = 0;
    bool in_run = false, hit = false;
    auto close_run = [&] {
      if (!in_run) return;
      in_run = false;
      const int ex = lx - sx, ey = ly - sy;
      if (ex * ex + ey * ey >= min_len * min_len) out.push_back({sx, sy, lx, ly});
    };
    walk(pk, [&](int, int x, int y, int pixel) {
      if (pixel >= 0) {
        hit = hit || owner[size_t(pixel)] == key;
        return;
      }
      if (hit) {
        if (!in_run) in_run = true, sx = x, sy = y;
        lx = x, ly = y;
        gap = 0;
      } else if (in_run && ++gap > gap_max) {
        close_run();
      }
      hit = false;
    });
    close_run();
  }
  return out;
}

cv::Rect ring_read_box(const Ellipse& ring, cv::Size frame) {
  const float half = kRingReadReach * 0.5f * std::max(ring.axes.width, ring.axes.height) + float(kRingReadPad);
  const int x0 = int(std::floor(ring.center.x - half)), y0 = int(std::floor(ring.center.y - half));
  const int x1 = int(std::ceil(ring.center.x + half)), y1 = int(std::ceil(ring.center.y + half));
  return cv::Rect(cv::Point(x0, y0), cv::Point(x1 + 1, y1 + 1)) & cv::Rect({0, 0}, frame);
}

int SegmentFinder::patch_half() const {
  return int(std::ceil(params_.normalized_radius * params_.region_radius)) + 2;
}

bool SegmentFinder::reads_within_ring_read_boxes() const {
  const SegmentFinder defaults;
  return params_.region_radius <= defaults.params().region_radius &&
         patch_half() * defaults.params().normalized_radius <= defaults.patch_half() * params_.normalized_radius;
}

std::vector<SegmentFinder::RingPatch> SegmentFinder::ring_patches(const cv::Mat& gray,
                                                                  const std::vector<Ellipse>& ellipses,
                                                                  const std::vector<float>* roughness) const {
  CV_Assert(gray.type() == CV_8UC1);
  std::vector<RingPatch> out;
  const int rn = params_.normalized_radius;
  const int half = patch_half();
  const int side = 2 * half + 1;
  for (size_t i = 0; i < ellipses.size(); ++i) {
    const Ellipse& e = ellipses[i];
    if (!region_.empty() && cv::pointPolygonTest(region_pixels(region_, gray.size()), e.center, false) < 0) continue;
    if (params_.max_interior_roughness > 0.f &&
        (roughness ? (*roughness)[i] : ring_interior_roughness(gray, e)) > params_.max_interior_roughness)
      continue;
    RingPatch p;
    p.ellipse = int(i);
    // Search inside the ring's hole: its edges would give chords, not the figure.
    float reach = params_.region_radius;
    if (e.inner_radius > 0.f) reach = std::min(reach, 0.92f * e.inner_radius / e.mean_radius());
    p.disc = cv::Mat::zeros(side, side, CV_8U);
    cv::circle(p.disc, {half, half}, int(rn * reach), cv::Scalar(255), cv::FILLED);
    // Affine map from the patch (a circle of radius rn at (half, half)) to the
    // image (the ellipse): the region looks the same at every distance and tilt.
    const double th = e.angle_deg * CV_PI / 180.0;
    const double a = 0.5 * e.axes.width / rn, b = 0.5 * e.axes.height / rn;
    const double c = std::cos(th), s = std::sin(th);
    p.to_image = cv::Matx23d(c * a, -s * b, 0, s * a, c * b, 0);
    p.to_image(0, 2) = e.center.x - (p.to_image(0, 0) * half + p.to_image(0, 1) * half);
    p.to_image(1, 2) = e.center.y - (p.to_image(1, 0) * half + p.to_image(1, 1) * half);
    out.push_back(std::move(p));
  }
  return out;
}

void SegmentFinder::make_patch(const cv::Mat& gray, RingPatch& p) const {
  const int side = 2 * patch_half() + 1;
  cv::warpAffine(gray, p.blurred, cv::Mat(p.to_image), {side, side}, cv::INTER_LINEAR | cv::WARP_INVERSE_MAP,
                 cv::BORDER_REPLICATE);
  // Upsampled small rings are soft; a light blur evens out the downsampled ones.
  cv::GaussianBlur(p.blurred, p.blurred, {5, 5}, 0);
  cv::Sobel(p.blurred, p.dx, CV_16S, 1, 0, 3);
  cv::Sobel(p.blurred, p.dy, CV_16S, 0, 1, 3);
  p.edges.release();
  if (!params_.ring_hough) return;
  double low = params_.canny_low, high = params_.canny_high;
  if (low <= 0 || high <= 0) auto_canny(p.dx, p.dy, p.disc, low, high);
  canny_l1(p.dx, p.dy, low, high, p.edges);  // cv::Canny's edges, faster
  p.edges &= p.disc;
  // A digital edge wanders by a pixel around its line: thickened, the whole of
  // it stays inside Hough's one-pixel corridor, so a side comes out in one piece.
  if (params_.thicken_edges) cv::dilate(p.edges, p.edges, cv::Mat(), {-1, -1}, 1);
}

std::vector<Segment> SegmentFinder::segments_from_patches(const cv::Mat& gray, std::vector<RingPatch>& patches) const {
  std::vector<Segment> segments;
  const int rn = params_.normalized_radius;
  std::vector<cv::Vec4i> lines;
  for (RingPatch& p : patches) {
    const cv::Matx23d& to_image = p.to_image;
    auto map = [&](float x, float y) {
      return cv::Point2f(float(to_image(0, 0) * x + to_image(0, 1) * y + to_image(0, 2)),
                         float(to_image(1, 0) * x + to_image(1, 1) * y + to_image(1, 2)));
    };
    // A ring the frame's edge cuts is resampled with the edge row repeated:
    // the streaks that leaves off the frame are no edges of the pad.
    const cv::Rect2f inside(-0.5f, -0.5f, float(gray.cols), float(gray.rows));
    auto add = [&](const cv::Vec4f& l) {
      const Segment s{map(l[0], l[1]), map(l[2], l[3]), p.ellipse};
      if (inside.contains(0.5f * (s.a + s.b))) segments.push_back(s);
    };
    if (p.refined_given) {
      for (const cv::Vec4f& l : p.refined) add(l);
      continue;
    }
    lines.clear();
    if (params_.ring_hough && p.lines_given)
      lines = p.lines;
    else if (params_.ring_hough && !p.edges.empty())
      hough(p.edges, params_.hough_threshold, params_.hough_angle_step, params_.min_length * rn, params_.max_gap * rn,
            lines);  // thickened already (make_patch)
    if (params_.outline_segments && p.outlines_given)
      lines.insert(lines.end(), p.outline_lines.begin(), p.outline_lines.end());
    else if (params_.outline_segments && !p.blurred.empty())
      outline_edges(p.blurred, p.disc, params_.min_length * rn, lines);
    for (const cv::Vec4i& raw : lines) {
      cv::Vec4f l;
      if (refine_on_gradients(p.dx, p.dy, raw, l)) add(l);
    }
  }
  return segments;
}

std::vector<Segment> SegmentFinder::in_ellipses(const cv::Mat& gray, const std::vector<Ellipse>& ellipses,
                                                const PatchFunc& patches_elsewhere,
                                                const std::vector<float>* roughness) const {
  CV_Assert(!roughness || roughness->size() == ellipses.size());
  std::vector<RingPatch> patches = ring_patches(gray, ellipses, roughness);
  if (patches_elsewhere)
    patches_elsewhere(patches);
  else
    for (RingPatch& p : patches) make_patch(gray, p);
  return segments_from_patches(gray, patches);
}

int ink_extent(const cv::Mat& mask, int enough) {
  CV_Assert(mask.type() == CV_8UC1);
  constexpr int kCell = 4;
  const int w = mask.cols, h = mask.rows;
  const int cw = (w + kCell - 1) / kCell, ch = (h + kCell - 1) / kCell;
  // Kept between calls, as the stages keep theirs.
  thread_local std::vector<uint64_t> tls_row;
  thread_local std::vector<uint8_t> tls_cells;
  std::vector<uint64_t>& row = tls_row;      // the OR of a cell row's pixel rows, 8 bytes a word
  std::vector<uint8_t>& cells = tls_cells;   // one cell row, 1 = ink
  const size_t words = size_t((cw * kCell + 7) / 8);
  row.resize(words);
  cells.resize(size_t(cw));
  struct Region {
    int parent, x0, y0, x1, y1;  // cells, inclusive
  };
  struct Run {
    int x0, x1, id;  // cells [x0, x1)
  };
  thread_local std::vector<Region> tls_regions;
  thread_local std::vector<Run> tls_runs;
  std::vector<Region>& regions = tls_regions;
  std::vector<Run>& runs = tls_runs;
  regions.clear();
  const size_t max_runs = size_t(cw / 2 + 1);
  runs.resize(2 * max_runs);
  Run* prev = runs.data();
  Run* cur = runs.data() + max_runs;
  size_t n_prev = 0;
  auto root = [&](int i) {
    while (regions[size_t(i)].parent != i) {
      regions[size_t(i)].parent = regions[size_t(regions[size_t(i)].parent)].parent;
      i = regions[size_t(i)].parent;
    }
    return i;
  };
  // A region's extent in px: its cells' span, cut at the frame's edge.
  auto extent = [&](const Region& r) {
    return std::max(std::min(w, (r.x1 + 1) * kCell) - r.x0 * kCell, std::min(h, (r.y1 + 1) * kCell) - r.y0 * kCell);
  };
  int best = 0;
  for (int cy = 0; cy < ch; ++cy) {
    std::fill(row.begin(), row.end(), 0ull);
    for (int y = cy * kCell; y < std::min(h, (cy + 1) * kCell); ++y) {
      const uint8_t* m = mask.ptr<uint8_t>(y);
      int x = 0;
      for (; x + 8 <= w; x += 8) {
        uint64_t v;
        std::memcpy(&v, m + x, 8);
        row[size_t(x / 8)] |= v;
      }
      for (; x < w; ++x) row[size_t(x / 8)] |= uint64_t(m[x]) << (8 * (x % 8));
    }
    for (int cx = 0; cx < cw; ++cx) {
      uint32_t v;
      std::memcpy(&v, reinterpret_cast<const uint8_t*>(row.data()) + size_t(cx * kCell), 4);
      cells[size_t(cx)] = v != 0;
    }
    size_t n_cur = 0, q = 0;
    for (int cx = 0; cx < cw;) {
      if (!cells[size_t(cx)]) {
        ++cx;
        continue;
      }
      const int x0 = cx;
      while (cx < cw && cells[size_t(cx)]) ++cx;
      const int x1 = cx;
      const int id = int(regions.size());
      regions.push_back({id, x0, cy, x1 - 1, cy});
      // The runs above that touch this one, diagonally included (8-connected).
      while (q < n_prev && prev[q].x1 < x0) ++q;
      int r = id;
      for (size_t k = q; k < n_prev && prev[k].x0 <= x1; ++k) {
        const int a = root(prev[k].id), b = root(r);
        if (a == b) continue;
        Region& ra = regions[size_t(a)];
        const Region& rb = regions[size_t(b)];
        ra.x0 = std::min(ra.x0, rb.x0);
        ra.y0 = std::min(ra.y0, rb.y0);
        ra.x1 = std::max(ra.x1, rb.x1);
        ra.y1 = std::max(ra.y1, rb.y1);
        regions[size_t(b)].parent = a;
        r = a;
      }
      best = std::max(best, extent(regions[size_t(root(r))]));
      if (best >= enough) return best;
      cur[n_cur++] = {x0, x1, id};
    }
    std::swap(prev, cur);
    n_prev = n_cur;
  }
  return best;
}

bool SegmentFinder::frame_search_wanted(const cv::Mat& mask) const {
  if (params_.frame_min_extent <= 0.f || mask.empty()) return true;
  const int need = int(std::ceil(params_.frame_min_extent * float(std::min(mask.cols, mask.rows))));
  return ink_extent(mask, need) >= need;
}

int SegmentFinder::frame_factor(cv::Size frame) const {
  // A whole factor: an area average is a plain block mean then, several times
  // cheaper than at a fractional scale.
  const int longest = std::max(frame.width, frame.height);
  return std::max(1, (longest + params_.frame_max_side - 1) / params_.frame_max_side);
}

cv::Mat SegmentFinder::frame_region(cv::Size edges_size) const {
  if (region_.empty()) return {};
  cv::Mat inside = cv::Mat::zeros(edges_size, CV_8U);
  cv::fillPoly(inside, std::vector<std::vector<cv::Point>>{region_pixels(region_, edges_size)}, cv::Scalar(255));
  return inside;
}

void SegmentFinder::frame_thresholds(const cv::Mat& dx, const cv::Mat& dy, double& low, double& high) const {
  low = params_.canny_low;
  high = params_.canny_high;
  if (low <= 0 || high <= 0) {
    auto_canny(dx, dy, cv::Mat(), low, high);
    // A close-range figure is ink on paper: its edges are far stronger than a
    // textured ground's, which would otherwise flood Hough.
    high = std::max(high, double(params_.frame_min_edge));
    low = 0.4 * high;
  }
}

SegmentFinder::FrameEdges SegmentFinder::frame_edges(const cv::Mat& gray) const {
  CV_Assert(gray.type() == CV_8UC1);
  FrameEdges out;
  out.factor = frame_factor(gray.size());
  cv::Mat small;
  if (out.factor > 1)
    downscale_area(gray, out.factor, small);
  else
    small = gray.clone();
  out.size = small.size();
  cv::GaussianBlur(small, small, {5, 5}, 0);
  cv::Sobel(small, out.dx, CV_16S, 1, 0, 3);
  cv::Sobel(small, out.dy, CV_16S, 0, 1, 3);
  double low, high;
  frame_thresholds(out.dx, out.dy, low, high);
  canny_l1(out.dx, out.dy, low, high, out.edges);  // cv::Canny's edges, faster
  if (const cv::Mat inside = frame_region(out.edges.size()); !inside.empty()) out.edges &= inside;
  return out;
}

std::vector<Segment> SegmentFinder::in_frame(const cv::Mat& gray) const {
  FrameEdges edges = frame_edges(gray);
  return segments_from_edges(edges);
}

std::vector<Segment> SegmentFinder::segments_from_edges(FrameEdges& frame) const {
  const cv::Mat& dx = frame.dx;
  const cv::Mat& dy = frame.dy;
  cv::Mat& edges = frame.edges;
  // The edges' (which another device's Hough may not have sent, nor its
  // refinement the gradients).
  const cv::Size small = frame.size;
  CV_Assert(!small.empty() && "FrameEdges::size is set");
  const double scale = 1.0 / frame.factor;
  const double unit = 0.5 * std::min(small.width, small.height);
  std::vector<cv::Vec4i> lines;
  CV_Assert((!frame.refined || (frame.lines && frame.refined->size() == frame.lines->size())) &&
            "refined segments come with their lines");
  // One degree here: a close-range figure's few long sides must each come out.
  if (frame.lines)
    lines = *frame.lines;
  else if (params_.frame_hough == FrameHough::Peaks)
    lines = hough_peak_segments(edges, params_.hough_threshold * 3, params_.min_length * unit, params_.max_gap * unit);
  else
    hough(edges, params_.hough_threshold * 3, 1.0, params_.min_length * unit, params_.max_gap * unit, lines);
  std::vector<Segment> segments;
  segments.reserve(lines.size());
  const float inv = float(1.0 / scale);
  // Pixel centres sit at integers in both images: x = (x' + 0.5) / scale - 0.5.
  auto up = [&](float x, float y) { return cv::Point2f((x + 0.5f) * inv - 0.5f, (y + 0.5f) * inv - 0.5f); };
  // A close-range figure is the frame's longest straight edges; textured ground
  // gives many short ones. Keeping the longest bounds the later stages' work.
  // The longest first, in an order of the lines alone, so that segments
  // refined here or elsewhere come out alike.
  std::vector<int> order(lines.size());
  for (size_t k = 0; k < order.size(); ++k) order[k] = int(k);
  std::sort(order.begin(), order.end(), [&](int i, int j) {
    const cv::Vec4i &a = lines[size_t(i)], &b = lines[size_t(j)];
    return std::hypot(a[2] - a[0], a[3] - a[1]) > std::hypot(b[2] - b[0], b[3] - b[1]);
  });
  order.resize(std::min(order.size(), size_t(params_.frame_max_segments)));
  for (int i : order) {
    cv::Vec4f l;
    if (frame.refined) {  // refined elsewhere
      const FrameEdges::Refined& r = (*frame.refined)[size_t(i)];
      if (!r.ok) continue;
      l = r.segment;
    } else if (!refine_on_gradients(dx, dy, lines[size_t(i)], l)) {
      continue;
    }
    segments.push_back({up(l[0], l[1]), up(l[2], l[3]), kFrameRegion});
  }
  return segments;
}

}  // namespace vg
