// The whole line joiner's kernels (line_ops.h), launched in order on one
// stream; they do not synchronise.
#pragma once

#include <cuda_runtime.h>

#include "line_ops.h"

namespace vg::cuda_kernels {

// Every kernel of one frame's join on `w` (device pointers; the header
// zeroed before), from the segments' lengths to the intersections.
void launch_join(const cuda_ops::JoinWork& w, cudaStream_t stream);

}  // namespace vg::cuda_kernels
