#include "launch.cuh"
#include "match_kernels.cuh"

namespace vg::cuda_kernels {
namespace {

__global__ void line_rules_kernel(cuda_ops::MatchWork w) {
  for (int r = blockIdx.x * blockDim.x + threadIdx.x; r < w.s.regions; r += gridDim.x * blockDim.x)
    cuda_ops::match_region_at(w, r);
}

}  // namespace

void launch_line_rules(const cuda_ops::MatchWork& w, cudaStream_t stream) {
  if (w.s.regions <= 0) return;
  // One thread a region: a few dozen at most, each a ring's whole search.
  line_rules_kernel<<<(w.s.regions + 31) / 32, 32, 0, stream>>>(w);
}

}  // namespace vg::cuda_kernels
