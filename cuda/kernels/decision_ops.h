// One thread's work for a tracked frame's decision on the device, for the
// device and the host (issue 4: a tracked frame in CUDA memory brings back
// the few bytes of its answer, not its gray). vgcudasegmentfinder's first
// try on a tracked frame (the ink outlines' sides of the one ring the
// ellipse stage refitted on the device) is queued behind the ring's patch:
// this thread reads the ring where the refit left it, says how rough its
// inside is (vg::ring_interior_roughness, geometry.cpp, operation for
// operation), maps the patch's refined outline sides (and, for the second
// try, its Hough lines' before them) into the frame and keeps those whose
// middle is on it (vg::SegmentFinder::segments_from_patches),
// and writes the join's and the line rules' regions for the ring and the
// frame (line_plan.h's pack_join, match_plan.h's pack_match); the line
// joiner's and the rules' kernels then run on those where they lie
// (cuda_decision.h). On the host these functions give the CPU's answers to
// the bit (tests/cuda/test_decision_grid.cpp); on the device the float cos
// and sin of the ring's angle and its samples' may differ from the host's in
// the last bit.
#pragma once

#include <cmath>
#include <cstdint>

#include "line_ops.h"    // JoinSegment, JoinRegion
#include "match_ops.h"   // MatchRegion; figure_bilinear (vg::bilinear)
#include "patch_ops.h"   // PatchPlan
#include "refine_ops.h"  // RefinedSegment
#include "refit_ops.h"   // RefitFitOut

