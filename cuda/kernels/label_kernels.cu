#include "launch.cuh"
#include "label_kernels.cuh"

namespace vg::cuda_kernels {
namespace {

struct DeviceExchangeMin {
  __device__ int operator()(int* p, int v) const { return atomicMin(p, v); }
};

__global__ void label_init_kernel(const uint8_t* mask, int* labels, int count, bool ink) {
  for (int i = blockIdx.x * blockDim.x + threadIdx.x; i < count; i += gridDim.x * blockDim.x)
    labels[i] = cuda_ops::label_init(mask, i, ink);
}

__global__ void label_merge_kernel(const uint8_t* mask, int* labels, int width, int height, bool ink) {
  const int count = width * height;
  for (int i = blockIdx.x * blockDim.x + threadIdx.x; i < count; i += gridDim.x * blockDim.x)
    cuda_ops::label_merge_at(labels, mask, width, height, i % width, i / width, ink, DeviceExchangeMin{});
}

__global__ void label_flatten_kernel(int* labels, int count) {
  for (int i = blockIdx.x * blockDim.x + threadIdx.x; i < count; i += gridDim.x * blockDim.x)
    labels[i] = cuda_ops::label_flatten_at(labels, i);
}

__global__ void moments_kernel(const int* labels, int width, int height, double* moments, int* touches_edge) {
  const int count = width * height;
  for (int i = blockIdx.x * blockDim.x + threadIdx.x; i < count; i += gridDim.x * blockDim.x) {
    const int root = labels[i];
    if (root == cuda_ops::kNoLabel) continue;
    const int x = i % width, y = i / width;
    const cuda_ops::PixelTerms t = cuda_ops::pixel_terms(x, y);
    atomic_add_terms(moments + 6L * root, t);
    if (cuda_ops::on_edge(x, y, width, height)) touches_edge[root] = 1;
  }
}

}  // namespace

void launch_label(const uint8_t* mask, int* labels, int width, int height, bool ink, cudaStream_t stream) {
  const int count = width * height;
  const int grid = grid_for(count);
  VG_LAUNCH(label_init_kernel, grid, kBlock, 0, stream)(mask, labels, count, ink);
  VG_LAUNCH(label_merge_kernel, grid, kBlock, 0, stream)(mask, labels, width, height, ink);
  VG_LAUNCH(label_flatten_kernel, grid, kBlock, 0, stream)(labels, count);
}

void launch_moments(const int* labels, int width, int height, double* moments, int* touches_edge,
                    cudaStream_t stream) {
  VG_LAUNCH(moments_kernel, grid_for(static_cast<long>(width) * height), kBlock, 0, stream)(labels, width, height, moments,
                                                                                    touches_edge);
}

}  // namespace vg::cuda_kernels
