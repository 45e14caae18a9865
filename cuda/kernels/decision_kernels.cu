#include "decision_kernels.cuh"
#include "launch.cuh"

namespace vg::cuda_kernels {
namespace {

__global__ void tracked_decision_kernel(cuda_ops::TrackedDecisionWork w) {
  if (blockIdx.x == 0 && threadIdx.x == 0) cuda_ops::tracked_decision_at(w);
}

}  // namespace

void launch_tracked_decision(const cuda_ops::TrackedDecisionWork& w, cudaStream_t stream) {
  VG_LAUNCH(tracked_decision_kernel, 1, 1, 0, stream)(w);
}

}  // namespace vg::cuda_kernels
