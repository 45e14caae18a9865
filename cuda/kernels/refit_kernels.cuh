// A tracked frame's ring refit on the device (refit_ops.h): the walks, one
// thread a ray, and the fit through them, on a given stream; it does not synchronise.
#pragma once

#include <cuda_runtime.h>

#include "refit_ops.h"

namespace vg::cuda_kernels {

void launch_refit_walks(const uint8_t* mask, int stride, int width, int height, float cx, float cy,
                        const cuda_ops::RefitRayIn* rays, int count, cuda_ops::RefitHitOut* hits,
                        cudaStream_t stream);

// The fit through the hits (refit_fit_at), one thread; `fit` written on the
// device (ok = 0 when the refit failed).
void launch_refit_fit(const cuda_ops::RefitHitOut* hits, int count, float cx, float cy, float width, float height,
                      float boundary_tolerance, cuda_ops::RefitFitOut* fit, cudaStream_t stream);

}  // namespace vg::cuda_kernels
