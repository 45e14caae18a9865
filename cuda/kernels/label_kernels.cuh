// The ring finder's labelling and moment kernels (label_ops.h per thread).
// All take a stream and none synchronises with the host.
#pragma once

#include <cuda_runtime.h>

#include "label_ops.h"

namespace vg::cuda_kernels {

#ifdef __CUDACC__
// One pixel's moment terms added to a component's six (m00, m10, m01, m20,
// m11, m02), atomically.
__device__ inline void atomic_add_terms(double* m, const cuda_ops::PixelTerms& t) {
  atomicAdd(m + 0, t.m00);
  atomicAdd(m + 1, t.m10);
  atomicAdd(m + 2, t.m01);
  atomicAdd(m + 3, t.m20);
  atomicAdd(m + 4, t.m11);
  atomicAdd(m + 5, t.m02);
}
#endif

// labels (width*height ints, device) = the components of `mask`'s ink
// (8-connected) or background (4-connected), each pixel its component's root
// (its first pixel in scan order), kNoLabel off the class.
void launch_label(const uint8_t* mask, int* labels, int width, int height, bool ink, cudaStream_t stream);

// Adds each pixel's moment terms to its root's slot of `moments` (width*height
// entries of 6 doubles, zeroed by the caller: m00, m10, m01, m20, m11, m02)
// and sets `touches_edge[root]` (zeroed by the caller) for components on the
// frame's edge.
void launch_moments(const int* labels, int width, int height, double* moments, int* touches_edge,
                    cudaStream_t stream);

}  // namespace vg::cuda_kernels
