// The segment finder's frame-search kernels: grid-stride loops over the
// functions of edge_ops.h, on a given stream; none synchronises.
#pragma once

#include <cuda_runtime.h>

#include "edge_ops.h"

namespace vg::cuda_kernels {

// gray (w*factor x h*factor at least, `stride`) -> small (w x h, dense), the blocks' means.
void launch_area_downscale(const uint8_t* gray, int stride, int factor, uint8_t* small, int width, int height,
                           cudaStream_t stream);
// small -> blurred (dense), through `rows` (width*height ints).
void launch_gauss5(const uint8_t* small, int* rows, uint8_t* blurred, int width, int height, cudaStream_t stream);
// blurred -> dx, dy, and their magnitudes' histogram into `hist` (zeroed by the caller).
void launch_sobel_histogram(const uint8_t* blurred, int width, int height, int16_t* dx, int16_t* dy,
                            unsigned int* hist, cudaStream_t stream);
// One thread: Canny's two thresholds into thresholds[0..1] (device memory).
void launch_canny_thresholds(const unsigned int* hist, int count, double canny_low, double canny_high,
                             int frame_min_edge, int* thresholds, cudaStream_t stream);
// Non-maximum suppression into `map` (edge_ops' kCanny* values), then the
// hysteresis in one block until nothing changes, then edges = 255 where an
// edge lies inside `region` (255 inside; nullptr: everywhere).
void launch_canny(const int16_t* dx, const int16_t* dy, int width, int height, const int* thresholds, uint8_t* map,
                  const uint8_t* region, uint8_t* edges, cudaStream_t stream);

}  // namespace vg::cuda_kernels
