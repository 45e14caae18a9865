// The rings' patches made on the device for vg::SegmentFinder (its
// PatchFunc): the plans and discs packed, CudaRingPatches run (Hough, the
// ink outlines and the refinement too, unless `device_lines` is false), and the answers put
// back into the patches. Header only, for what links vgcuda and vision: the element, the
// device tests, the benchmark.
#pragma once

#include <cstring>
#include <functional>
#include <string>
#include <vector>

#include "cuda_patches.h"
#include "patch_plan.h"

namespace vg::cuda {

struct PatchScratch {  // kept from frame to frame
  std::vector<cuda_ops::PatchPlan> plans;
  std::vector<uint8_t> discs, blurred, edges;
  std::vector<int16_t> dx, dy;
  RingPatchLines lines;
  RingPatchOutlines outlines;
  // A tracked frame's discs of every radius (tracked_disc_table), kept.
  std::vector<uint8_t> disc_table;
  std::vector<int> disc_counts;
  int disc_side = 0;
};

// What a device run of the patches was asked for (for filling them after).
struct PatchRun {
  RingPatchParams params;
  bool lines = false, outlines = false;  // the device's Hough lines, outlines' sides
};

// A run's settings from the finder's (the CPU's make_patch and
// segments_from_patches); `device_lines`: the Hough, outlines and
// refinement on the device too.
inline const RingPatchParams& set_patch_run(const SegmentParams& p, bool device_lines, PatchRun& run) {
  RingPatchParams& params = run.params;
  params.canny_low = p.canny_low;
  params.canny_high = p.canny_high;
  params.hough = p.ring_hough;
  params.thicken = p.thicken_edges;
  const PatchHough hough = patch_hough(p);
  params.hough_theta = hough.theta;
  params.hough_threshold = hough.threshold;
  params.min_length = hough.min_length;
  params.max_gap = hough.max_gap;
  params.outlines = p.outline_segments;
  params.refine = device_lines;
  run.lines = params.hough && device_lines;
  run.outlines = params.outlines && device_lines;
  return params;
}

// The patches' device run (their plans and discs packed, CudaRingPatches
// run); false with `error` when CUDA fails.
inline bool run_patches_on_device(CudaRingPatches& gpu, const SegmentFinder& finder, const cv::Mat& gray,
                                  const uint8_t* device_gray, const std::vector<SegmentFinder::RingPatch>& patches,
                                  PatchScratch& s, bool device_lines, PatchRun& run, std::string& error) {
  const int side = finder.patch_side();
  const size_t n = static_cast<size_t>(side) * static_cast<size_t>(side);
  s.plans.clear();
  s.discs.resize(patches.size() * n);
  for (size_t k = 0; k < patches.size(); ++k) {
    s.plans.push_back(patch_plan(patches[k]));
    std::memcpy(s.discs.data() + k * n, patches[k].disc.data, n);
  }
  const RingPatchParams& params = set_patch_run(finder.params(), device_lines, run);
  return gpu.run(gray.data, static_cast<int>(gray.step), gray.cols, gray.rows, device_gray, s.plans, s.discs, side,
                 params, s.blurred, s.dx, s.dy, s.edges, run.lines ? &s.lines : nullptr,
                 run.outlines ? &s.outlines : nullptr, error);
}

// The run's answers put into the patches. `hough` false: as a run without
// the Hough would give them (the outlines' sides alone, refined alone), from
// a run with it: the same patches' per-pixel work serves both.
inline void fill_patches(std::vector<SegmentFinder::RingPatch>& patches, int side, const PatchScratch& s,
                         const PatchRun& run, bool hough = true) {
  const RingPatchParams& params = run.params;
  const bool lines = run.lines && hough, outlines = run.outlines;
  // With the device's Hough the edges come back only when a patch had more
  // lines than room; the CPU's Hough then takes that patch.
  const bool edges_back = hough && params.hough && (!lines || s.lines.any_overflowed());
  // Likewise the blurred patches, only for the CPU's outlines.
  const bool blurred_back = params.outlines && (!outlines || s.outlines.any_overflowed());
  // And the gradients, only where the device did not refine the segments
  // or a patch overflowed (then for all).
  const bool gradients_back = !s.dx.empty();
  RingPatchParams asked = params;
  asked.hough = params.hough && hough;
  const bool refined = refines_on_device(asked, lines ? &s.lines : nullptr, outlines ? &s.outlines : nullptr);
  const RefinedSlots refined_lines{s.lines.capacity, s.lines.refined.data(), s.lines.counts.data()};
  const RefinedSlots refined_outlines{s.outlines.capacity, s.outlines.refined.data(), s.outlines.counts.data()};
  for (size_t k = 0; k < patches.size(); ++k) {
    fill_patch(patches[k], static_cast<int>(k), side, blurred_back ? s.blurred.data() : nullptr,
               gradients_back ? s.dx.data() : nullptr, gradients_back ? s.dy.data() : nullptr,
               edges_back ? s.edges.data() : nullptr);
    if (outlines)
      fill_patch_outlines(patches[k], static_cast<int>(k), s.outlines.capacity, s.outlines.lines.data(),
                          s.outlines.counts.data());
    patches[k].lines.clear();
    patches[k].lines_given = false;
    if (lines)
      fill_patch_lines(patches[k], static_cast<int>(k), s.lines.capacity, s.lines.lines.data(), s.lines.counts.data());
    patches[k].refined.clear();
    patches[k].refined_given = false;
    if (refined)
      fill_patch_refined(patches[k], static_cast<int>(k), lines ? &refined_lines : nullptr,
                         outlines ? &refined_outlines : nullptr);
  }
}

// False with `error` when CUDA fails; the patches are then left as they were.
inline bool make_patches_on_device(CudaRingPatches& gpu, const SegmentFinder& finder, const cv::Mat& gray,
                                   const uint8_t* device_gray, std::vector<SegmentFinder::RingPatch>& patches,
                                   PatchScratch& s, bool device_lines, std::string& error) {
  if (patches.empty()) return true;
  PatchRun run;
  if (!run_patches_on_device(gpu, finder, gray, device_gray, patches, s, device_lines, run, error)) return false;
  fill_patches(patches, finder.patch_side(), s, run);
  return true;
}

// Whether `outline_finder` and `finder` make the same rings' patches and
// differ only by the Hough (`finder`'s): then one run serves both
// (make_patch_pair_on_device).
inline bool same_patches_but_hough(const SegmentFinder& outline_finder, const SegmentFinder& finder,
                                   const std::vector<SegmentFinder::RingPatch>& outline_patches,
                                   const std::vector<SegmentFinder::RingPatch>& patches) {
  const SegmentParams &a = outline_finder.params(), &b = finder.params();
  if (a.ring_hough || !b.ring_hough || a.outline_segments != b.outline_segments || a.min_length != b.min_length ||
      a.normalized_radius != b.normalized_radius || a.region_radius != b.region_radius ||
      outline_finder.patch_side() != finder.patch_side() || outline_patches.size() != patches.size())
    return false;
  for (size_t k = 0; k < patches.size(); ++k)
    if (patches[k].ellipse != outline_patches[k].ellipse || patches[k].to_image != outline_patches[k].to_image)
      return false;
  return true;
}

// A tracked frame's two tries in one run: `outline_patches` as
// `outline_finder` (finder's settings without the Hough) makes them, and
// `patches` as `finder` does, from one device run with the Hough (the same
// rings' patches: ring_patches depends on neither's Hough). False with
// `error` when CUDA fails, or when same_patches_but_hough does not hold
// (check it first to make them apart instead).
inline bool make_patch_pair_on_device(CudaRingPatches& gpu, const SegmentFinder& outline_finder,
                                      const SegmentFinder& finder, const cv::Mat& gray, const uint8_t* device_gray,
                                      std::vector<SegmentFinder::RingPatch>& outline_patches,
                                      std::vector<SegmentFinder::RingPatch>& patches, PatchScratch& s,
                                      std::string& error) {
  if (!same_patches_but_hough(outline_finder, finder, outline_patches, patches)) {
    error = "the two tries' patches are not the same rings'";
    return false;
  }
  if (patches.empty()) return true;
  PatchRun run;
  if (!run_patches_on_device(gpu, finder, gray, device_gray, patches, s, true, run, error)) return false;
  fill_patches(patches, finder.patch_side(), s, run);
  fill_patches(outline_patches, finder.patch_side(), s, run, false);
  return true;
}

// A tracked frame's two tries' patches (as make_patch_pair_on_device makes
// them) for the one ring the ellipse stage refitted on the device and left
// there (`fit`, with its event), planned on the device: queued behind the
// refit, with no wait between the two stages, and waited for once. The plan
// the device made is `plan`, for tracked_plan_matches when the host has its
// ring. `outline_finder` and `finder` as make_patch_pair_on_device takes
// them (same_patches_but_hough's settings); false with `error` when CUDA
// fails. `before_wait`: TrackedPlan's.
inline bool run_tracked_patches_on_device(CudaRingPatches& gpu, const SegmentFinder& finder, const cv::Mat& gray,
                                          const uint8_t* device_gray, const cuda_ops::RefitFitOut* fit, void* ready,
                                          PatchScratch& s, PatchRun& run, cuda_ops::PatchPlan& plan,
                                          std::string& error,
                                          std::function<void(const TrackedPatchOnDevice&)> before_wait = {}) {
  if (s.disc_side != finder.patch_side()) {
    tracked_disc_table(finder, s.disc_table, s.disc_counts);
    s.disc_side = finder.patch_side();
  }
  const SegmentParams& p = finder.params();
  TrackedPlan tracked;
  tracked.fit = fit;
  tracked.ready = ready;
  tracked.params = {p.normalized_radius, p.region_radius, finder.patch_half()};
  tracked.disc_table = &s.disc_table;
  tracked.disc_counts = &s.disc_counts;
  tracked.plan_back = &plan;
  tracked.before_wait = std::move(before_wait);
  const RingPatchParams& params = set_patch_run(p, true, run);
  // The plans and discs are the device's (not read from `s`).
  return gpu.run(gray.data, static_cast<int>(gray.step), gray.cols, gray.rows, device_gray, s.plans, s.discs,
                 finder.patch_side(), params, s.blurred, s.dx, s.dy, s.edges, run.lines ? &s.lines : nullptr,
                 run.outlines ? &s.outlines : nullptr, error, &tracked);
}

}  // namespace vg::cuda
