// cv::HoughLinesP itself (OpenCV 4.6's HoughLinesProbabilistic), for the
// device and the host: the same segments in the same order, to the pixel.
// The transform is sequential by nature -- it takes the edge pixels in the
// order of cv::RNG((uint64)-1), votes each one's angles, walks the line of
// the strongest cell both ways and takes that line's pixels out of the
// votes before the next -- so one image is one group of lanes (a warp on
// the device, one thread on the host): each pixel's angles are shared out
// among the lanes, which then agree on the strongest (the first on a tie, as
// the CPU's scan), and every lane walks the line alike. The ring patches'
// Hough (SegmentFinder::segments_from_patches) on the device is this, one
// warp a patch (patch_kernels.cu); tests/cuda/test_houghp_grid.cpp checks it
// against cv::HoughLinesP with one lane and with several (threads on the
// host, a barrier between the steps).
#pragma once

#include <cmath>
#include <cstdint>

#include "patch_ops.h"  // round_to_int, VG_HD

namespace vg::cuda_ops {

// cv::RNG: a multiply-with-carry generator.
struct CvRng {
  uint64_t state;
  VG_HD unsigned next() {
    state = static_cast<uint64_t>(static_cast<unsigned>(state)) * 4164903690U + static_cast<unsigned>(state >> 32);
    return static_cast<unsigned>(state);
  }
  VG_HD int uniform(int a, int b) {  // [a, b)
    return a == b ? a : static_cast<int>(next() % static_cast<unsigned>(b - a) + static_cast<unsigned>(a));
  }
};

struct HoughPGrid {
  int width, height;
  int numangle, numrho;
  int threshold, line_length, line_gap;  // cv::HoughLinesP's, rounded as it rounds them
  // The accumulator's rows: only the rhos an image's pixels reach, from
  // acc_base (cv::HoughLinesP's own rows are numrho, about twice as many).
  // At angles in [0, pi) a pixel's rho lies in [-(width - 1), diagonal + 1]:
  // acc_base is a row below the lowest, acc_rows a row past the highest.
  int acc_base, acc_rows;
};

// The accumulator's cells (numangle x acc_rows).
VG_HD inline long houghp_cells(const HoughPGrid& g) { return static_cast<long>(g.numangle) * g.acc_rows; }

// Whether signed 16-bit votes hold every cell: a cell's count lies within
// +-(the pixels whose rho at its angle is its rho: a strip one pixel wide
// across the image, fewer than 2.5 x its longer side), for a line takes
// its pixels' votes out whether they had voted yet or not.
inline bool houghp_fits_int16(const HoughPGrid& g) {
  return 3L * (g.width > g.height ? g.width : g.height) <= 32767;
}

// As cv::HoughLinesP(edges, lines, 1, theta, threshold, min_length, max_gap)
// sizes its accumulator (rho 1 px; theta taken as a float, as it does).
inline HoughPGrid houghp_grid(int width, int height, double theta, int threshold, double min_length,
                              double max_gap) {
  const float t = static_cast<float>(theta);
  const int numrho = static_cast<int>(std::lrint(static_cast<float>((width + height) * 2 + 1)));
  const int diagonal = static_cast<int>(std::floor(std::hypot(static_cast<double>(width - 1), static_cast<double>(height - 1))));
  return {width,
          height,
          static_cast<int>(std::lrint(3.14159265358979323846 / t)),
          numrho,
          threshold,
          static_cast<int>(std::lrint(min_length)),
          static_cast<int>(std::lrint(max_gap)),
          (numrho - 1) / 2 - width,
          width + diagonal + 3};
}

// Its table, 2 * numangle floats: (float)(cos(n theta) / rho), (float)(sin(n theta) / rho). Host only.
inline void make_houghp_table(double theta, int numangle, float* table) {
  const float t = static_cast<float>(theta);
  for (int n = 0; n < numangle; ++n) {
    table[2 * n] = static_cast<float>(std::cos(static_cast<double>(n) * t));
    table[2 * n + 1] = static_cast<float>(std::sin(static_cast<double>(n) * t));
  }
}

VG_HD inline int round_float_to_int(float v) {  // cvRound(float)
#ifdef __CUDA_ARCH__
  return __float2int_rn(v);
#else
  return static_cast<int>(std::lrintf(v));
#endif
}

VG_HD inline int houghp_rho(const float* table, const HoughPGrid& g, int x, int y, int n) {
  return round_float_to_int(static_cast<float>(x) * table[2 * n] + static_cast<float>(y) * table[2 * n + 1]) +
         (g.numrho - 1) / 2;
}

// A pixel's vote's cell at angle n in the accumulator's acc_rows.
VG_HD inline long houghp_cell(const float* table, const HoughPGrid& g, int x, int y, int n) {
  return static_cast<long>(n) * g.acc_rows + (houghp_rho(table, g, x, y, n) - g.acc_base);
}

struct HoughPSegment {
  int x0, y0, x1, y1;
};

// One lane, nothing to agree on: the host's serial run.
struct OneLane {
  VG_HD int lane() const { return 0; }
  VG_HD int lanes() const { return 1; }
  VG_HD void sync() const {}
  VG_HD void strongest(int&, int&) const {}
};

// The line of angle `max_n` through pixel (j, i), as cv::HoughLinesP takes
// it: walked both ways along the mask to its ends (`end_x`, `end_y`), gaps
// up to line_gap; then walked again, its pixels taken out of the mask and,
// when it is long enough (returned true), out of the votes. Every lane
// calls it alike (Lanes as houghp_lines').
template <class Lanes, class Votes>
VG_HD inline bool houghp_take_line(const HoughPGrid& g, const float* table, uint8_t* mask, Votes* acc, int j, int i,
                                   int max_n, const Lanes& lanes, int end_x[2], int end_y[2]) {
  constexpr int shift = 16;
  const int lane = lanes.lane(), step = lanes.lanes();
  const float a = -table[max_n * 2 + 1], b = table[max_n * 2];
  int x0 = j, y0 = i, dx0, dy0;
  const bool xflag = fabsf(a) > fabsf(b);
  if (xflag) {
    dx0 = a > 0.f ? 1 : -1;
    dy0 = round_float_to_int(b * static_cast<float>(1 << shift) / fabsf(a));
    y0 = (y0 << shift) + (1 << (shift - 1));
  } else {
    dy0 = b > 0.f ? 1 : -1;
    dx0 = round_float_to_int(a * static_cast<float>(1 << shift) / fabsf(b));
    x0 = (x0 << shift) + (1 << (shift - 1));
  }
  end_x[0] = end_x[1] = j;
  end_y[0] = end_y[1] = i;
  for (int k = 0; k < 2; k++) {
    int gap = 0, x = x0, y = y0, dx = k ? -dx0 : dx0, dy = k ? -dy0 : dy0;
    for (;; x += dx, y += dy) {
      const int j1 = xflag ? x : x >> shift, i1 = xflag ? y >> shift : y;
      if (j1 < 0 || j1 >= g.width || i1 < 0 || i1 >= g.height) break;
      if (mask[i1 * g.width + j1]) {
        gap = 0;
        end_y[k] = i1;
        end_x[k] = j1;
      } else if (++gap > g.line_gap) {
        break;
      }
    }
  }
  const int ax = end_x[1] - end_x[0], ay = end_y[1] - end_y[0];
  const bool good_line = (ax < 0 ? -ax : ax) >= g.line_length || (ay < 0 ? -ay : ay) >= g.line_length;
  for (int k = 0; k < 2; k++) {
    int x = x0, y = y0, dx = k ? -dx0 : dx0, dy = k ? -dy0 : dy0;
    for (;; x += dx, y += dy) {
      const int j1 = xflag ? x : x >> shift, i1 = xflag ? y >> shift : y;
      uint8_t* m = mask + i1 * g.width + j1;
      const bool on = *m != 0;
      lanes.sync();  // every lane has read it
      if (on) {
        if (good_line)
          for (int n = lane; n < g.numangle; n += step) --acc[houghp_cell(table, g, j1, i1, n)];
        if (lane == 0) *m = 0;
      }
      lanes.sync();
      if (i1 == end_y[k] && j1 == end_x[k]) break;
    }
  }
  return good_line;
}

// The transform on one image: `mask` (width*height, 1 where an edge pixel
// is, cleared as the lines take them), `points` (the edge pixels as y *
// width + x in scan order, `count` of them; reordered), `acc`
// (houghp_cells(g) votes, zeroed; int16_t will do where
// houghp_fits_int16(g)). Lines go to `out` (at most `capacity`); the return
// is how many there are, capacity + 1 when there were more (stopped there).
// Every lane calls it alike; Lanes gives lane(), lanes(), sync() (every lane's
// memory writes seen by all) and strongest(votes, n) (every lane's the
// largest votes, the smallest n among equals).
template <class Lanes, class Votes>
VG_HD inline int houghp_lines(const HoughPGrid& g, const float* table, uint8_t* mask, int* points, int count,
                              Votes* acc, HoughPSegment* out, int capacity, const Lanes& lanes) {
  CvRng rng{~0ull};
  const int lane = lanes.lane(), step = lanes.lanes();
  int found = 0;
  for (; count > 0; count--) {
    const int idx = rng.uniform(0, count);
    const int point = points[idx];
    lanes.sync();  // every lane has read it
    if (lane == 0) points[idx] = points[count - 1];
    lanes.sync();
    if (!mask[point]) continue;
    const int i = point / g.width, j = point % g.width;
    int max_val = g.threshold - 1, max_n = 0;
    for (int n = lane; n < g.numangle; n += step) {
      const int val = ++acc[houghp_cell(table, g, j, i, n)];
      if (max_val < val) {
        max_val = val;
        max_n = n;
      }
    }
    lanes.strongest(max_val, max_n);
    if (max_val < g.threshold) continue;
    int end_x[2], end_y[2];
    const bool good_line = houghp_take_line(g, table, mask, acc, j, i, max_n, lanes, end_x, end_y);
    if (good_line) {
      if (found == capacity) return capacity + 1;
      if (lane == 0) out[found] = HoughPSegment{end_x[0], end_y[0], end_x[1], end_y[1]};
      ++found;
    }
  }
  return found;
}

// ---- The same transform by a block of threads, points a batch at a time ----
//
// What makes cv::HoughLinesP sequential is only that a pixel's votes land on
// the votes of the pixels before it, and that a line, once found, takes its
// pixels out of the mask and the votes. Between two lines nothing changes
// but the votes, so a batch of the next kHoughBatch pixels (in the RNG's
// order, those still in the mask) is voted at once: each vote's count is
// the cell's count before the batch, plus one, plus the batch's earlier
// pixels' votes in the same cell -- exactly what the CPU's increment would
// give it. The first pixel of the batch whose strongest count reaches the
// threshold is where the CPU finds its next line: the votes up to it stand,
// the later pixels' do not (they come again in the next batch), and the
// line is taken as houghp_lines takes it. Nothing else differs, so the
// lines are cv::HoughLinesP's, in its order (tests/cuda/test_houghp_grid.cpp).
constexpr int kHoughBatch = 32;

// The pixels in the order cv::HoughLinesP takes them (its RNG picks one of
// the remaining, which the last then replaces): `order[t]` the t-th; `points`
// is reordered. One thread.
VG_HD inline void houghp_order(int* points, int count, int* order) {
  CvRng rng{~0ull};
  for (int t = 0; count > 0; count--, t++) {
    const int idx = rng.uniform(0, count);
    order[t] = points[idx];
    points[idx] = points[count - 1];
  }
}

// The transform on `order` (houghp_order's, `count` pixels) with the block's
// threads: `cells` and `votes` are kHoughBatch * numangle ints of scratch.
// Block gives what Lanes gives (lane() a thread, lanes() the block's,
// sync() a barrier, strongest()), least(v): every thread's smallest v, and
// the line's walkers: walks() (whether this thread is one), walker() (their
// Lanes) and publish(good, ends) (every thread gets the walkers' answer,
// their writes seen). Lines and the return as houghp_lines'.
template <class Block, class Votes>
VG_HD inline int houghp_lines_batched(const HoughPGrid& g, const float* table, uint8_t* mask, const int* order,
                                      int count, Votes* acc, int* cells, int* votes, HoughPSegment* out, int capacity,
                                      const Block& block) {
  const int t = block.lane(), threads = block.lanes(), na = g.numangle;
  int found = 0, next = 0;
  while (next < count) {
    // The batch (every thread alike): the next pixels still in the mask.
    int member[kHoughBatch];
    int m = 0, scan = next;
    for (; scan < count && m < kHoughBatch; ++scan)
      if (mask[order[scan]]) member[m++] = scan;
    if (m == 0) break;
    const int pairs = m * na;
    for (int q = t; q < pairs; q += threads) {
      const int k = q / na, n = q % na, p = order[member[k]];
      cells[q] = static_cast<int>(houghp_cell(table, g, p % g.width, p / g.width, n));
    }
    block.sync();
    // Each vote's count, as the CPU's increment leaves it; the first pixel
    // that reaches the threshold.
    int first = m;
    for (int q = t; q < pairs; q += threads) {
      const int k = q / na, n = q % na, c = cells[q];
      int before = 0;
      for (int j = 0; j < k; ++j) before += cells[j * na + n] == c;
      const int v = static_cast<int>(acc[c]) + 1 + before;
      votes[q] = v;
      if (v >= g.threshold && k < first) first = k;
    }
    first = block.least(first);  // (a barrier: every count read and written)
    // The votes up to it stand: each cell written once, by its last vote.
    const int last = first < m ? first : m - 1;
    for (int q = t; q < (last + 1) * na; q += threads) {
      const int k = q / na, n = q % na, c = cells[q];
      bool later = false;
      for (int j = k + 1; j <= last && !later; ++j) later = cells[j * na + n] == c;
      if (!later) acc[c] = static_cast<Votes>(votes[q]);
    }
    block.sync();
    if (first == m) {
      next = scan;
      continue;
    }
    int max_val = g.threshold - 1, max_n = 0;
    for (int n = t; n < na; n += threads) {
      const int v = votes[first * na + n];
      if (max_val < v) {
        max_val = v;
        max_n = n;
      }
    }
    block.strongest(max_val, max_n);
    const int p = order[member[first]];
    // The line walked by the block's walkers (a warp on the device: a
    // pixel at a time, its votes taken out a lane an angle), then told to all.
    int end_x[2] = {0, 0}, end_y[2] = {0, 0};
    bool good_line = false;
    if (block.walks())
      good_line = houghp_take_line(g, table, mask, acc, p % g.width, p / g.width, max_n, block.walker(), end_x, end_y);
    block.publish(good_line, end_x, end_y);
    if (good_line) {
      if (found == capacity) return capacity + 1;
      if (t == 0) out[found] = HoughPSegment{end_x[0], end_y[0], end_x[1], end_y[1]};
      ++found;
    }
    next = member[first] + 1;
  }
  return found;
}

}  // namespace vg::cuda_ops
