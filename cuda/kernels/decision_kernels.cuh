// A tracked frame's decision set up on the device (decision_ops.h), on a
// given stream; it does not synchronise.
#pragma once

#include <cuda_runtime.h>

#include "decision_ops.h"

namespace vg::cuda_kernels {

// One thread: the ring's roughness, its segments and the regions (device pointers).
void launch_tracked_decision(const cuda_ops::TrackedDecisionWork& w, cudaStream_t stream);

}  // namespace vg::cuda_kernels
