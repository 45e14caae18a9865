// One thread's work for each kernel of the whole line joiner on the device
// (line_kernels.cu, run by cuda_join.h), for the device and the host: the
// segments ordered longest first, grouped into lines region by region,
// the lines begun from short segments merged, refined on the frame's edges
// (join_ops.h's profiles), merged once more and refined again, numbered in
// the CPU's order and intersected pairwise -- vg::LineJoiner::run
// (line_joiner.cpp) operation for operation, so that on the host these
// functions give its lines and intersections to the bit
// (tests/cuda/test_join_grid.cpp).
//
// How the CPU's one list maps onto threads: a segment joins only a line of
// its own region, and two lines merge only within one, so each region is a
// thread of its own walking its segments in the CPU's order; a line lives
// in the slot of the segment that began it, and the CPU's index of a line
// is the number of live lines begun by an earlier segment.
#pragma once

#include <cmath>
#include <cstdint>

#include "fit_ops.h"   // tls_fit
#include "join_ops.h"  // EdgeLine, EdgePeak, edge_peak_at, kEdgeStep, VG_HD

namespace vg::cuda_ops {

constexpr int kMaxJoinSegments = 4096;    // a frame's segments the device joins (more: the CPU's)
constexpr int kMaxLineSamples = 72;       // edge samples a line (vg::edge_search makes at most 66)
constexpr int kMaxJoinCrossings = 16384;  // intersections a frame (more: the CPU's)
constexpr int kNoLine = -1;

struct JoinSegment {
  float ax, ay, bx, by;
  int region;  // its region's slot (JoinRegion)
};

// A region: ellipse k in slot k, the whole frame (kFrameRegion) in the last.
struct JoinRegion {
  float scale;                  // vg::LineJoiner's region_scale
  float cx, cy, width, height;  // the ellipse (Ellipse::center, axes)
  float cos_t, sin_t;           // of its angle, by the host's cos and sin (the device's may differ in the last bit)
  int ellipse;                  // 1: an ellipse (intersections must fall inside), 0: the frame
};

struct JoinSettings {
  float cos_tol;                 // cos(angle_tolerance_deg), as the CPU computes it
  float sin_min;                 // sin(min_intersection_angle_deg)
  float distance_tolerance, min_distance_tolerance;
  float extension, extension_px;
  int width, height;             // the frame's
  int refine;                    // refine on the frame's edges (JoinParams::refine and a frame)
  int segments, regions;         // counts
};

// A line in the slot of the segment that began it.
struct JoinLine {
  float px, py, dx, dy, t0, t1;  // JoinedLine's point, dir, t0, t1
  int region;                    // slot
  int head, tail;                // its segments, a list through JoinWork::seg_next, in the CPU's order
  int alive;                     // 0 once merged into another
  int merged;                    // took another in the refined merge (refined a second time)
  int next;                      // the region's next live line, in the CPU's order
  int rank;                      // the rank of the segment that began it
};

struct JoinCrossing {
  float x, y;
  float sin_abs;  // |sin| of the angle between the lines (the host takes its asin, as the CPU does)
  int a, b;       // the lines' indices (the CPU's)
  int region;     // slot
};

struct JoinHeader {
  int lines;      // live lines
  int crossings;  // intersections found (those past kMaxJoinCrossings not kept)
  int overflow;   // a line needed more than kMaxLineSamples samples: the frame is the CPU's
  int unused;
};

// Everything the kernels read and write (device pointers; host arrays in
// the grid tests).
struct JoinWork {
  const JoinSegment* segments;
  const JoinRegion* regions;
  JoinSettings s;
  float* length;      // [segments]
  int* rank;          // [segments] its place, longest first (stable)
  int* order;         // [segments] the segment at each rank
  JoinLine* lines;    // [segments] slots
  int* seg_next;      // [segments] the next segment of its line
  int* region_head;   // [regions] the region's first live line
  EdgeLine* edge;     // [segments] each line's edge search
  int* sample_count;  // [segments]
  float* ts;          // [segments * kMaxLineSamples]
  EdgePeak* peaks;    // [segments * kMaxLineSamples]
  int* index;         // [segments] the CPU's index of a live line
  JoinLine* out_lines;         // [segments] by index
  JoinCrossing* crossings;     // [kMaxJoinCrossings]
  JoinHeader* header;
  const uint8_t* gray;
  int stride;
  // The segments' count on the device when a kernel before made them there
  // (cuda_decision.h): each kernel reads it into s.segments first, the
  // buffers being sized for at most s.segments; nullptr: s.segments.
  const int* segment_count;
};

// The count the kernels work on (JoinWork::segment_count).
VG_HD inline void join_counted(JoinWork& w) {
  if (w.segment_count) {
    const int n = *w.segment_count;
    w.s.segments = n < 0 ? 0 : n < w.s.segments ? n : w.s.segments;
  }
}

// cv::norm of a Point2f (in doubles), as a float.
VG_HD inline float join_norm(float x, float y) {
  return static_cast<float>(sqrt(static_cast<double>(x) * x + static_cast<double>(y) * y));
}

VG_HD inline float join_cross(float ax, float ay, float bx, float by) { return ax * by - ay * bx; }

VG_HD inline float join_tolerance(const JoinWork& w, int region) {
  const float t = w.s.distance_tolerance * w.regions[region].scale;
  return w.s.min_distance_tolerance < t ? t : w.s.min_distance_tolerance;  // std::max
}

// Kernel 1, one thread a segment: its length, and its slot holds no line yet.
VG_HD inline void join_length_at(const JoinWork& w, int i) {
  const JoinSegment& s = w.segments[i];
  w.length[i] = join_norm(s.bx - s.ax, s.by - s.ay);
  w.lines[i].alive = 0;
}

// Kernel 2, one thread a segment: its place longest first, ties in input
// order (std::stable_sort's).
VG_HD inline void join_rank_at(const JoinWork& w, int i) {
  const float li = w.length[i];
  int r = 0;
  for (int j = 0; j < w.s.segments; ++j) {
    const float lj = w.length[j];
    r += (lj > li || (lj == li && j < i)) ? 1 : 0;
  }
  w.rank[i] = r;
  w.order[r] = i;
}

// The CPU's collinear(): the segment a-b along line l, both ends within tol.
VG_HD inline bool join_collinear(const JoinWork& w, const JoinLine& l, float ax, float ay, float bx, float by,
                                 float tol) {
  const float ex = bx - ax, ey = by - ay;
  const float len = join_norm(ex, ey);
  if (len <= 0.f) return false;
  const float ux = ex / len, uy = ey / len;
  if (fabsf(l.dx * ux + l.dy * uy) < w.s.cos_tol) return false;
  return fabsf(join_cross(l.dx, l.dy, ax - l.px, ay - l.py)) <= tol &&
         fabsf(join_cross(l.dx, l.dy, bx - l.px, by - l.py)) <= tol;
}

// The CPU's fit_line(): total least squares through the line's segments,
// each weighted by its length (its ends and midpoint stand for it).
VG_HD inline void join_fit_line(const JoinWork& w, JoinLine& line) {
  double sw = 0, sx = 0, sy = 0;
  for (int i = line.head; i != kNoLine; i = w.seg_next[i]) {
    const JoinSegment& s = w.segments[i];
    const double wt = w.length[i];
    sw += wt;
    sx += wt * 0.5 * static_cast<double>(s.ax + s.bx);
    sy += wt * 0.5 * static_cast<double>(s.ay + s.by);
  }
  const double mx = sx / sw, my = sy / sw;
  double cxx = 0, cxy = 0, cyy = 0;
  for (int i = line.head; i != kNoLine; i = w.seg_next[i]) {
    const JoinSegment& s = w.segments[i];
    const double wt = w.length[i];
    const float px[3] = {s.ax, s.bx, 0.5f * (s.ax + s.bx)};
    const float py[3] = {s.ay, s.by, 0.5f * (s.ay + s.by)};
    for (int k = 0; k < 3; ++k) {
      const double x = px[k] - mx, y = py[k] - my;
      cxx += wt * x * x;
      cxy += wt * x * y;
      cyy += wt * y * y;
    }
  }
  const double angle = 0.5 * atan2(2 * cxy, cxx - cyy);
  line.px = static_cast<float>(mx);
  line.py = static_cast<float>(my);
  line.dx = static_cast<float>(cos(angle));
  line.dy = static_cast<float>(sin(angle));
  float t0 = 1e9f, t1 = -1e9f;
  for (int i = line.head; i != kNoLine; i = w.seg_next[i]) {
    const JoinSegment& s = w.segments[i];
    const float ex[2] = {s.ax, s.bx}, ey[2] = {s.ay, s.by};
    for (int k = 0; k < 2; ++k) {
      const float t = (ex[k] - line.px) * line.dx + (ey[k] - line.py) * line.dy;
      t0 = t < t0 ? t : t0;
      t1 = t1 < t ? t : t1;
    }
  }
  line.t0 = t0;
  line.t1 = t1;
}

// The CPU's merge_collinear() on one region's lines, in its order: a later
// line whose ends lie on an earlier one joins it (refitted, or, once
// refined, only widened) and leaves the list. Refined: `merged` marks the
// lines that took another.
VG_HD inline void join_merge_region(const JoinWork& w, int region, bool refined) {
  const float tol = join_tolerance(w, region);
  for (int i = w.region_head[region]; i != kNoLine; i = w.lines[i].next) {
    JoinLine& a = w.lines[i];
    int prev = i;
    for (int j = a.next; j != kNoLine;) {
      JoinLine& b = w.lines[j];
      const float e0x = b.px + b.t0 * b.dx, e0y = b.py + b.t0 * b.dy;
      const float e1x = b.px + b.t1 * b.dx, e1y = b.py + b.t1 * b.dy;
      if (!join_collinear(w, a, e0x, e0y, e1x, e1y, tol)) {
        prev = j;
        j = b.next;
        continue;
      }
      w.seg_next[a.tail] = b.head;
      a.tail = b.tail;
      if (refined) {
        const float ex[2] = {e0x, e1x}, ey[2] = {e0y, e1y};
        for (int k = 0; k < 2; ++k) {
          const float t = (ex[k] - a.px) * a.dx + (ey[k] - a.py) * a.dy;
          a.t0 = t < a.t0 ? t : a.t0;
          a.t1 = a.t1 < t ? t : a.t1;
        }
        a.merged = 1;
      } else {
        join_fit_line(w, a);
      }
      b.alive = 0;
      const int after = b.next;
      w.lines[prev].next = after;
      j = after;
    }
  }
}

// Kernel 3, one thread a region: its segments, longest first, each onto the
// first of the region's lines it is collinear with (or a new line in its own
// slot), the line refitted; then the unrefined merge.
VG_HD inline void join_group_region(const JoinWork& w, int region) {
  const float tol = join_tolerance(w, region);
  int head = kNoLine, last = kNoLine;
  for (int r = 0; r < w.s.segments; ++r) {
    const int si = w.order[r];
    const JoinSegment& s = w.segments[si];
    if (s.region != region || w.length[si] <= 0.f) continue;
    int home = kNoLine;
    for (int l = head; l != kNoLine; l = w.lines[l].next)
      if (join_collinear(w, w.lines[l], s.ax, s.ay, s.bx, s.by, tol)) {
        home = l;
        break;
      }
    if (home == kNoLine) {
      home = si;
      JoinLine& fresh = w.lines[si];
      fresh = JoinLine{0.f, 0.f, 0.f, 0.f, 0.f, 0.f, region, kNoLine, kNoLine, 1, 0, kNoLine, r};
      if (last == kNoLine)
        head = si;
      else
        w.lines[last].next = si;
      last = si;
    }
    JoinLine& line = w.lines[home];
    w.seg_next[si] = kNoLine;
    if (line.tail == kNoLine)
      line.head = si;
    else
      w.seg_next[line.tail] = si;
    line.tail = si;
    join_fit_line(w, line);
  }
  w.region_head[region] = head;
  join_merge_region(w, region, false);
}

// Whether slot i holds a live line (begun by segment i, not merged away).
VG_HD inline bool join_live(const JoinWork& w, int i) { return w.lines[i].alive == 1; }

// Kernel 4, one thread a line slot: its edge search (vg::edge_search), in
// `pass` 0 for every live line, in pass 1 for those the refined merge grew.
VG_HD inline void join_edge_setup_at(const JoinWork& w, int i, int pass) {
  w.sample_count[i] = 0;
  if (!join_live(w, i)) return;
  const JoinLine& l = w.lines[i];
  if (pass == 1 && !l.merged) return;
  float search = 2.5f * w.regions[l.region].scale / 48.f;
  search = search < 1.5f ? 1.5f : search;
  search = 6.f < search ? 6.f : search;
  int half = static_cast<int>(ceilf(search / kEdgeStep));
  half = half < 2 ? 2 : half;
  w.edge[i] = EdgeLine{l.px, l.py, l.dx, l.dy, -l.dy, l.dx, half};
  const float length = l.t1 - l.t0;
  const float reach = 0.15f * length;
  const float margin = 4.f < reach ? 4.f : reach;
  float step = (length - 2.f * margin) / 64.f;
  step = step < 1.f ? 1.f : step;
  int n = 0;
  for (float t = l.t0 + margin; t <= l.t1 - margin; t += step) {
    if (n == kMaxLineSamples) {
      w.header->overflow = 1;  // any thread may say so: the same word
      break;
    }
    w.ts[i * kMaxLineSamples + n++] = t;
  }
  w.sample_count[i] = n;
}

// Kernel 5, one thread a sample slot (line slot * kMaxLineSamples + k).
VG_HD inline void join_edge_peak_at(const JoinWork& w, long k) {
  const int i = static_cast<int>(k / kMaxLineSamples), n = static_cast<int>(k % kMaxLineSamples);
  if (n >= w.sample_count[i]) return;
  w.peaks[k] = edge_peak_at(w.gray, w.stride, w.s.width, w.s.height, w.edge[i], w.ts[k]);
}

// vg::geometry's fit_tls: the total least squares line through n points.
VG_HD inline void join_fit_tls(const float* x, const float* y, int n, float& px, float& py, float& dx, float& dy) {
  tls_fit(
      [&](auto&& f) {
        for (int k = 0; k < n; ++k) f(x[k], y[k]);
      },
      1, px, py, dx, dy);
}

// Kernel 6, one thread a line slot: vg::refit_on_peaks on the line's peaks,
// in sample order (a line without samples this pass is left as it is).
VG_HD inline void join_refit_at(const JoinWork& w, int i) {
  const int count = w.sample_count[i];
  if (count == 0) return;
  float x[kMaxLineSamples], y[kMaxLineSamples], sign[kMaxLineSamples];
  int n = 0;
  for (int k = 0; k < count; ++k) {
    const EdgePeak& p = w.peaks[i * kMaxLineSamples + k];
    if (!p.found) continue;
    x[n] = p.x, y[n] = p.y, sign[n] = p.sign;
    ++n;
  }
  if (n < 4) return;
  float polarity = 0.f;
  for (int k = 0; k < n; ++k) polarity += sign[k];
  int kept = 0;
  for (int k = 0; k < n; ++k)
    if (sign[k] * polarity > 0.f) x[kept] = x[k], y[kept] = y[k], ++kept;
  // vg::fit_line_robust(kept, 1.0f, 4, ...)
  constexpr int kMinPoints = 4;
  constexpr float kOutlier = 1.f;
  if (kept < kMinPoints) return;
  float px, py, dx, dy;
  join_fit_tls(x, y, kept, px, py, dx, dy);
  const float nx = -dy, ny = dx, fx = px, fy = py;
  int inliers = 0;
  for (int k = 0; k < kept; ++k)
    if (!(fabsf((x[k] - fx) * nx + (y[k] - fy) * ny) > kOutlier)) x[inliers] = x[k], y[inliers] = y[k], ++inliers;
  if (inliers < kMinPoints) return;
  join_fit_tls(x, y, inliers, px, py, dx, dy);
  JoinLine& l = w.lines[i];
  if (dx * l.dx + dy * l.dy < 0.f) dx = -dx, dy = -dy;
  const float e0x = l.px + l.t0 * l.dx, e0y = l.py + l.t0 * l.dy;
  const float e1x = l.px + l.t1 * l.dx, e1y = l.py + l.t1 * l.dy;
  l.px = px, l.py = py, l.dx = dx, l.dy = dy;
  l.t0 = (e0x - px) * dx + (e0y - py) * dy;
  l.t1 = (e1x - px) * dx + (e1y - py) * dy;
}

// Kernel 7, one thread a line slot: a live line's index (how many live
// lines an earlier segment began), its copy in out_lines, and the count.
template <class Add>
VG_HD inline void join_index_at(const JoinWork& w, int i, Add add) {
  if (!join_live(w, i)) return;
  const int rank = w.lines[i].rank;
  int index = 0;
  for (int r = 0; r < rank; ++r) index += join_live(w, w.order[r]) ? 1 : 0;
  w.index[i] = index;
  w.out_lines[index] = w.lines[i];
  add(&w.header->lines, 1);
}

// Kernel 8, one thread a pair of line slots (ia * segments + ib): their
// intersection as the CPU's pairwise loop makes it, appended with the
// lines' indices (the host puts them in the CPU's order).
template <class Add>
VG_HD inline void join_crossing_at(const JoinWork& w, long pair, Add add) {
  const int ia = static_cast<int>(pair / w.s.segments), ib = static_cast<int>(pair % w.s.segments);
  if (ia == ib || !join_live(w, ia) || !join_live(w, ib)) return;
  const JoinLine& a = w.lines[ia];
  const JoinLine& b = w.lines[ib];
  if (a.region != b.region || !(w.index[ia] < w.index[ib])) return;
  const float sn = join_cross(a.dx, a.dy, b.dx, b.dy);
  if (fabsf(sn) < w.s.sin_min) return;
  const float ddx = b.px - a.px, ddy = b.py - a.py;
  const float ta = join_cross(ddx, ddy, b.dx, b.dy) / sn;
  const float tb = join_cross(ddx, ddy, a.dx, a.dy) / sn;
  const float ea = w.s.extension * (a.t1 - a.t0) + w.s.extension_px;
  const float eb = w.s.extension * (b.t1 - b.t0) + w.s.extension_px;
  const float x = a.px + ta * a.dx, y = a.py + ta * a.dy;
  const float fw = static_cast<float>(w.s.width), fh = static_cast<float>(w.s.height);
  const float wx = static_cast<float>(w.s.width) - 0.5f, hy = static_cast<float>(w.s.height) - 0.5f;
  const bool off_frame = x < -0.5f || y < -0.5f || x > wx || y > hy;
  auto reaches = [&](const JoinLine& l, float t, float e) {
    if (t >= l.t0 - e && t <= l.t1 + e) return true;
    if (!off_frame) return false;
    const float end = t < l.t0 ? l.t0 : l.t1;
    const float qx = l.px + end * l.dx, qy = l.py + end * l.dy;
    return qx < 2.f || qy < 2.f || qx > fw - 3.f || qy > fh - 3.f;
  };
  if (!reaches(a, ta, ea) || !reaches(b, tb, eb)) return;
  const JoinRegion& r = w.regions[a.region];
  if (r.ellipse) {
    const float qx = x - r.cx, qy = y - r.cy;
    const float u = (qx * r.cos_t + qy * r.sin_t) / (0.5f * r.width);
    const float v = (-qx * r.sin_t + qy * r.cos_t) / (0.5f * r.height);
    if (u * u + v * v > 1.f) return;
  } else if (off_frame) {
    return;
  }
  const int slot = add(&w.header->crossings, 1);
  if (slot < kMaxJoinCrossings) w.crossings[slot] = JoinCrossing{x, y, fabsf(sn), w.index[ia], w.index[ib], a.region};
}

}  // namespace vg::cuda_ops
