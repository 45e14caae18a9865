// The refinement of Hough segments on their images' gradients on the
// device (refine_ops.h), one thread a segment, on a given stream; it does
// not synchronise.
#pragma once

#include <cuda_runtime.h>

#include "houghp_ops.h"
#include "hough_kernels.cuh"
#include "refine_ops.h"

namespace vg::cuda_kernels {

// `images` images of width x height, image k's gradients at k * width *
// height in dx and dy; its segments at k * capacity in `segments`,
// counts[k] of them (an image whose count is below zero or past the
// capacity is skipped: the CPU takes it). Each one's refinement goes into
// the same slot of `out`.
void launch_refine(const int16_t* dx, const int16_t* dy, int width, int height, int images,
                   const cuda_ops::HoughPSegment* segments, const int* counts, int capacity,
                   cuda_ops::RefinedSegment* out, cudaStream_t stream);

// One image's keyed segments (the frame's Hough by peaks), *count of them
// (at most capacity; more: none refined), each refined into the same slot
// of `out`.
void launch_refine_keyed(const int16_t* dx, const int16_t* dy, int width, int height, const KeyedSegment* segments,
                         const int* count, int capacity, cuda_ops::RefinedSegment* out, cudaStream_t stream);

}  // namespace vg::cuda_kernels
