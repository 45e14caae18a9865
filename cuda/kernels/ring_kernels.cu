#include "launch.cuh"
#include "label_kernels.cuh"
#include "ring_kernels.cuh"

namespace vg::cuda_kernels {
namespace {

#define VG_RING_LOOP(i, count)                                                           \
  for (long i = blockIdx.x * static_cast<long>(blockDim.x) + threadIdx.x; i < (count); \
       i += static_cast<long>(gridDim.x) * blockDim.x)

__global__ void areas_kernel(const uint8_t* mask, const int* ink, const int* paper, int width, int height, int* own,
                             int* touches) {
  const long count = static_cast<long>(width) * height;
  VG_RING_LOOP(i, count) {
    const int c = cuda_ops::component_at(mask, ink, paper, i);
    atomicAdd(&own[c], 1);
    if (cuda_ops::on_edge(static_cast<int>(i % width), static_cast<int>(i / width), width, height)) touches[c] = 1;
  }
}

__global__ void fill_kernel(const uint8_t* mask, const int* ink, const int* paper, const int* touches, int width,
                            int height, double* filled) {
  const long count = static_cast<long>(width) * height;
  VG_RING_LOOP(i, count) {
    const cuda_ops::PixelTerms t = cuda_ops::pixel_terms(static_cast<int>(i % width), static_cast<int>(i / width));
    cuda_ops::fill_walk(mask, ink, paper, touches, width, i,
                        [&](int root) { atomic_add_terms(filled + 6L * root, t); });
  }
}

__global__ void candidate_kernel(const uint8_t* mask, const int* ink, const int* paper, const int* own,
                                 const int* touches, const double* filled, int width, int height,
                                 cuda_ops::RingCandidateParams params, cuda_ops::RingCandidate* candidates,
                                 int* candidate_of, int capacity, int* count) {
  const long n = static_cast<long>(width) * height;
  VG_RING_LOOP(i, n) {
    const int r = static_cast<int>(i);
    if (cuda_ops::component_at(mask, ink, paper, i) != r) continue;  // roots only
    cuda_ops::RingCandidate c;
    if (!cuda_ops::ring_candidate(filled + 6L * r, own[r], mask[r] == 0, touches[r] != 0, params, c)) continue;
    c.root = r;
    c.around = cuda_ops::around(mask, ink, paper, touches, width, r);
    const int slot = atomicAdd(count, 1);
    if (slot >= capacity) continue;
    candidates[slot] = c;
    candidate_of[r] = slot;
  }
}

__global__ void outline_kernel(const uint8_t* mask, const int* ink, const int* paper, const int* touches, int width,
                               int height, const cuda_ops::RingCandidate* candidates, const int* candidate_of,
                               int* deviation) {
  const long n = static_cast<long>(width) * height;
  VG_RING_LOOP(i, n) {
    const int k = candidate_of[cuda_ops::component_at(mask, ink, paper, i)];
    if (k < 0) continue;
    const cuda_ops::RingCandidate& c = candidates[k];
    const int x = static_cast<int>(i % width), y = static_cast<int>(i / width);
    if (!cuda_ops::on_outline(mask, ink, paper, touches, width, height, x, y, c.around)) continue;
    atomicMax(&deviation[k], cuda_ops::outline_deviation(c, x, y));
  }
}

}  // namespace

void launch_ring_areas(const uint8_t* mask, const int* ink, const int* paper, int width, int height, int* own,
                       int* touches, cudaStream_t stream) {
  VG_LAUNCH(areas_kernel, grid_for(static_cast<long>(width) * height), kBlock, 0, stream)(mask, ink, paper, width, height,
                                                                                  own, touches);
}

void launch_ring_fill(const uint8_t* mask, const int* ink, const int* paper, const int* touches, int width,
                      int height, double* filled, cudaStream_t stream) {
  VG_LAUNCH(fill_kernel, grid_for(static_cast<long>(width) * height), kBlock, 0, stream)(mask, ink, paper, touches, width,
                                                                                 height, filled);
}

void launch_ring_candidates(const uint8_t* mask, const int* ink, const int* paper, const int* own,
                            const int* touches, const double* filled, int width, int height,
                            cuda_ops::RingCandidateParams params, cuda_ops::RingCandidate* candidates,
                            int* candidate_of, int capacity, int* count, int* deviation, cudaStream_t stream) {
  const long n = static_cast<long>(width) * height;
  VG_LAUNCH(candidate_kernel, grid_for(n), kBlock, 0, stream)(mask, ink, paper, own, touches, filled, width, height, params,
                                                       candidates, candidate_of, capacity, count);
  VG_LAUNCH(outline_kernel, grid_for(n), kBlock, 0, stream)(mask, ink, paper, touches, width, height, candidates,
                                                     candidate_of, deviation);
}

}  // namespace vg::cuda_kernels
