// A tracked frame's ring refit on the device (refit_ops.h), one thread a
// ray, on a given stream; it does not synchronise.
#pragma once

#include <cuda_runtime.h>

#include "refit_ops.h"

namespace vg::cuda_kernels {

void launch_refit_walks(const uint8_t* mask, int stride, int width, int height, float cx, float cy,
                        const cuda_ops::RefitRayIn* rays, int count, cuda_ops::RefitHitOut* hits,
                        cudaStream_t stream);

}  // namespace vg::cuda_kernels
