// The rings' ink outlines on the device (outline_ops.h), one thread a
// patch, on a given stream; it does not synchronise.
#pragma once

#include <cuda_runtime.h>

#include "outline_ops.h"

namespace vg::cuda_kernels {

// Per patch k: ink side^2 bytes, img (side + 2)^2, points and polygon
// max_points each, ranges 2 * kOutlineMaxContours ints, stack 2 * max_points
// ints; out `capacity` segments, counts one int (outline_segments' answer:
// -1 when something had no room).
struct OutlineBuffers {
  uint8_t* ink;
  int8_t* img;
  cuda_ops::OutlinePoint* points;
  cuda_ops::OutlinePoint* polygon;
  int* ranges;
  int* stack;
  cuda_ops::HoughPSegment* out;
  int* counts;
};

void launch_outlines(const uint8_t* blurred, const uint8_t* discs, int patches, int side, double min_length,
                     int max_points, int capacity, const OutlineBuffers& b, cudaStream_t stream);

}  // namespace vg::cuda_kernels
