// vg::EllipseFinder's small-ring settings as the CUDA pocket search takes
// them (cuda_pockets.h). Header only: for code that sees both, the element,
// the tests and the benchmark.
#pragma once

#include "cuda_pockets.h"
#include "vision/ellipse_finder.h"

namespace vg::cuda {

// False when the finder's small-ring search is off.
inline bool pocket_params(const EllipseFinder& finder, PocketParams& params) {
  float max_radius;
  if (!finder.small_ring_limits(params.min_side, params.max_side, max_radius)) return false;
  params.block = finder.small_ring_block();
  params.min_offset = finder.params().small_ring_min_offset;
  params.noise_factor = finder.params().small_ring_noise_factor;
  return true;
}

}  // namespace vg::cuda
