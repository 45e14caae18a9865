#include "launch.cuh"
#include "match_kernels.cuh"

namespace vg::cuda_kernels {
namespace {

__global__ void line_rules_kernel(cuda_ops::MatchWork work) {
  const cuda_ops::MatchWork w = cuda_ops::counted(work);
  for (int r = blockIdx.x * blockDim.x + threadIdx.x; r < w.s.regions; r += gridDim.x * blockDim.x)
    cuda_ops::match_region_at(w, r);
}

__global__ void handoff_kernel(cuda_ops::HandoffWork w) {
  const int n = w.max_lines > cuda_ops::kMaxJoinCrossings ? w.max_lines : cuda_ops::kMaxJoinCrossings;
  for (int i = blockIdx.x * blockDim.x + threadIdx.x; i < n; i += gridDim.x * blockDim.x) {
    cuda_ops::handoff_counts_at(w, i);
    if (i < w.max_lines) cuda_ops::handoff_line_at(w, i);
    cuda_ops::handoff_crossing_at(w, i);
  }
}

}  // namespace

void launch_handoff(const cuda_ops::HandoffWork& w, cudaStream_t stream) {
  // A thread an intersection the joiner may keep (and a line): most exit
  // at once, the counts being the device's.
  const int n = w.max_lines > cuda_ops::kMaxJoinCrossings ? w.max_lines : cuda_ops::kMaxJoinCrossings;
  VG_LAUNCH(handoff_kernel, (n + 255) / 256, 256, 0, stream)(w);
}

void launch_line_rules(const cuda_ops::MatchWork& w, cudaStream_t stream) {
  if (w.s.regions <= 0) return;
  // One thread a region: a few dozen at most, each a ring's whole search.
  VG_LAUNCH(line_rules_kernel, (w.s.regions + 31) / 32, 32, 0, stream)(w);
}

}  // namespace vg::cuda_kernels
