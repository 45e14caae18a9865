#include "launch.cuh"
#include "refit_kernels.cuh"

namespace vg::cuda_kernels {
namespace {

__global__ void refit_kernel(const uint8_t* mask, int stride, int width, int height, float cx, float cy,
                             const cuda_ops::RefitRayIn* rays, int count, cuda_ops::RefitHitOut* hits) {
  for (int k = blockIdx.x * blockDim.x + threadIdx.x; k < count; k += gridDim.x * blockDim.x)
    hits[k] = cuda_ops::refit_walk_at(mask, stride, width, height, cx, cy, rays[k]);
}

// One thread: the fit through the walks' hits (refit_fit_at).
__global__ void refit_fit_kernel(const cuda_ops::RefitHitOut* hits, int count, float cx, float cy, float width,
                                 float height, float boundary_tolerance, cuda_ops::RefitFitOut* fit) {
  if (blockIdx.x == 0 && threadIdx.x == 0)
    *fit = cuda_ops::refit_fit_at(hits, count, cx, cy, width, height, boundary_tolerance);
}

}  // namespace

void launch_refit_fit(const cuda_ops::RefitHitOut* hits, int count, float cx, float cy, float width, float height,
                      float boundary_tolerance, cuda_ops::RefitFitOut* fit, cudaStream_t stream) {
  VG_LAUNCH(refit_fit_kernel, 1, 1, 0, stream)(hits, count, cx, cy, width, height, boundary_tolerance, fit);
}

void launch_refit_walks(const uint8_t* mask, int stride, int width, int height, float cx, float cy,
                        const cuda_ops::RefitRayIn* rays, int count, cuda_ops::RefitHitOut* hits,
                        cudaStream_t stream) {
  if (count <= 0) return;
  VG_LAUNCH(refit_kernel, grid_for(count), kBlock, 0, stream)(mask, stride, width, height, cx, cy, rays, count, hits);
}

}  // namespace vg::cuda_kernels
