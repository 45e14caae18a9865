// One thread's work for the pattern matcher's line rules on the device
// (match_kernels.cu, run by cuda_match.h), for the device and the host: a
// region's cross and triangles from its joined lines and their
// intersections -- vg::PatternMatcher's RegionMatcher (pattern_matcher.cpp)
// operation for operation, one thread a region (a ring, or the whole frame
// for close range), so that on the host these functions give its
// detections to the bit (tests/cuda/test_match_grid.cpp). The far rings'
// figure comparisons (figure_ops.h), the fusion with the ring's centre and
// the choice among regions stay with the caller, as in PatternMatcher::run.
#pragma once

#include <cmath>
#include <cstdint>

#include "figure_ops.h"  // figure_bilinear (vg::bilinear), VG_HD

namespace vg::cuda_ops {

constexpr int kMatchLines = 40;  // a region's longest lines kept (RegionMatcher's kMaxLines)
constexpr int kMaxBars = kMatchLines + kMatchLines * (kMatchLines - 1) / 2;
constexpr int kMaxTriangles = kMatchLines * (kMatchLines - 1) * (kMatchLines - 2) / 6;
constexpr int kMaxLegTriangles = kMatchLines * (kMatchLines - 1) / 2;
constexpr int kMaxSamples = 32;   // a candidate's ink and paper samples
constexpr int kMaxCorners = 4;
constexpr float kCutMargin = 8.f;         // pattern_matcher.cpp's
constexpr float kCloseRingRadius = 100.f;  // pattern_matcher.cpp's

// A joined line and an intersection, as the matcher reads them.
struct MatchLine {
  float px, py, dx, dy, t0, t1;
  int region;  // an ellipse's index, or -1 (the frame)
};
struct MatchCrossing {
  float x, y;
  int a, b;    // line indices
  int region;
};

// A region's normalised plane (pattern_matcher.cpp's Normalizer).
struct MatchRegion {
  float cx, cy, c, s, a, b;
  int region;  // its ellipse's index, or -1: the frame
};

struct MatchSettings {
  int cross, triangles;
  float center_tolerance, min_score, frame_min_size, min_contrast;
  int width, height;
  int lines, crossings, regions;
  // The CPU's constants, as it computes them (std::sin of float degrees).
  float sin8, sin40, sin18, sin42, deg;
};

// A region's answer: at most one cross and one triangles detection, in that order.
struct MatchFound {
  int pattern;          // 0 cross, 1 triangles
  float x, y, score;
  int has_heading;
  float heading_deg;
  int ix[3 + 1];        // the intersections it was matched from
  int ix_count;
};
struct MatchAnswer {
  int count;
  MatchFound found[2];
};

struct NormLine {
  int index;
  float px, py, dx, dy, t0, t1;
};
struct MatchBar {
  int l1, l2;
  float dx, dy, width, extent;
};
struct MatchTriangle {
  float ax, ay, b1x, b1y, b2x, b2y;
  int ix_apex, ix_b1, ix_b2;
  float leg, base;
  int cut;
};

// One region's working memory (device global memory; host arrays in tests).
struct MatchScratch {
  NormLine lines[kMatchLines];
  int count;
  int cut;          // a ring the frame's edge cuts
  float tolerance;  // center_tolerance, and the perspective's shift on a close ring
  int pair[kMatchLines][kMatchLines];
  MatchBar bars[kMaxBars];
  MatchTriangle tris[kMaxTriangles];
  MatchTriangle legs[kMaxLegTriangles];
  float counted_x[kMaxTriangles + kMaxLegTriangles], counted_y[kMaxTriangles + kMaxLegTriangles];
};

struct MatchWork {
  const MatchLine* lines;
  const MatchCrossing* crossings;
  const MatchRegion* regions;
  MatchSettings s;
  const uint8_t* gray;
  int stride;
  MatchScratch* scratch;  // [regions]
  MatchAnswer* answers;   // [regions]
  // The lines' and intersections' counts on the device (handoff_ops.h: the
  // joiner's, which the host has not seen), or nullptr: s.lines, s.crossings.
  const int* counts = nullptr;
};

// The work as a region's thread sees it: the counts read where they lie.
VG_HD inline MatchWork counted(MatchWork w) {
  if (w.counts) {
    w.s.lines = w.counts[0];
    w.s.crossings = w.counts[1];
  }
  return w;
}

struct P2 {
  float x, y;
};
VG_HD inline P2 p2(float x, float y) { return P2{x, y}; }
VG_HD inline P2 operator+(P2 a, P2 b) { return {a.x + b.x, a.y + b.y}; }
VG_HD inline P2 operator-(P2 a, P2 b) { return {a.x - b.x, a.y - b.y}; }
VG_HD inline P2 operator-(P2 a) { return {-a.x, -a.y}; }
VG_HD inline P2 operator*(float k, P2 a) { return {a.x * k, a.y * k}; }  // cv::Point2f's float * point
VG_HD inline P2 operator/(P2 a, float k) { return {a.x / k, a.y / k}; }
VG_HD inline float dot(P2 a, P2 b) { return a.x * b.x + a.y * b.y; }
VG_HD inline float cross2(P2 a, P2 b) { return a.x * b.y - a.y * b.x; }
VG_HD inline float norm2(P2 v) {  // cv::norm, in doubles, as a float
  return static_cast<float>(sqrt(static_cast<double>(v.x) * v.x + static_cast<double>(v.y) * v.y));
}
VG_HD inline P2 unit(P2 v) {
  const float n = norm2(v);
  return n > 0 ? v / n : v;
}
VG_HD inline float fmin2(float a, float b) { return b < a ? b : a; }  // std::min
VG_HD inline float fmax2(float a, float b) { return a < b ? b : a; }  // std::max

VG_HD inline P2 to_norm(const MatchRegion& r, P2 p) {
  const P2 q = p - p2(r.cx, r.cy);
  return {(q.x * r.c + q.y * r.s) / r.a, (-q.x * r.s + q.y * r.c) / r.b};
}
VG_HD inline P2 to_image(const MatchRegion& r, P2 q) {
  const float x = q.x * r.a, y = q.y * r.b;
  return p2(r.cx, r.cy) + p2(x * r.c - y * r.s, x * r.s + y * r.c);
}
VG_HD inline float param(const NormLine& l, P2 q) { return dot(q - p2(l.px, l.py), p2(l.dx, l.dy)); }

// A line in the region's plane: its ends, and its length there (0: no line,
// shorter than 1e-6 or not a number).
VG_HD inline float norm_line(const MatchRegion& R, const MatchLine& l, P2& a, P2& b) {
  a = to_norm(R, p2(l.px + l.t0 * l.dx, l.py + l.t0 * l.dy));
  b = to_norm(R, p2(l.px + l.t1 * l.dx, l.py + l.t1 * l.dy));
  const float len = norm2(b - a);
  return len > 1e-6f ? len : 0.f;
}

// RegionMatcher's constructor: the region's lines in its plane (the longest
// kMatchLines, ties in input order), which of them each intersection joins.
VG_HD inline void match_setup(const MatchWork& w, int r) {
  const MatchRegion& R = w.regions[r];
  MatchScratch& m = w.scratch[r];
  const int region = R.region;
  m.cut = 0;
  m.tolerance = w.s.center_tolerance;
  if (region >= 0) {
    const float reach = fmax2(R.a, R.b);
    m.cut = R.cx - reach < 0.f || R.cy - reach < 0.f || R.cx + reach > static_cast<float>(w.s.width - 1) ||
            R.cy + reach > static_cast<float>(w.s.height - 1);
    const float minor = fmin2(R.a, R.b), major = fmax2(R.a, R.b);
    const float cos_tilt = major > 0.f ? minor / major : 1.f;
    const float sin_tilt = sqrtf(fmax2(0.f, 1.f - cos_tilt * cos_tilt));
    m.tolerance += 0.5f * (R.a + R.b) * sin_tilt * cos_tilt / static_cast<float>(w.s.width);
  }
  // The region's lines, in order; then the longest kMatchLines (a stable
  // choice: the CPU sorts them with std::stable_sort).
  P2 a, b;
  int n = 0;
  for (int i = 0; i < w.s.lines; ++i) n += w.lines[i].region == region && norm_line(R, w.lines[i], a, b) > 0.f;
  // Each kept line's place: longer ones first, ties in order.
  m.count = 0;
  int k = 0;
  for (int i = 0; i < w.s.lines; ++i) {
    if (w.lines[i].region != region) continue;
    const float len = norm_line(R, w.lines[i], a, b);
    if (len == 0.f) continue;
    const P2 d = (b - a) / len;
    int place = k++;
    if (n > kMatchLines) {
      place = 0;
      int j = 0;
      for (int q = 0; q < w.s.lines; ++q) {
        P2 oa, ob;
        const float olen = w.lines[q].region == region ? norm_line(R, w.lines[q], oa, ob) : 0.f;
        if (olen == 0.f) continue;
        place += (olen > len || (olen == len && j < k - 1)) ? 1 : 0;
        ++j;
      }
    }
    if (place >= kMatchLines) continue;
    m.lines[place] = NormLine{i, a.x, a.y, d.x, d.y, 0.f, len};
    ++m.count;
  }
  for (int i = 0; i < kMatchLines; ++i)
    for (int j = 0; j < kMatchLines; ++j) m.pair[i][j] = -1;
  // pair_: the last intersection of a region for a pair of lines wins, as
  // the CPU's map assignment does.
  for (int x = 0; x < w.s.crossings; ++x) {
    const MatchCrossing& c = w.crossings[x];
    if (c.region != region) continue;
    int la = -1, lb = -1;
    for (int i = 0; i < m.count; ++i) {
      if (m.lines[i].index == c.a) la = i;
      if (m.lines[i].index == c.b) lb = i;
    }
    if (la >= 0 && lb >= 0) m.pair[la][lb] = m.pair[lb][la] = x;
  }
}

VG_HD inline int match_pair(const MatchScratch& m, int la, int lb) { return m.pair[la][lb]; }
VG_HD inline P2 crossing_point(const MatchWork& w, int ix) { return p2(w.crossings[ix].x, w.crossings[ix].y); }

struct Sample {
  P2 p;
  bool ink;
};

// RegionMatcher::verify.
VG_HD inline float match_verify(const MatchWork& w, int r, const Sample* samples, int count, bool partial) {
  const MatchRegion& R = w.regions[r];
  float grey[kMaxSamples];
  float ink = 0, paper = 0;
  int n_ink = 0, n_paper = 0;
  for (int i = 0; i < count; ++i) {
    const P2 q = to_image(R, samples[i].p);
    grey[i] = figure_bilinear(w.gray, w.stride, w.s.width, w.s.height, q.x, q.y);
    if (grey[i] < 0.f) continue;
    (samples[i].ink ? ink : paper) += grey[i];
    ++(samples[i].ink ? n_ink : n_paper);
  }
  if (n_ink == 0 || n_paper == 0) return 0.f;
  if (partial && (n_ink < 3 || n_paper < 3)) return 0.f;
  ink /= static_cast<float>(n_ink);
  paper /= static_cast<float>(n_paper);
  const float needed = R.region >= 0 ? w.s.min_contrast : 2.f * w.s.min_contrast;
  if (paper - ink < needed) return 0.f;
  const float mid = 0.5f * (ink + paper);
  int ok = 0, seen = 0;
  for (int i = 0; i < count; ++i) {
    if (grey[i] < 0.f) continue;
    ++seen;
    ok += (grey[i] < mid) == samples[i].ink;
  }
  if (static_cast<float>(seen) < (partial ? 0.25f : 0.75f) * static_cast<float>(count)) return 0.f;
  return static_cast<float>(ok) / static_cast<float>(seen);
}

// RegionMatcher::bars.
VG_HD inline int match_bars(const MatchWork& w, int r) {
  MatchScratch& m = w.scratch[r];
  const bool in_ellipse = w.regions[r].region >= 0;
  int out = 0;
  for (int i = 0; i < m.count; ++i) {
    const NormLine& a = m.lines[i];
    const P2 ad = p2(a.dx, a.dy);
    const float alen = a.t1 - a.t0;
    if (in_ellipse && alen >= 0.8f) m.bars[out++] = MatchBar{i, -1, a.dx, a.dy, 0.f, alen};
    for (int j = i + 1; j < m.count; ++j) {
      const NormLine& b = m.lines[j];
      const P2 bd = p2(b.dx, b.dy), bp = p2(b.px, b.py);
      const float blen = b.t1 - b.t0;
      if (fabsf(cross2(ad, bd)) > w.s.sin8) continue;
      const float width = fabsf(cross2(ad, bp - p2(a.px, a.py)));
      const float b0 = param(a, bp + b.t0 * bd), b1 = param(a, bp + b.t1 * bd);
      const float overlap = fmin2(a.t1, fmax2(b0, b1)) - fmax2(a.t0, fmin2(b0, b1));
      const float extent = fmax2(alen, blen);
      if (overlap < 0.5f * fmin2(alen, blen)) continue;
      if (width < 0.08f * extent || width > 0.6f * extent) continue;
      if (in_ellipse && (width < 0.06f || width > 0.75f)) continue;
      m.bars[out++] = MatchBar{i, j, a.dx, a.dy, width, extent};
    }
  }
  return out;
}

// RegionMatcher::match_cross.
VG_HD inline void match_cross(const MatchWork& w, int r, MatchAnswer& answer) {
  MatchScratch& m = w.scratch[r];
  const MatchRegion& R = w.regions[r];
  const bool in_ellipse = R.region >= 0;
  const int nbars = match_bars(w, r);
  const float min_extent_px = w.s.frame_min_size * static_cast<float>(w.s.width < w.s.height ? w.s.width : w.s.height);
  MatchFound best{};
  float best_score = -1.f;
  Sample samples[kMaxSamples];
  for (int i = 0; i < nbars; ++i) {
    for (int j = i + 1; j < nbars; ++j) {
      const MatchBar& u = m.bars[i];
      const MatchBar& v = m.bars[j];
      const P2 ud = p2(u.dx, u.dy), vd = p2(v.dx, v.dy);
      const float sn = fabsf(cross2(ud, vd));
      if (sn < w.s.sin40) continue;
      const bool thin_u = u.l2 < 0, thin_v = v.l2 < 0;
      if (thin_u != thin_v) continue;
      if (!thin_u && fmax2(u.width, v.width) > 2.5f * fmin2(u.width, v.width)) continue;
      if (!in_ellipse && (thin_u || fmin2(u.extent, v.extent) * R.a < min_extent_px)) continue;
      int corners[kMaxCorners];
      int nc = 0;
      bool missing = false;
      const int lus[2] = {u.l1, u.l2}, lvs[2] = {v.l1, v.l2};
      for (int a = 0; a < 2; ++a)
        for (int b = 0; b < 2; ++b)
          if (lus[a] >= 0 && lvs[b] >= 0) {
            corners[nc] = match_pair(m, lus[a], lvs[b]);
            missing = missing || corners[nc] == -1;
            ++nc;
          }
      if (missing) continue;
      P2 center_img = p2(0, 0);
      for (int k = 0; k < nc; ++k) center_img = center_img + crossing_point(w, corners[k]);
      center_img = center_img / static_cast<float>(nc);
      const P2 c = to_norm(R, center_img);
      const float offset = norm2(c);
      if (in_ellipse && offset > m.tolerance) continue;
      const float arm_min = in_ellipse ? 0.25f : 1.0f * fmax2(u.width, v.width);
      auto off_frame = [&](const NormLine& nl, float t) {
        const P2 q = to_image(R, p2(nl.px, nl.py) + t * p2(nl.dx, nl.dy));
        return q.x < 0.f || q.y < 0.f || q.x > static_cast<float>(w.s.width - 1) ||
               q.y > static_cast<float>(w.s.height - 1);
      };
      bool arms = true;
      const int ls[4] = {u.l1, u.l2, v.l1, v.l2};
      for (int k = 0; k < 4; ++k) {
        if (ls[k] < 0) continue;
        const NormLine& nl = m.lines[ls[k]];
        const float tc = param(nl, c);
        const bool before = tc - nl.t0 >= arm_min || (m.cut && off_frame(nl, tc - arm_min));
        const bool after = nl.t1 - tc >= arm_min || (m.cut && off_frame(nl, tc + arm_min));
        arms = arms && before && after;
      }
      if (!arms) continue;
      const float half_u = 0.5f * u.extent, half_v = 0.5f * v.extent;
      const float wdt = 0.5f * (u.width + v.width);
      int ns = 0;
      samples[ns++] = {c, true};
      const MatchBar* both[2] = {&u, &v};
      for (int q = 0; q < 2; ++q) {
        const MatchBar* bar = both[q];
        const float half = 0.5f * bar->extent;
        const P2 bd = p2(bar->dx, bar->dy);
        const P2 across = p2(-bar->dy, bar->dx);
        const float beside = bar->width > 0.f ? 0.5f * bar->width + 0.3f * wdt : 0.12f;
        const float sgns[2] = {-1.f, 1.f}, fs[3] = {0.35f, 0.6f, 0.85f};
        for (int a = 0; a < 2; ++a)
          for (int f = 0; f < 3; ++f) {
            const P2 on = c + sgns[a] * fs[f] * half * bd;
            samples[ns++] = {on, true};
            if (f == 1) {
              samples[ns++] = {on + beside * across, false};
              samples[ns++] = {on - beside * across, false};
            }
          }
      }
      const float reach = (0.5f * wdt + 0.15f * fmin2(half_u, half_v) * 1.3f) * 1.42f;
      const float ss[2] = {-1.f, 1.f};
      for (int a = 0; a < 2; ++a)
        for (int b = 0; b < 2; ++b) samples[ns++] = {c + reach * unit(ss[a] * ud + ss[b] * vd), false};
      const float evidence = match_verify(w, r, samples, ns, m.cut);
      if (evidence < 0.85f) continue;
      float score = evidence * (0.6f + 0.4f * sn);
      if (in_ellipse) score *= 1.f - 0.25f * offset / m.tolerance;
      if (score <= best_score) continue;
      best.pattern = 0;
      best.x = center_img.x;
      best.y = center_img.y;
      best.has_heading = 0;
      best.heading_deg = 0.f;
      best.ix_count = nc;
      for (int k = 0; k < nc; ++k) best.ix[k] = corners[k];
      best.score = score;
      best_score = score;
    }
  }
  if (best_score >= w.s.min_score) answer.found[answer.count++] = best;
}

// RegionMatcher::triangles.
VG_HD inline int match_triangles_all(const MatchWork& w, int r) {
  MatchScratch& m = w.scratch[r];
  const MatchRegion& R = w.regions[r];
  int out = 0;
  const int n = m.count;
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j) {
      if (fabsf(cross2(p2(m.lines[i].dx, m.lines[i].dy), p2(m.lines[j].dx, m.lines[j].dy))) < w.s.sin8) continue;
      const int ij = match_pair(m, i, j);
      if (ij < 0) continue;
      for (int k = j + 1; k < n; ++k) {
        const int ik = match_pair(m, i, k), jk = match_pair(m, j, k);
        if (ik < 0 || jk < 0) continue;
        const int cix[3] = {jk, ik, ij}, opp[3] = {i, j, k};
        P2 v[3];
        for (int c = 0; c < 3; ++c) v[c] = to_norm(R, crossing_point(w, cix[c]));
        bool seen = true;
        for (int c = 0; c < 3; ++c) {
          const P2 q = crossing_point(w, cix[c]);
          seen = seen && q.x >= -0.5f && q.y >= -0.5f && q.x <= static_cast<float>(w.s.width) - 0.5f &&
                 q.y <= static_cast<float>(w.s.height) - 0.5f;
        }
        if (!seen) continue;
        float side[3];
        bool supported = true;
        for (int c = 0; c < 3; ++c) {
          const P2 a = v[(c + 1) % 3], b = v[(c + 2) % 3];
          side[c] = norm2(b - a);
          const NormLine& l = m.lines[opp[c]];
          const float ta = param(l, a), tb = param(l, b);
          const float cover = fmin2(l.t1, fmax2(ta, tb)) - fmax2(l.t0, fmin2(ta, tb));
          supported = supported && side[c] > 1e-4f && cover >= 0.6f * side[c];
        }
        if (!supported) continue;
        int apex = 0;  // std::min_element: the first smallest
        for (int c = 1; c < 3; ++c)
          if (side[c] < side[apex]) apex = c;
        const float leg1 = side[(apex + 1) % 3], leg2 = side[(apex + 2) % 3], base = side[apex];
        if (fmax2(leg1, leg2) > 1.6f * fmin2(leg1, leg2)) continue;
        const float leg = 0.5f * (leg1 + leg2);
        const float ratio = base / leg;
        if (ratio < 0.25f || ratio > 0.9f) continue;
        const P2 a0 = v[apex], a1 = v[(apex + 1) % 3], a2 = v[(apex + 2) % 3];
        m.tris[out++] = MatchTriangle{a0.x, a0.y, a1.x, a1.y, a2.x, a2.y, cix[apex], cix[(apex + 1) % 3],
                                      cix[(apex + 2) % 3], leg, base, 0};
      }
    }
  return out;
}

