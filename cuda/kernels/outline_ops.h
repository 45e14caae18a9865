// The straight sides of the ink outlines inside a ring's patch
// (vg::SegmentFinder's outline_edges), for the device and the host: the
// patch's own Otsu threshold (inverted), the disc, cv::findContours(
// RETR_LIST, CHAIN_APPROX_SIMPLE) as OpenCV 4.6 traces them (Suzuki's
// border following, the contours in the order it lists them), each
// outline's area (cv::contourArea), its polygon (cv::approxPolyDP, closed,
// 1.5 px) and the polygon's sides at least `min_length` long. One thread a
// patch: the tracing is sequential, and a patch's outlines are few.
// tests/cuda/test_outline_grid.cpp checks each step against OpenCV.
#pragma once

#include <cmath>
#include <cstdint>

#include "binarize_ops.h"  // otsu_threshold
#include "houghp_ops.h"    // HoughPSegment
#include "patch_ops.h"     // VG_HD

namespace vg::cuda_ops {

constexpr int kOutlineMaxContours = 128;
constexpr int kOutlineMaxPolygon = 16;  // outline_edges keeps polygons of 3..16 points

struct OutlinePoint {
  int x, y;
};

// cv::findContours(RETR_LIST, CHAIN_APPROX_SIMPLE) of the nonzero pixels of
// `mask` (w x h). `img` is the work image, (w + 2) x (h + 2) (the zero
// border OpenCV adds), made here. The points go to `points` (at most
// `max_points`) in tracing order; the c-th contour as OpenCV lists them (the
// last traced first) is points[ranges[2c], ranges[2c + 1]) (at most
// kOutlineMaxContours). Returns the number of contours, -1 when there were
// more points or contours than room.
VG_HD inline int trace_outlines(const uint8_t* mask, int w, int h, int8_t* img, OutlinePoint* points,
                                int max_points, int* ranges) {
  const int step = w + 2;
  for (int i = 0; i < step * (h + 2); ++i) img[i] = 0;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) img[(y + 1) * step + x + 1] = mask[y * w + x] ? 1 : 0;
  const int deltas[16] = {1, -step + 1, -step, -step - 1, -1, step - 1, step, step + 1,
                          1, -step + 1, -step, -step - 1, -1, step - 1, step, step + 1};
  const int code_dx[8] = {1, 1, 0, -1, -1, -1, 0, 1}, code_dy[8] = {0, -1, -1, -1, 0, 1, 1, 1};
  // Traced in scan order into a temporary order: [begin[c], end[c]) each.
  int begin[kOutlineMaxContours], end[kOutlineMaxContours];
  int contours = 0, used = 0;
  const int width = w + 1, height = h + 1;  // the scan leaves out the last column and row
  for (int y = 1; y < height; ++y) {
    int8_t* row = img + y * step;
    int prev = 0;
    for (int x = 1; x < width; ++x) {
      const int p = row[x];
      if (p == prev) continue;
      int is_hole = 0;
      if (!(prev == 0 && p == 1)) {
        if (p != 0 || prev < 1) {  // neither an outer border's start nor a hole's
          prev = p;
          continue;
        }
        is_hole = 1;
      }
      if (contours == kOutlineMaxContours) return -1;
      begin[contours] = used;
      // icvFetchContour with CHAIN_APPROX_SIMPLE (marks: 2, and -126 where
      // the border's right side is).
      int8_t* i0 = row + x - is_hole;
      int ptx = x - is_hole - 1, pty = y - 1;  // in the mask's coordinates
      int s = is_hole ? 0 : 4, s_end = s;
      int8_t* i1;
      do {
        s = (s - 1) & 7;
        i1 = i0 + deltas[s];
      } while (*i1 == 0 && s != s_end);
      if (s == s_end) {  // a single pixel
        *i0 = static_cast<int8_t>(2 | -128);
        if (used == max_points) return -1;
        points[used++] = {ptx, pty};
      } else {
        int8_t* i3 = i0;
        int8_t* i4 = i0;
        int prev_s = s ^ 4;
        for (;;) {
          s_end = s;
          s = s < 15 ? s : 15;
          while (s < 15) {
            i4 = i3 + deltas[++s];
            if (*i4 != 0) break;
          }
          s &= 7;
          if (static_cast<unsigned>(s - 1) < static_cast<unsigned>(s_end))
            *i3 = static_cast<int8_t>(2 | -128);
          else if (*i3 == 1)
            *i3 = 2;
          if (s != prev_s) {
            if (used == max_points) return -1;
            points[used++] = {ptx, pty};
            prev_s = s;
          }
          ptx += code_dx[s];
          pty += code_dy[s];
          if (i4 == i0 && i3 == i1) break;
          i3 = i4;
          s = (s + 4) & 7;
        }
      }
      end[contours++] = used;
      prev = row[x];  // the scan goes on past the start, the trace's marks read
    }
  }
  for (int c = 0; c < contours; ++c) {
    ranges[2 * c] = begin[contours - 1 - c];
    ranges[2 * c + 1] = end[contours - 1 - c];
  }
  return contours;
}

