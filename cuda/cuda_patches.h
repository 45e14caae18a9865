// The segment finder's ring patches on the GPU (vg::SegmentFinder::make_patch
// for every searched ring at once): the gray frame read where it lies (or
// uploaded), each ring resampled into its patch as cv::warpAffine does it,
// blurred, its Sobel gradients, its Canny thresholds from the gradients
// inside its disc, Canny, the disc and the dilation (kernels/patch_ops.h,
// edge_ops.h); the blurred patches, gradients and edges come back in one
// wait (page-locked), and Hough, the ink outlines and the refinement run on
// them on the CPU (SegmentFinder::segments_from_patches). To the bit the
// CPU's on the grid (tests/cuda/test_patch_grid.cpp).
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "cuda_binarize.h"  // device_missing
#include "kernels/patch_ops.h"

namespace vg::cuda {

struct RingPatchParams {
  double canny_low = 0, canny_high = 0;  // <= 0: from the gradients (vg::SegmentParams)
  bool hough = true;                     // Canny's edges (ring_hough)
  bool thicken = true;                   // dilated once (thicken_edges)
};

class CudaRingPatches {
 public:
  CudaRingPatches();
  ~CudaRingPatches();
  CudaRingPatches(const CudaRingPatches&) = delete;
  CudaRingPatches& operator=(const CudaRingPatches&) = delete;

  // plans[k] and discs (side * side bytes a patch, packed) -> blurred, dx,
  // dy and edges (side * side a patch, packed; edges empty without hough).
  // The frame: `device_gray` when a stage before left it on the device
  // (width*height bytes, rows packed), else `gray` (rows `stride` bytes
  // apart) goes up. False with `error` when CUDA fails (no device: "no CUDA
  // device (...): use vgsegmentfinder").
  bool run(const uint8_t* gray, int stride, int width, int height, const uint8_t* device_gray,
           const std::vector<cuda_ops::PatchPlan>& plans, const std::vector<uint8_t>& discs, int side,
           const RingPatchParams& params, std::vector<uint8_t>& blurred, std::vector<int16_t>& dx,
           std::vector<int16_t>& dy, std::vector<uint8_t>& edges, std::string& error);

 private:
  struct DeviceState;
  std::unique_ptr<DeviceState> state_;
};

}  // namespace vg::cuda