// RegionMatcher::two_leg_triangles.
VG_HD inline int match_two_legs(const MatchWork& w, int r) {
  MatchScratch& m = w.scratch[r];
  const MatchRegion& R = w.regions[r];
  int out = 0;
  const int n = m.count;
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j) {
      const float sn = fabsf(cross2(p2(m.lines[i].dx, m.lines[i].dy), p2(m.lines[j].dx, m.lines[j].dy)));
      if (sn < w.s.sin18 || sn > w.s.sin42) continue;
      const int ij = match_pair(m, i, j);
      if (ij < 0) continue;
      const P2 apex = to_norm(R, crossing_point(w, ij));
      P2 dir[2];
      float length[2];
      bool cut[2];
      bool ok = true;
      for (int k = 0; k < 2; ++k) {
        const NormLine& l = m.lines[k ? j : i];
        const P2 ld = p2(l.dx, l.dy);
        const float ta = param(l, apex);
        const float near_t = fabsf(l.t0 - ta) < fabsf(l.t1 - ta) ? l.t0 : l.t1;
        const float far_t = near_t == l.t0 ? l.t1 : l.t0;
        length[k] = fabsf(far_t - ta);
        dir[k] = far_t > ta ? ld : -ld;
        ok = ok && fabsf(near_t - ta) <= 0.15f * length[k];
        const P2 end = to_image(R, apex + length[k] * dir[k]);
        // std::min of an initializer list: the first smallest.
        float lo = end.x;
        const float rest[3] = {end.y, static_cast<float>(w.s.width - 1) - end.x,
                               static_cast<float>(w.s.height - 1) - end.y};
        for (int q = 0; q < 3; ++q) lo = rest[q] < lo ? rest[q] : lo;
        cut[k] = lo < kCutMargin;
      }
      if (!ok || dot(dir[0], dir[1]) <= 0.f) continue;
      float leg = fmin2(length[0], length[1]);
      if (cut[0] != cut[1]) {
        const int whole = cut[0] ? 1 : 0;
        if (length[1 - whole] > 1.3f * length[whole]) continue;
        leg = length[whole];
      } else if (!cut[0] && fmax2(length[0], length[1]) > 1.3f * leg) {
        continue;
      }
      const P2 b1 = apex + leg * dir[0], b2 = apex + leg * dir[1];
      m.legs[out++] = MatchTriangle{apex.x, apex.y, b1.x, b1.y, b2.x, b2.y, ij, -1, -1, leg, norm2(b2 - b1),
                                    (cut[0] && cut[1]) ? 1 : 0};
    }
  return out;
}