// cv::contourArea (not oriented).
VG_HD inline double outline_area(const OutlinePoint* p, int n) {
  if (n == 0) return 0.0;
  double a = 0.0;
  OutlinePoint prev = p[n - 1];
  for (int i = 0; i < n; ++i) {
    a += static_cast<double>(prev.x) * p[i].y - static_cast<double>(prev.y) * p[i].x;
    prev = p[i];
  }
  a *= 0.5;
  return a < 0 ? -a : a;
}

// cv::approxPolyDP(src, dst, eps, closed = true) on integer points: OpenCV's
// Ramer-Douglas-Peucker with its start (the approximate farthest pair, three
// rounds) and its last clean-up of nearly straight points. `stack` holds
// 2 * n ints. Returns the polygon's point count (at most n, in `dst`).
VG_HD inline int approx_polygon_closed(const OutlinePoint* src, int count, double eps, OutlinePoint* dst,
                                       int* stack) {
  if (count == 0) return 0;
  int top = 0, new_count = 0, pos = 0;
  int slice_start = 0, slice_end = 0, right_start = 0, right_end = 0;
  OutlinePoint start_pt{-1000000, -1000000}, end_pt{0, 0}, pt{0, 0};
  bool le_eps = false;
  eps *= eps;
  auto read = [&](OutlinePoint& q, int& at) {
    q = src[at];
    if (++at >= count) at = 0;
  };
  // 1. Approximately the two farthest points.
  right_start = 0;
  for (int i = 0; i < 3; ++i) {
    double max_dist = 0;
    pos = (pos + right_start) % count;
    read(start_pt, pos);
    for (int j = 1; j < count; ++j) {
      read(pt, pos);
      const double dx = pt.x - start_pt.x, dy = pt.y - start_pt.y;
      const double dist = dx * dx + dy * dy;
      if (dist > max_dist) {
        max_dist = dist;
        right_start = j;
      }
    }
    le_eps = max_dist <= eps;
  }
  // 2. The stack.
  if (!le_eps) {
    right_end = slice_start = pos % count;
    slice_end = right_start = (right_start + slice_start) % count;
    stack[top++] = right_start, stack[top++] = right_end;
    stack[top++] = slice_start, stack[top++] = slice_end;
  } else {
    dst[new_count++] = start_pt;
  }
  // 3. The recursion.
  while (top > 0) {
    slice_end = stack[--top];
    slice_start = stack[--top];
    end_pt = src[slice_end];
    pos = slice_start;
    read(start_pt, pos);
    if (pos != slice_end) {
      double max_dist = 0;
      const double dx = end_pt.x - start_pt.x, dy = end_pt.y - start_pt.y;
      while (pos != slice_end) {
        read(pt, pos);
        const double dist = fabs((pt.y - start_pt.y) * dx - (pt.x - start_pt.x) * dy);
        if (dist > max_dist) {
          max_dist = dist;
          right_start = (pos + count - 1) % count;
        }
      }
      le_eps = max_dist * max_dist <= eps * (dx * dx + dy * dy);
    } else {
      le_eps = true;
      start_pt = src[slice_start];
    }
    if (le_eps) {
      dst[new_count++] = start_pt;
    } else {
      right_end = slice_end;
      slice_end = right_start;
      stack[top++] = right_start, stack[top++] = right_end;
      stack[top++] = slice_start, stack[top++] = slice_end;
    }
  }
  // 4. Nearly straight points out.
  count = new_count;
  pos = count - 1;
  auto read_dst = [&](OutlinePoint& q, int& at) {
    q = dst[at];
    if (++at >= count) at = 0;
  };
  read_dst(start_pt, pos);
  int wpos = pos;
  read_dst(pt, pos);
  for (int i = 0; i < count && new_count > 2; ++i) {
    read_dst(end_pt, pos);
    const double dx = end_pt.x - start_pt.x, dy = end_pt.y - start_pt.y;
    const double dist = fabs((pt.x - start_pt.x) * dy - (pt.y - start_pt.y) * dx);
    const double inner = static_cast<double>(pt.x - start_pt.x) * (end_pt.x - pt.x) +
                         static_cast<double>(pt.y - start_pt.y) * (end_pt.y - pt.y);
    if (dist * dist <= 0.5 * eps * (dx * dx + dy * dy) && dx != 0 && dy != 0 && inner >= 0) {
      new_count--;
      dst[wpos] = start_pt = end_pt;
      if (++wpos >= count) wpos = 0;
      read_dst(pt, pos);
      i++;
      continue;
    }
    dst[wpos] = start_pt = pt;
    if (++wpos >= count) wpos = 0;
    pt = end_pt;
  }
  return new_count;
}

