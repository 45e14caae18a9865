// The frame search's Hough by peaks (hough_ops.h), on a given stream; it
// does not synchronise.
#pragma once

#include <cuda_runtime.h>

#include "hough_ops.h"

namespace vg::cuda_kernels {

// A segment as the threads append it: its line's cell and its place on the
// line (the host sorts by them into the CPU's order).
struct KeyedSegment {
  int cell, run;
  cuda_ops::HoughSegment s;
};

// The votes of `edges` (acc zeroed here), the peaks (at most
// `peak_capacity`, `peak_count` counts them all), their claims on the pixels
// (`owner`, width*height ints), then every peak's segments appended to
// `out` (at most `capacity`; `count` counts them all). Counts zeroed here.
void launch_hough(const uint8_t* edges, const float* table, const cuda_ops::HoughGrid& g, int* acc, int* peaks,
                  int peak_capacity, int* peak_count, unsigned long long* owner, KeyedSegment* out, int capacity,
                  int* count, cudaStream_t stream);

}  // namespace vg::cuda_kernels