VG_HD inline P2 tri_axis(const MatchTriangle& t) {
  return unit(0.5f * (p2(t.b1x, t.b1y) + p2(t.b2x, t.b2y)) - p2(t.ax, t.ay));
}

// match_triangles' evidence.
VG_HD inline float tri_evidence(const MatchWork& w, int r, const MatchTriangle& t) {
  const P2 apex = p2(t.ax, t.ay), base1 = p2(t.b1x, t.b1y), base2 = p2(t.b2x, t.b2y);
  const P2 mid = 0.5f * (base1 + base2);
  const P2 centroid = (apex + base1 + base2) / 3.f;
  const float margin = 0.25f * t.base;
  Sample samples[kMaxSamples];
  int ns = 0;
  samples[ns++] = {centroid, true};
  samples[ns++] = {apex + 0.45f * (mid - apex), true};
  samples[ns++] = {apex + 0.8f * (mid - apex), true};
  const P2 corners[3] = {apex, base1, base2};
  const float fs[3] = {0.3f, 0.55f, 0.8f};
  for (int k = 0; k < 3; ++k) {
    if (t.cut && k == 1) continue;
    const P2 a = corners[k], b = corners[(k + 1) % 3];
    for (int f = 0; f < 3; ++f) {
      const P2 on = a + fs[f] * (b - a);
      samples[ns++] = {on + margin * unit(on - centroid), false};
    }
  }
  return match_verify(w, r, samples, ns, false);
}

