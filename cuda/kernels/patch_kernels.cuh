// The segment finder's ring-patch kernels (patch_ops.h with edge_ops.h),
// every patch in one launch each, on a given stream; they do not
// synchronise.
#pragma once

#include <cuda_runtime.h>

#include "patch_ops.h"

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

// The patches' resampling, blur, gradients, and (with `hough`) thresholds,
// Canny inside the disc and (with `thicken`) the dilation.
void launch_ring_patches(const uint8_t* gray, int stride, int width, int height, int patches, int side,
                         double canny_low, double canny_high, bool hough, bool thicken, const PatchBuffers& b,
                         cudaStream_t stream);

}  // namespace vg::cuda_kernels
