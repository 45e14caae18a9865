// The ring finder's kernels without findContours (ring_ops.h per thread),
// after launch_label's two labellings of the mask. All take a stream and
// none synchronises with the host.
#pragma once

#include <cuda_runtime.h>

#include "ring_ops.h"

namespace vg::cuda_kernels {

// own[c] = component c's pixel count, touches[c] = 1 when it reaches the
// frame's edge (both width*height ints, zeroed by the caller).
void launch_ring_areas(const uint8_t* mask, const int* ink, const int* paper, int width, int height, int* own,
                       int* touches, cudaStream_t stream);

// filled[6c..6c+5] += the raw moments of every pixel of c and of everything
// nested in it (width*height*6 doubles, zeroed by the caller).
void launch_ring_fill(const uint8_t* mask, const int* ink, const int* paper, const int* touches, int width,
                      int height, double* filled, cudaStream_t stream);

// Each root that is a ring candidate appended to `candidates` (slot by
// atomic add on *count, at most capacity kept) and candidate_of[root] its
// slot (width*height ints, set to -1 by the caller); then deviation[slot]
// (capacity ints, zeroed by the caller) = the largest outline deviation.
void launch_ring_candidates(const uint8_t* mask, const int* ink, const int* paper, const int* own,
                            const int* touches, const double* filled, int width, int height,
                            cuda_ops::RingCandidateParams params, cuda_ops::RingCandidate* candidates,
                            int* candidate_of, int capacity, int* count, int* deviation, cudaStream_t stream);

}  // namespace vg::cuda_kernels