// match_triangles' companions: small triangles (whole, then by their legs)
// pointing at h's apex from the side, each place counted once, at most 2.
VG_HD inline int tri_companions(const MatchWork& w, int r, const MatchTriangle& h, int ntris, int nlegs) {
  MatchScratch& m = w.scratch[r];
  const MatchRegion& R = w.regions[r];
  const bool in_ellipse = R.region >= 0;
  int counted = 0;
  const P2 happex = p2(h.ax, h.ay);
  const P2 haxis = tri_axis(h);
  for (int q = 0; q < ntris + nlegs; ++q) {
    const MatchTriangle& s = q < ntris ? m.tris[q] : m.legs[q - ntris];
    const P2 sapex = p2(s.ax, s.ay);
    bool again = false;
    for (int c = 0; c < counted; ++c) {
      const P2 d = p2(m.counted_x[c], m.counted_y[c]) - sapex;  // cv::norm's double against the float bar
      again = again || sqrt(static_cast<double>(d.x) * d.x + static_cast<double>(d.y) * d.y) <
                           static_cast<double>(0.05f * h.leg);
    }
    if (again) continue;
    const float size = s.leg / h.leg;
    const float dist = norm2(sapex - happex) / h.leg;
    const P2 saxis = tri_axis(s);
    float cosv = dot(saxis, haxis);
    cosv = cosv < -1.f ? -1.f : (1.f < cosv ? 1.f : cosv);  // std::clamp
    const float turn = acosf(cosv) / w.s.deg;
    const bool outward = dot(saxis, unit(sapex - happex)) > 0.8f;
    const float size_hi = h.cut ? 1.6f : 0.85f, dist_hi = h.cut ? 0.8f : 0.45f;
    const float size_lo = in_ellipse && R.a * R.b > kCloseRingRadius * kCloseRingRadius ? 0.38f : 0.45f;
    if (size > size_lo && size < size_hi && dist > 0.1f && dist < dist_hi && turn > 105.f && turn < 165.f &&
        outward && tri_evidence(w, r, s) >= 0.8f) {
      m.counted_x[counted] = sapex.x;
      m.counted_y[counted] = sapex.y;
      ++counted;
    }
  }
  return counted < 2 ? counted : 2;
}

