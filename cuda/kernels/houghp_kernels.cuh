// cv::HoughLinesP on the device (houghp_ops.h), one warp an image, every
// image of a batch in one launch, on a given stream; it does not
// synchronise.
#pragma once

#include <cuda_runtime.h>

#include "houghp_ops.h"

namespace vg::cuda_kernels {

// Scratch for `images` images of the grid's size, each at k * its size:
// mask (bytes) and points (ints) a pixel each, acc houghp_cells(g) ints
// (zeroed here; used only where the votes do not fit the block's shared
// memory); out `capacity` segments an image; counts one int an image
// (houghp_lines' answer: capacity + 1 when there were more).
struct HoughPBuffers {
  const float* table;  // make_houghp_table's
  uint8_t* mask;
  int* points;
  int* acc;
  cuda_ops::HoughPSegment* out;
  int* counts;
};

void launch_houghp(const uint8_t* edges, int images, const cuda_ops::HoughPGrid& g, int capacity,
                   const HoughPBuffers& b, cudaStream_t stream);

// The batched transform's scratch (houghp_lines_batched): order a pixel's
// int, cells and votes kHoughBatch * numangle ints.
struct HoughPBatchBuffers {
  int* order;
  int* cells;
  int* votes;
};

// One image (the frame search's) by one block of 256 threads, the pixels
// voted a batch at once (houghp_lines_batched; warp 0 walks the lines): the
// same lines as launch_houghp's, into b.out and b.counts[0].
void launch_houghp_batched(const uint8_t* edges, const cuda_ops::HoughPGrid& g, int capacity, const HoughPBuffers& b,
                           const HoughPBatchBuffers& s, cudaStream_t stream);

}  // namespace vg::cuda_kernels
