// The segment finder's ring-patch kernels (patch_ops.h with edge_ops.h),
// every patch in one launch each, on a given stream; they do not
// synchronise.
#pragma once

#include <cuda_runtime.h>

#include "patch_ops.h"
#include "refit_ops.h"  // a tracked frame's plan

namespace vg::cuda_kernels {

struct PatchBuffers {
  const cuda_ops::PatchPlan* plans;
  const uint8_t* discs;  // [patches * side * side]
  const int32_t* table;  // the bilinear table
  uint8_t* warped;
  int* rows;
  uint8_t* blurred;
  int16_t *dx, *dy;
  unsigned int* hist;    // [patches * kMagnitudeBins], zeroed before
  int* thresholds;       // [patches * 2]
  uint8_t* map;
  uint8_t* edges;
  uint8_t* thick;
};

// A tracked frame's one patch planned on the device from its refitted ring
// where it lies (refit_ops.h's tracked_patch_plan_at): `plan` written, and
// the disc of its radius copied from `disc_table` ((half + 1) discs of side
// * side bytes, radius r's at r * side * side; `disc_counts` their pixels).
// A failed refit gets a plan that reads the frame's corner (its answers
// are not taken).
void launch_tracked_plan(const cuda_ops::RefitFitOut* fit, const cuda_ops::TrackedPatchParams& params, int side,
                         const uint8_t* disc_table, const int* disc_counts, cuda_ops::PatchPlan* plan,
                         uint8_t* disc, cudaStream_t stream);

// The patches' resampling, blur, gradients, and (with `hough`) thresholds,
// Canny inside the disc and (with `thicken`) the dilation.
void launch_ring_patches(const uint8_t* gray, int stride, int width, int height, int patches, int side,
                         double canny_low, double canny_high, bool hough, bool thicken, const PatchBuffers& b,
                         cudaStream_t stream);

}  // namespace vg::cuda_kernels
