// The small-ring search's kernels: grid-stride loops over pocket_ops.h, on a
// given stream; none synchronises.
#pragma once

#include <cuda_runtime.h>

#include "pocket_ops.h"

namespace vg::cuda_kernels {

// hist (256 bins, zeroed by the caller) += |gray - mean| on the sample grid.
void launch_pocket_histogram(const uint8_t* gray, const uint8_t* mean, int width, int height, unsigned int* hist,
                             cudaStream_t stream);
// One thread: the offset into *offset.
void launch_pocket_offset(const unsigned int* hist, int samples, double min_offset, double factor, int* offset,
                          cudaStream_t stream);
// dark = the fine mask with its one-pixel gaps bridged (255 = ink,
// cuda_ops::fine_bridged_at) for the offset in *offset.
void launch_fine_dark(const uint8_t* gray, const uint8_t* mean, int width, int height, const int* offset,
                      uint8_t* dark, cudaStream_t stream);
// grid (spot_grid_width x spot_grid_height, rows packed) = the local mean
// at the dark spots' sample points (cuda_ops::spot_grid_at).
void launch_spot_grid(const uint8_t* mean, int width, int height, uint8_t* grid, cudaStream_t stream);
// boxes[root] for every paper pixel (boxes of width*height entries, reset
// here first), then each root that is a pocket appended to `pockets` (x, y,
// w, h, root; at most `capacity`) with *count its number (zeroed here; it
// may exceed the capacity: then the first `capacity` were kept).
void launch_pockets(const int* labels, int width, int height, cuda_ops::PocketBox* boxes, int min_side,
                    int max_side, int* pockets, int capacity, int* count, cudaStream_t stream);

}  // namespace vg::cuda_kernels
