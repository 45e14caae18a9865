// The kernels for rings cut by the frame's edge (arc_ops.h per thread), after
// launch_label's two labellings and launch_ring_areas' areas and edge flags.
// All take a stream and none synchronises with the host.
#pragma once

#include <cuda_runtime.h>

#include "arc_ops.h"

namespace vg::cuda_kernels {

// The device buffers the arcs use: `slot_of` width*height ints, set to -1 by
// the caller; `roots` `capacity` ints; `keys` capacity * kArcsPerComponent
// ints, set to kNoKey (-1) by the caller; `groups` as many ArcGroups;
// `fitted` as many; `counts` 3 ints zeroed by the caller (components with
// arcs, fitted arcs, arcs not followed).
struct ArcBuffers {
  int* slot_of;
  int* roots;
  int* keys;
  cuda_ops::ArcGroup* groups;
  cuda_ops::ArcGroup* fitted;
  int* counts;
  int capacity;  // components
};

// Every arc of every ink component that reaches the frame's edge summed,
// fitted and measured; the fitted ones appended to `fitted` (counts[1] of
// them, in any order).
void launch_cut_arcs(const uint8_t* mask, const int* ink, const int* paper, const int* own, const int* touches,
                     int width, int height, cuda_ops::ArcParams params, const ArcBuffers& buffers,
                     cudaStream_t stream);

}  // namespace vg::cuda_kernels
