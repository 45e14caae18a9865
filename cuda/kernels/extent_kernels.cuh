// The frame gate's kernels (extent_ops.h per thread). All take a stream and
// none synchronises with the host.
#pragma once

#include <cuda_runtime.h>

#include "extent_ops.h"

namespace vg::cuda_kernels {

// cells (cells_w x cells_h, packed) = the mask pooled into 4 x 4 cells.
void launch_extent_cells(const uint8_t* mask, int stride, int width, int height, uint8_t* cells,
                         cudaStream_t stream);

// With `labels` the cells' ink labels (launch_label): each region's box in
// `boxes` (one ExtentBox a cell, indexed by root; reset here) and the
// largest extent in *extent (zeroed by the caller).
void launch_extent(const int* labels, int width, int height, cuda_ops::ExtentBox* boxes, int* extent,
                   cudaStream_t stream);

}  // namespace vg::cuda_kernels
