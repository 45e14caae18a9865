#include "outline_kernels.cuh"

#include "launch.cuh"

namespace vg::cuda_kernels {
namespace {

__global__ void outline_kernel(const uint8_t* blurred, const uint8_t* discs, int patches, int side, double min_length,
                               int max_points, int capacity, OutlineBuffers b) {
  const long n = static_cast<long>(side) * side, padded = static_cast<long>(side + 2) * (side + 2);
  for (int k = blockIdx.x * blockDim.x + threadIdx.x; k < patches; k += gridDim.x * blockDim.x)
    b.counts[k] = cuda_ops::outline_segments(
        blurred + k * n, discs + k * n, side, min_length, b.ink + k * n, b.img + k * padded,
        b.points + static_cast<long>(k) * max_points, max_points, b.ranges + 2L * k * cuda_ops::kOutlineMaxContours,
        b.polygon + static_cast<long>(k) * max_points, b.stack + 2L * k * max_points,
        b.out + static_cast<long>(k) * capacity, capacity);
}

}  // namespace

void launch_outlines(const uint8_t* blurred, const uint8_t* discs, int patches, int side, double min_length,
                     int max_points, int capacity, const OutlineBuffers& b, cudaStream_t stream) {
  if (patches <= 0) return;
  VG_LAUNCH(outline_kernel, (patches + 31) / 32, 32, 0, stream)(blurred, discs, patches, side, min_length, max_points,
                                                         capacity, b);
}

}  // namespace vg::cuda_kernels
