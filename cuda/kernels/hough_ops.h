// One thread's work for the frame search's Hough on the device, and the same
// on the CPU (vg::SegmentFinder with frame-hough=peaks): a deterministic
// Hough transform for segments, in three steps any thread order gives alike
// -- every edge pixel votes for every angle (rho 1 px, theta 1 degree, as the
// frame search's cv::HoughLinesP; its angle table and rounding); the cells
// with at least `threshold` votes that are the largest within 4 cells either
// way (ties to the first in scan order) are lines; each line is walked across the
// image one pixel at a time, an edge pixel within a pixel of it (across it)
// counting, and its runs of edge pixels with gaps of at most `max_gap` pixels
// that are at least `min_length` long are its segments. Unlike the
// probabilistic transform, which takes the pixels in a random order and
// removes each segment's pixels from the votes (sequential by nature), a
// segment's pixels may give a second, nearby line: the joiner merges those.
#pragma once

#include <cmath>
#include <cstdint>

#include "patch_ops.h"  // round_to_int, VG_HD

namespace vg::cuda_ops {

constexpr int kHoughAngles = 180;  // theta 1 degree
constexpr int kMaxHoughSegments = 4096;

struct HoughGrid {
  int width, height;  // the edge image's
  int numrho;         // cvRound(((width + height) * 2 + 1) / rho), rho 1
  int threshold, min_length, max_gap;
};

inline HoughGrid hough_grid(int width, int height, int threshold, double min_length, double max_gap) {
  return {width, height, static_cast<int>(std::lrint((width + height) * 2 + 1)), threshold,
          static_cast<int>(std::lrint(min_length)), static_cast<int>(std::lrint(max_gap))};
}

// cv::HoughLinesP's table: (float)(cos(n theta) / rho), (float)(sin(n theta) / rho). Host only.
inline void make_hough_table(float* table) {
  const double theta = 3.14159265358979323846 / 180.0;
  for (int n = 0; n < kHoughAngles; ++n) {
    table[2 * n] = static_cast<float>(std::cos(static_cast<double>(n) * theta));
    table[2 * n + 1] = static_cast<float>(std::sin(static_cast<double>(n) * theta));
  }
}

// The accumulator's cell for pixel (x, y) at angle n.
VG_HD inline int hough_rho(const float* table, const HoughGrid& g, int x, int y, int n) {
  return round_to_int(static_cast<double>(static_cast<float>(x) * table[2 * n] + static_cast<float>(y) * table[2 * n + 1])) +
         (g.numrho - 1) / 2;
}

constexpr int kHoughPeakReach = 4;  // vg::kHoughPeakReach

// Whether cell (n, r) is a line: enough votes, the largest within
// kHoughPeakReach cells either way (angles wrap round; on a tie the first in
// scan order wins).
VG_HD inline bool hough_peak_at(const int* acc, const HoughGrid& g, int n, int r) {
  const int v = acc[n * g.numrho + r];
  if (v < g.threshold) return false;
  for (int dn = -kHoughPeakReach; dn <= kHoughPeakReach; ++dn)
    for (int dr = -kHoughPeakReach; dr <= kHoughPeakReach; ++dr) {
      if (!dn && !dr) continue;
      // Past either end of the angles the line is the other end's, rho negated.
      int nn = n + dn, rr = r + dr;
      if (nn < 0 || nn >= kHoughAngles) nn = (nn + kHoughAngles) % kHoughAngles, rr = g.numrho - 1 - rr;
      if (rr < 0 || rr >= g.numrho) continue;
      const int o = acc[nn * g.numrho + rr];
      const bool before = nn * g.numrho + rr < n * g.numrho + r;
      if (o > v || (o == v && before)) return false;
    }
  return true;
}

struct HoughSegment {
  int x0, y0, x1, y1;
};

// The claim of line (n, r) with `votes` on the pixels it walks through: the
// strongest line, ties to the first cell in scan order (votes * cells + the
// cells after this one, in 64 bits; 0: no line).
VG_HD inline unsigned long long hough_key(const HoughGrid& g, int n, int r, int votes) {
  const unsigned long long cells = static_cast<unsigned long long>(kHoughAngles) * static_cast<unsigned long long>(g.numrho);
  return static_cast<unsigned long long>(votes) * cells + (cells - 1 - (static_cast<unsigned long long>(n) * g.numrho + r));
}

// Line (n, r)'s walk across the image: x cos + y sin = rho along (-sin,
// cos), a pixel at a time; at each step `visit(x, y, pixel)` for each edge
// pixel within a pixel across the line, then `visit(x, y, -1)`. False from
// `visit` stops it.
template <class Visit>
VG_HD inline void hough_visit(const uint8_t* edges, const float* table, const HoughGrid& g, int n, int r,
                              Visit visit) {
  const float c = table[2 * n], s = table[2 * n + 1];
  const float rho = static_cast<float>(r - (g.numrho - 1) / 2);
  const float px = rho * c, py = rho * s;
  const float dx = -s, dy = c;
  const int reach = g.width + g.height;
  const int ax = fabsf(c) > 0.3827f ? (c > 0.f ? 1 : -1) : 0, ay = fabsf(s) > 0.3827f ? (s > 0.f ? 1 : -1) : 0;
  for (int t = -reach; t <= reach; ++t) {
    const int x = round_to_int(static_cast<double>(px + static_cast<float>(t) * dx));
    const int y = round_to_int(static_cast<double>(py + static_cast<float>(t) * dy));
    for (int k = -1; k <= 1; ++k) {
      const int xx = x + k * ax, yy = y + k * ay;
      if (xx >= 0 && yy >= 0 && xx < g.width && yy < g.height && edges[static_cast<long>(yy) * g.width + xx] &&
          !visit(x, y, yy * g.width + xx))
        return;
    }
    if (!visit(x, y, -1)) return;
  }
}

// The line's claim on its pixels: owner[pixel] raised to its key (an
// atomic max on the device, a plain one on the host).
template <class Max>
VG_HD inline void hough_claim(const uint8_t* edges, const float* table, const HoughGrid& g, int n, int r,
                              unsigned long long key, unsigned long long* owner, Max max) {
  hough_visit(edges, table, g, n, r, [&](int, int, int pixel) {
    if (pixel >= 0) max(&owner[pixel], key);
    return true;
  });
}

// The line's segments: its runs of the pixels it owns, gaps of at most
// max_gap steps, at least min_length long, appended through `emit`
// (returns false when full).
template <class Emit>
VG_HD inline void hough_walk(const uint8_t* edges, const float* table, const HoughGrid& g, int n, int r,
                             unsigned long long key, const unsigned long long* owner, Emit emit) {
  int start_x = 0, start_y = 0, last_x = 0, last_y = 0, gap = 0;
  bool in_run = false, hit = false, full = false;
  auto close_run = [&]() {
    if (!in_run) return;
    in_run = false;
    const int lx = last_x - start_x, ly = last_y - start_y;
    if (lx * lx + ly * ly >= g.min_length * g.min_length && !emit(HoughSegment{start_x, start_y, last_x, last_y}))
      full = true;
  };
  hough_visit(edges, table, g, n, r, [&](int x, int y, int pixel) {
    if (pixel >= 0) {
      hit = hit || owner[pixel] == key;
      return true;
    }
    if (hit) {
      if (!in_run) in_run = true, start_x = x, start_y = y;
      last_x = x, last_y = y;
      gap = 0;
    } else if (in_run && ++gap > g.max_gap) {
      close_run();
    }
    hit = false;
    return !full;
  });
  close_run();
}

}  // namespace vg::cuda_ops
