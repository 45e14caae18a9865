// The pattern matcher's line-rule kernel (match_ops.h), launched on a
// stream; it does not synchronise.
#pragma once

#include <cuda_runtime.h>

#include "handoff_ops.h"
#include "match_ops.h"

namespace vg::cuda_kernels {

// The joiner's answer where it lies as the rules' input (handoff_ops.h),
// with the counts on the device for MatchWork::counts.
void launch_handoff(const cuda_ops::HandoffWork& w, cudaStream_t stream);

// answers[r] = region r's cross and triangles, one thread a region.
void launch_line_rules(const cuda_ops::MatchWork& w, cudaStream_t stream);

}  // namespace vg::cuda_kernels