// RegionMatcher::match_triangles.
VG_HD inline void match_triangles(const MatchWork& w, int r, MatchAnswer& answer) {
  MatchScratch& m = w.scratch[r];
  const MatchRegion& R = w.regions[r];
  const bool in_ellipse = R.region >= 0;
  const int ntris = match_triangles_all(w, r);
  int nlegs = -1;  // the legs' triangles, made when first needed
  auto legs = [&]() {
    if (nlegs < 0) nlegs = match_two_legs(w, r);
    return nlegs;
  };
  MatchFound best{};
  float best_score = -1.f;
  auto take = [&](const MatchTriangle& t, float score) {
    const P2 apex = crossing_point(w, t.ix_apex);
    const P2 mid = to_image(R, 0.5f * (p2(t.b1x, t.b1y) + p2(t.b2x, t.b2y)));
    float heading = atan2f(mid.x - apex.x, -(mid.y - apex.y)) / w.s.deg;
    if (heading < 0.f) heading += 360.f;
    if (heading >= 360.f) heading -= 360.f;
    best.pattern = 1;
    best.x = apex.x;
    best.y = apex.y;
    best.has_heading = 1;
    best.heading_deg = heading;
    best.ix_count = 0;
    const int ixs[3] = {t.ix_apex, t.ix_b1, t.ix_b2};
    for (int k = 0; k < 3; ++k)
      if (ixs[k] >= 0) best.ix[best.ix_count++] = ixs[k];
    best.score = fmin2(1.f, score);
    best_score = best.score;
  };
  const float min_leg_px =
      0.5f * w.s.frame_min_size * static_cast<float>(w.s.width < w.s.height ? w.s.width : w.s.height);
  for (int q = 0; q < ntris; ++q) {
    const MatchTriangle& t = m.tris[q];
    const float offset = norm2(p2(t.ax, t.ay));
    if (in_ellipse) {
      if (offset > m.tolerance || t.leg < 0.55f || t.leg > 1.1f) continue;
    } else if (t.leg * R.a < min_leg_px) {
      continue;
    }
    const float ev = tri_evidence(w, r, t);
    if (ev < 0.8f) continue;
    const int partners = tri_companions(w, r, t, ntris, legs());
    if (!in_ellipse && partners < 1) continue;
    if (in_ellipse && R.a * R.b < 12.f * 12.f && partners < 1) continue;
    const float shape = 1.f - fmin2(1.f, fabsf(t.base / t.leg - 0.5f) / 0.28f) * 0.5f;
    float score = ev * (0.55f * shape + 0.15f + 0.15f * static_cast<float>(partners));
    if (in_ellipse) score *= 1.f - 0.2f * offset / m.tolerance;
    if (partners == 0 && score < w.s.min_score + 0.05f) continue;
    if (score <= best_score) continue;
    take(t, score);
  }
  if (best_score < w.s.min_score && in_ellipse) {
    const int nl = legs();
    for (int q = 0; q < nl; ++q) {
      const MatchTriangle& t = m.legs[q];
      const float offset = norm2(p2(t.ax, t.ay));
      if (offset > m.tolerance || t.leg < (t.cut ? 0.25f : 0.55f) || t.leg > 1.1f) continue;
      if (R.a * R.b < 20.f * 20.f) continue;
      const float ev = tri_evidence(w, r, t);
      if (ev < 0.85f || tri_companions(w, r, t, ntris, nl) < 1) continue;
      const float score = ev * (0.55f * 0.8f + 0.3f) * (1.f - 0.2f * offset / m.tolerance);
      if (score <= best_score || score < w.s.min_score) continue;
      take(t, score);
    }
  }
  if (best_score < w.s.min_score && !in_ellipse) {
    const int nl = legs();
    for (int q = 0; q < nl; ++q) {
      const MatchTriangle& t = m.legs[q];
      if (!t.cut || t.leg * R.a < min_leg_px) continue;
      const float ev = tri_evidence(w, r, t);
      if (ev < 0.85f || tri_companions(w, r, t, ntris, nl) < 1) continue;
      const float score = ev * (0.55f * 0.8f + 0.3f);
      if (score <= best_score || score < w.s.min_score) continue;
      take(t, score);
    }
  }
  if (best_score >= w.s.min_score) answer.found[answer.count++] = best;
}

// The kernel, one thread a region: its cross, then its triangles.
VG_HD inline void match_region_at(const MatchWork& w, int r) {
  MatchAnswer& answer = w.answers[r];
  answer.count = 0;
  match_setup(w, r);
  if (w.s.cross) match_cross(w, r, answer);
  if (w.s.triangles) match_triangles(w, r, answer);
}

}  // namespace vg::cuda_ops
