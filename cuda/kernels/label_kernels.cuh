// The ring finder's labelling and moment kernels (label_ops.h per thread).
// All take a stream and none synchronises with the host.
#pragma once

#include <cuda_runtime.h>

#include "label_ops.h"

namespace vg::cuda_kernels {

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