// outline_edges on one patch: the segments (as HoughPSegment) of the ink
// outlines' polygons, in the CPU's order, at most `capacity`. Work: `ink`
// side * side bytes, `img` (side + 2)^2, `points` max_points, `ranges`
// 2 * kOutlineMaxContours, `polygon` max_points, `stack` 2 * max_points.
// Returns the count, -1 when something had no room (the CPU then does it).
VG_HD inline int outline_segments(const uint8_t* blurred, const uint8_t* disc, int side, double min_length,
                                  uint8_t* ink, int8_t* img, OutlinePoint* points, int max_points, int* ranges,
                                  OutlinePoint* polygon, int* stack, HoughPSegment* out, int capacity) {
  const int n = side * side;
  unsigned int hist[256];
  for (int i = 0; i < 256; ++i) hist[i] = 0;
  for (int i = 0; i < n; ++i) ++hist[blurred[i]];
  const int t = otsu_threshold(hist, static_cast<double>(n));  // THRESH_BINARY_INV | THRESH_OTSU
  for (int i = 0; i < n; ++i) ink[i] = blurred[i] > t ? 0 : (disc[i] ? 255 : 0);
  const int contours = trace_outlines(ink, side, side, img, points, max_points, ranges);
  if (contours < 0) return -1;
  int found = 0;
  for (int c = 0; c < contours; ++c) {
    const OutlinePoint* outline = points + ranges[2 * c];
    const int count = ranges[2 * c + 1] - ranges[2 * c];
    if (outline_area(outline, count) < min_length * min_length * 0.2) continue;
    const int m = approx_polygon_closed(outline, count, 1.5, polygon, stack);
    if (m < 3 || m > kOutlineMaxPolygon) continue;
    for (int k = 0; k < m; ++k) {
      const OutlinePoint a = polygon[k], b = polygon[(k + 1) % m];
      const double dx = b.x - a.x, dy = b.y - a.y;
      if (sqrt(dx * dx + dy * dy) < min_length) continue;
      if (found == capacity) return -1;
      out[found++] = HoughPSegment{a.x, a.y, b.x, b.y};
    }
  }
  return found;
}

}  // namespace vg::cuda_ops
