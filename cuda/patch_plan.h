// The segment finder's ring patches on the device (kernels/patch_ops.h,
// cuda_patches.h): the plans from vision's RingPatch, and the device's
// flat buffers back into its Mats. Header only: for code that sees both, the
// element, the tests.
#pragma once

#include <cmath>
#include <cstring>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "kernels/houghp_ops.h"
#include "kernels/patch_ops.h"
#include "kernels/refine_ops.h"
#include "kernels/refit_ops.h"
#include "vision/segment_finder.h"

namespace vg::cuda {

inline cuda_ops::PatchPlan patch_plan(const SegmentFinder::RingPatch& p) {
  cuda_ops::PatchPlan out{};
  for (int k = 0; k < 6; ++k) out.m[k] = p.to_image(k / 3, k % 3);
  out.disc_pixels = cv::countNonZero(p.disc);
  return out;
}

// Patch k's images from the flat buffers (patch k at k * side * side).
inline void fill_patch(SegmentFinder::RingPatch& p, int k, int side, const uint8_t* blurred, const int16_t* dx,
                       const int16_t* dy, const uint8_t* edges) {
  const size_t n = static_cast<size_t>(side) * static_cast<size_t>(side), at = n * static_cast<size_t>(k);
  if (dx && dy) {  // none where the device refined the segments
    p.dx.create(side, side, CV_16S);
    p.dy.create(side, side, CV_16S);
    std::memcpy(p.dx.data, dx + at, n * sizeof(int16_t));
    std::memcpy(p.dy.data, dy + at, n * sizeof(int16_t));
  } else {
    p.dx.release();
    p.dy.release();
  }
  if (blurred) {  // none where the device found the outlines
    p.blurred.create(side, side, CV_8U);
    std::memcpy(p.blurred.data, blurred + at, n);
  } else {
    p.blurred.release();
  }
  if (edges) {
    p.edges.create(side, side, CV_8U);
    std::memcpy(p.edges.data, edges + at, n);
  } else {
    p.edges.release();
  }
}

// Patch k's Hough lines from the device's (cuda_patches.h's RingPatchLines
// layout: `capacity` a patch, counts[k] of them). A count past the capacity
// leaves the patch to the CPU's Hough on its edges.
inline void fill_patch_lines(SegmentFinder::RingPatch& p, int k, int capacity, const cuda_ops::HoughPSegment* lines,
                             const int* counts) {
  p.lines.clear();
  p.lines_given = counts[k] >= 0 && counts[k] <= capacity;
  if (!p.lines_given) return;
  const cuda_ops::HoughPSegment* s = lines + static_cast<size_t>(k) * static_cast<size_t>(capacity);
  for (int i = 0; i < counts[k]; ++i) p.lines.emplace_back(s[i].x0, s[i].y0, s[i].x1, s[i].y1);
}

// Patch k's ink outlines' sides from the device's (RingPatchOutlines'
// layout). A count below zero leaves the patch to the CPU's outline_edges
// on its blurred patch.
inline void fill_patch_outlines(SegmentFinder::RingPatch& p, int k, int capacity,
                                const cuda_ops::HoughPSegment* segments, const int* counts) {
  p.outline_lines.clear();
  p.outlines_given = counts[k] >= 0 && counts[k] <= capacity;
  if (!p.outlines_given) return;
  const cuda_ops::HoughPSegment* s = segments + static_cast<size_t>(k) * static_cast<size_t>(capacity);
  for (int i = 0; i < counts[k]; ++i) p.outline_lines.emplace_back(s[i].x0, s[i].y0, s[i].x1, s[i].y1);
}

// Patch k's refined segments from the device's (refine_ops.h's, in the
// slots of its lines and of its outlines' sides: `lines` and `outlines` as
// RingPatchLines lays them out, either null when not asked for): the lines'
// then the sides', those refinement dropped left out, as
// segments_from_patches refines them. Only where every part asked for was
// found on the device (fill_patch_lines and fill_patch_outlines first).
struct RefinedSlots {
  int capacity;
  const cuda_ops::RefinedSegment* refined;
  const int* counts;
};
inline void fill_patch_refined(SegmentFinder::RingPatch& p, int k, const RefinedSlots* lines,
                               const RefinedSlots* outlines) {
  p.refined.clear();
  p.refined_given = (!lines || p.lines_given) && (!outlines || p.outlines_given) && (lines || outlines);
  if (!p.refined_given) return;
  for (const RefinedSlots* part : {lines, outlines}) {
    if (!part) continue;
    const cuda_ops::RefinedSegment* r = part->refined + static_cast<size_t>(k) * static_cast<size_t>(part->capacity);
    for (int i = 0; i < part->counts[k]; ++i)
      if (r[i].ok) p.refined.emplace_back(r[i].x0, r[i].y0, r[i].x1, r[i].y1);
  }
}

// The device Hough's settings from the finder's (the CPU's hough() call in
// segments_from_patches).
struct PatchHough {
  double theta;
  int threshold;
  double min_length, max_gap;
};
inline PatchHough patch_hough(const SegmentParams& p) {
  const int rn = p.normalized_radius;  // float times int, as the CPU's call
  return {p.hough_angle_step * 3.14159265358979323846 / 180.0, p.hough_threshold, double(p.min_length * rn),
          double(p.max_gap * rn)};
}

// The bytes tracked_disc_table makes for `finder`'s patches.
inline size_t tracked_disc_table_bytes(const SegmentFinder& finder) {
  const size_t half = static_cast<size_t>(finder.patch_half()), side = static_cast<size_t>(finder.patch_side());
  return (half + 1) * side * side;
}

// The discs SegmentFinder::ring_patches draws, of every radius from 0 to
// the patch's half side (cv::circle, filled, about the patch's centre):
// radius r's at r * side * side in `table`, and each one's pixels in
// `counts` (for a tracked frame's patch planned on the device).
inline void tracked_disc_table(const SegmentFinder& finder, std::vector<uint8_t>& table, std::vector<int>& counts) {
  const int half = finder.patch_half(), side = finder.patch_side();
  const size_t n = static_cast<size_t>(side) * static_cast<size_t>(side);
  table.assign(static_cast<size_t>(half + 1) * n, 0);
  counts.assign(static_cast<size_t>(half + 1), 0);
  for (int r = 0; r <= half; ++r) {
    cv::Mat disc(side, side, CV_8U, table.data() + static_cast<size_t>(r) * n);
    cv::circle(disc, {half, half}, r, cv::Scalar(255), cv::FILLED);
    counts[static_cast<size_t>(r)] = cv::countNonZero(disc);
  }
}

// Whether the host's patch (ring_patches', from the ring the meta holds) is
// the one the device planned: the same disc and the same map to within
// rounding (the device's double cos and sin may differ from the host's in
// the last bit, 1e-16 of the map; 1e-9 of it, a millionth of a pixel at a
// thousand, is far below the warp's 1/1024 grid).
inline bool tracked_plan_matches(const SegmentFinder::RingPatch& patch, const cuda_ops::PatchPlan& plan) {
  const cuda_ops::PatchPlan host = patch_plan(patch);
  if (host.disc_pixels != plan.disc_pixels) return false;
  for (int k = 0; k < 6; ++k) {
    const double tolerance = 1e-9 * (1.0 + std::abs(host.m[k]));
    if (!(std::abs(host.m[k] - plan.m[k]) <= tolerance)) return false;
  }
  return true;
}

}  // namespace vg::cuda
