#include "launch.cuh"
#include "refine_kernels.cuh"

namespace vg::cuda_kernels {
namespace {

__global__ void refine_kernel(const int16_t* dx, const int16_t* dy, int width, int height, int images,
                              const cuda_ops::HoughPSegment* segments, const int* counts, int capacity,
                              cuda_ops::RefinedSegment* out) {
  const long n = static_cast<long>(width) * height, slots = static_cast<long>(images) * capacity;
  for (long i = blockIdx.x * static_cast<long>(blockDim.x) + threadIdx.x; i < slots;
       i += static_cast<long>(gridDim.x) * blockDim.x) {
    const int k = static_cast<int>(i / capacity), j = static_cast<int>(i % capacity);
    if (counts[k] < 0 || counts[k] > capacity || j >= counts[k]) continue;
    const cuda_ops::Gradients g{dx + k * n, dy + k * n, width, width, height};
    const cuda_ops::HoughPSegment& s = segments[i];
    out[i] = cuda_ops::refine_segment(g, s.x0, s.y0, s.x1, s.y1);
  }
}

__global__ void refine_keyed_kernel(const int16_t* dx, const int16_t* dy, int width, int height,
                                    const KeyedSegment* segments, const int* count, int capacity,
                                    cuda_ops::RefinedSegment* out) {
  const int found = *count;
  if (found > capacity) return;
  const cuda_ops::Gradients g{dx, dy, width, width, height};
  for (int i = blockIdx.x * blockDim.x + threadIdx.x; i < found; i += gridDim.x * blockDim.x) {
    const cuda_ops::HoughSegment& s = segments[i].s;
    out[i] = cuda_ops::refine_segment(g, s.x0, s.y0, s.x1, s.y1);
  }
}

}  // namespace

void launch_refine(const int16_t* dx, const int16_t* dy, int width, int height, int images,
                   const cuda_ops::HoughPSegment* segments, const int* counts, int capacity,
                   cuda_ops::RefinedSegment* out, cudaStream_t stream) {
  const long slots = static_cast<long>(images) * capacity;
  if (slots <= 0) return;
  VG_LAUNCH(refine_kernel, grid_for(slots), kBlock, 0, stream)(dx, dy, width, height, images, segments, counts, capacity,
                                                        out);
}

void launch_refine_keyed(const int16_t* dx, const int16_t* dy, int width, int height, const KeyedSegment* segments,
                         const int* count, int capacity, cuda_ops::RefinedSegment* out, cudaStream_t stream) {
  if (capacity <= 0) return;
  VG_LAUNCH(refine_keyed_kernel, grid_for(capacity), kBlock, 0, stream)(dx, dy, width, height, segments, count, capacity,
                                                                 out);
}

}  // namespace vg::cuda_kernels
