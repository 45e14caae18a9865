// The pattern matcher's line-rule kernel (match_ops.h), launched on a
// stream; it does not synchronise.
#pragma once

#include <cuda_runtime.h>

#include "match_ops.h"

namespace vg::cuda_kernels {

// answers[r] = region r's cross and triangles, one thread a region.
void launch_line_rules(const cuda_ops::MatchWork& w, cudaStream_t stream);

}  // namespace vg::cuda_kernels