namespace vg::cuda_ops {

constexpr float kDecisionPi = 3.14159265358979323846f;  // float(CV_PI)
constexpr int kRoughBandSamples = 48;                    // vg::ring_band's default
constexpr int kRoughInkSamples = 24;                     // ring_interior_roughness's ink circles

// What comes back: whether the device's answer holds (ok 1; 0: the refit
// failed; -1: the outlines had no room), the segments kept and the ring's
// roughness (-1: not measured; infinity: no paper inside).
struct TrackedDecisionOut {
  int ok;
  int segments;
  float roughness;
  int searched;  // 1: the ring's roughness lets it be searched (max_roughness)
};

// The try's segments come in parts, in the CPU's order (fill_patch_refined:
// the Hough's lines' refinements, then the outlines' sides'): the first try
// has the outlines alone, the second the Hough's lines too.
constexpr int kDecisionParts = 2;

struct TrackedDecisionWork {
  const RefitFitOut* fit;         // the ring, where the refit left it
  const PatchPlan* plan;          // its patch's plan (m: patch -> frame), the device's
  // Each part's refined segments [capacity[k]] and their count (< 0 or >
  // capacity[k]: they had no room); a part with no refined: none.
  const RefinedSegment* refined[kDecisionParts];
  const int* count[kDecisionParts];
  int capacity[kDecisionParts];
  const uint8_t* gray;            // the frame's, rows packed
  int width, height;
  float max_roughness;            // SegmentParams::max_interior_roughness (0: every ring searched)
  JoinSegment* segments;          // [the capacities' sum], region slot 0 (the ring)
  JoinRegion* join_regions;       // [2]: the ring, the frame
  MatchRegion* match_regions;     // [2]
  TrackedDecisionOut* out;
};

// The value std::nth_element puts at n / 2 (insertion sort: n <= 48).
VG_HD inline float decision_middle(float* v, int n) {
  for (int i = 1; i < n; ++i) {
    const float x = v[i];
    int j = i - 1;
    for (; j >= 0 && v[j] > x; --j) v[j + 1] = v[j];
    v[j + 1] = x;
  }
  return v[n / 2];
}

struct DecisionBand {
  float step, level;  // -1: too few samples on the frame
};

// vg::ring_band: `samples` grey levels round the ring scaled by `fraction`,
// their median step between neighbours and their median level.
VG_HD inline DecisionBand decision_band(const uint8_t* gray, int width, int height, const RefitFitOut& ring,
                                        float fraction, int samples) {
  const float th = ring.angle_deg * kDecisionPi / 180.f, c = cosf(th), s = sinf(th);
  const float a = 0.5f * ring.width * fraction, b = 0.5f * ring.height * fraction;
  float g[kRoughBandSamples], steps[kRoughBandSamples];
  int n = 0;
  for (int k = 0; k < samples; ++k) {
    const float t = 2.f * kDecisionPi * static_cast<float>(k) / static_cast<float>(samples);
    const float u = a * cosf(t), v = b * sinf(t);
    const float level =
        figure_bilinear(gray, width, width, height, ring.cx + (u * c - v * s), ring.cy + (u * s + v * c));
    if (level >= 0.f) g[n++] = level;
  }
  DecisionBand out{-1.f, -1.f};
  if (n < samples / 2 || n < 3) return out;
  for (int k = 0; k < n; ++k) steps[k] = fabsf(g[(k + 1) % n] - g[k]);
  out.step = decision_middle(steps, n);
  out.level = decision_middle(g, n);
  return out;
}

// vg::ring_interior_roughness of the refitted ring.
VG_HD inline float decision_roughness(const uint8_t* gray, int width, int height, const RefitFitOut& ring) {
  const DecisionBand band = decision_band(gray, width, height, ring, 0.76f, kRoughBandSamples);
  if (band.step < 0.f) return -1.f;
  const float r = 0.25f * (ring.width + ring.height);  // Ellipse::mean_radius
  const float fractions[4] = {0.88f, 0.92f, 0.96f, r > 2.f ? 1.f - 1.f / r : 0.5f};
  float dark = 256.f, light = -1.f;
  for (int k = 0; k < 4; ++k) {
    const DecisionBand b = decision_band(gray, width, height, ring, fractions[k], kRoughInkSamples);
    if (b.level < 0.f) continue;
    dark = b.level < dark ? b.level : dark;      // std::min
    light = light < b.level ? b.level : light;  // std::max
  }
  if (light < 0.f) return -1.f;
  const float above = band.level - dark, below = light - band.level;
  const float contrast = above < below ? below : above;  // std::max
  if (contrast < 12.f) return INFINITY;
  const float step = band.step - 3.f;
  return (0.f < step ? step : 0.f) / contrast;
}

// The one thread's work (thread 0 of one).
VG_HD inline void tracked_decision_at(const TrackedDecisionWork& w) {
  TrackedDecisionOut& out = *w.out;
  out.ok = 0;
  out.segments = 0;
  out.roughness = -1.f;
  out.searched = 0;
  const RefitFitOut& ring = *w.fit;
  const float th = ring.angle_deg * kDecisionPi / 180.f, c = cosf(th), s = sinf(th);
  const float mean_radius = 0.25f * (ring.width + ring.height);
  // The regions even when nothing is searched: the rules run on them.
  const float half = 0.5f * static_cast<float>(w.width < w.height ? w.width : w.height);
  w.join_regions[0] = JoinRegion{mean_radius, ring.cx, ring.cy, ring.width, ring.height, c, s, 1};
  w.join_regions[1] = JoinRegion{half, 0.f, 0.f, 0.f, 0.f, 1.f, 0.f, 0};
  // The matcher's Normalizer turns by angle * (pi / 180), the joiner by angle * pi / 180.
  const float th_match = ring.angle_deg * (kDecisionPi / 180.f);
  w.match_regions[0] =
      MatchRegion{ring.cx, ring.cy, cosf(th_match), sinf(th_match), 0.5f * ring.width, 0.5f * ring.height, 0};
  w.match_regions[1] = MatchRegion{0.5f * static_cast<float>(w.width - 1), 0.5f * static_cast<float>(w.height - 1),
                                   1.f, 0.f, half, half, -1};
  if (ring.ok != 1) return;  // the host's search of the tracker's region instead
  for (int k = 0; k < kDecisionParts; ++k)
    if (w.refined[k] && (*w.count[k] < 0 || *w.count[k] > w.capacity[k])) {
      out.ok = -1;  // the host's Hough or outlines instead
      return;
    }
  out.ok = 1;
  if (w.max_roughness > 0.f) {
    out.roughness = decision_roughness(w.gray, w.width, w.height, ring);
    if (out.roughness > w.max_roughness) return;  // not searched: no segments
  }
  out.searched = 1;
  const double* m = w.plan->m;
  // segments_from_patches: each side's ends mapped (in doubles), kept when
  // its middle lies on the frame (cv::Rect2f(-0.5, -0.5, w, h).contains).
  const float x0 = -0.5f, y0 = -0.5f, x1 = x0 + static_cast<float>(w.width), y1 = y0 + static_cast<float>(w.height);
  int n = 0;
  for (int k = 0; k < kDecisionParts; ++k) {
    for (int i = 0; w.refined[k] && i < *w.count[k]; ++i) {
      const RefinedSegment& r = w.refined[k][i];
      if (!r.ok) continue;
      const float ax = static_cast<float>(m[0] * r.x0 + m[1] * r.y0 + m[2]);
      const float ay = static_cast<float>(m[3] * r.x0 + m[4] * r.y0 + m[5]);
      const float bx = static_cast<float>(m[0] * r.x1 + m[1] * r.y1 + m[2]);
      const float by = static_cast<float>(m[3] * r.x1 + m[4] * r.y1 + m[5]);
      const float mx = 0.5f * (ax + bx), my = 0.5f * (ay + by);
      if (!(x0 <= mx && mx < x1 && y0 <= my && my < y1)) continue;
      w.segments[n++] = JoinSegment{ax, ay, bx, by, 0};
    }
  }
  out.segments = n;
}

}  // namespace vg::cuda_ops
