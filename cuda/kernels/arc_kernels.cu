#include "arc_kernels.cuh"
#include "launch.cuh"

namespace vg::cuda_kernels {
namespace {

#define VG_ARC_LOOP(i, count)                                                            \
  for (long i = blockIdx.x * static_cast<long>(blockDim.x) + threadIdx.x; i < (count); \
       i += static_cast<long>(gridDim.x) * blockDim.x)

__device__ int compare_exchange(int* address, int expected, int desired) {
  return atomicCAS(address, expected, desired);
}

// One thread a root: the components that get arcs get a slot.
__global__ void slots_kernel(const uint8_t* mask, const int* ink, const int* own, const int* touches, int width,
                             int height, float min_points, ArcBuffers b) {
  const long n = static_cast<long>(width) * height;
  VG_ARC_LOOP(i, n) {
    const int r = static_cast<int>(i);
    if (!mask[r] || ink[r] != r || !cuda_ops::arc_component(mask, r, own[r], touches[r], min_points)) continue;
    const int slot = atomicAdd(&b.counts[0], 1);
    if (slot >= b.capacity) continue;
    b.slot_of[r] = slot;
    b.roots[slot] = r;
  }
}

__global__ void reset_kernel(ArcBuffers b) {
  VG_ARC_LOOP(k, static_cast<long>(b.capacity) * cuda_ops::kArcsPerComponent) cuda_ops::arc_reset(b.groups[k]);
}

// One thread a pixel: an outline pixel's terms added to each arc it is on.
__global__ void sums_kernel(const uint8_t* mask, const int* ink, const int* paper, const int* touches, int width,
                            int height, ArcBuffers b) {
  const long n = static_cast<long>(width) * height;
  VG_ARC_LOOP(i, n) {
    if (!mask[i]) continue;
    const int root = ink[i];
    const int slot = b.slot_of[root];
    if (slot < 0) continue;
    const int x = static_cast<int>(i % width), y = static_cast<int>(i / width);
    int papers[4];
    const int count = cuda_ops::outline_papers(mask, paper, touches, width, height, x, y, papers);
    if (count == 0) continue;
    long long terms[cuda_ops::kArcSums];
    cuda_ops::arc_terms(x, y, root % width, root / width, terms);
    for (int q = 0; q < count; ++q) {
      const int k = cuda_ops::arc_of(b.keys, slot, papers[q], compare_exchange);
      if (k < 0) {
        atomicAdd(&b.counts[2], 1);
        continue;
      }
      cuda_ops::ArcGroup& g = b.groups[k];
      atomicAdd(&g.count, 1);
      atomicMin(&g.min_x, x);
      atomicMin(&g.min_y, y);
      atomicMax(&g.max_x, x);
      atomicMax(&g.max_y, y);
      for (int t = 0; t < cuda_ops::kArcSums; ++t)
        atomicAdd(reinterpret_cast<unsigned long long*>(&g.sums[t]), static_cast<unsigned long long>(terms[t]));
    }
  }
}

// One thread an arc: its fit and the ink either side.
__global__ void fit_kernel(const uint8_t* mask, int width, int height, cuda_ops::ArcParams params, ArcBuffers b) {
  const int used = b.counts[0] < b.capacity ? b.counts[0] : b.capacity;
  VG_ARC_LOOP(k, static_cast<long>(used) * cuda_ops::kArcsPerComponent) {
    cuda_ops::ArcGroup& g = b.groups[k];
    g.paper = b.keys[k];
    g.root = b.roots[k / cuda_ops::kArcsPerComponent];
    cuda_ops::arc_fit(g, mask, width, height, params);
  }
}

// One thread a pixel: its deviation from each fitted arc it is on.
__global__ void points_kernel(const uint8_t* mask, const int* ink, const int* paper, const int* touches, int width,
                              int height, ArcBuffers b) {
  const long n = static_cast<long>(width) * height;
  VG_ARC_LOOP(i, n) {
    if (!mask[i]) continue;
    const int slot = b.slot_of[ink[i]];
    if (slot < 0) continue;
    const int x = static_cast<int>(i % width), y = static_cast<int>(i / width);
    int papers[4];
    const int count = cuda_ops::outline_papers(mask, paper, touches, width, height, x, y, papers);
    for (int q = 0; q < count; ++q)
      for (int k = slot * cuda_ops::kArcsPerComponent; k < (slot + 1) * cuda_ops::kArcsPerComponent; ++k) {
        cuda_ops::ArcGroup& g = b.groups[k];
        if (g.paper != papers[q]) continue;
        if (g.valid) {
          const cuda_ops::ArcPoint p = cuda_ops::arc_point(g, x, y);
          atomicMax(&g.max_deviation, p.deviation);
          atomicOr(&g.sectors, 1 << p.sector);
          atomicAdd(reinterpret_cast<unsigned long long*>(&g.squared), static_cast<unsigned long long>(p.squared));
        }
        break;
      }
  }
}

// One thread an arc: the fitted ones appended for the copy back.
__global__ void compact_kernel(ArcBuffers b) {
  const int used = b.counts[0] < b.capacity ? b.counts[0] : b.capacity;
  VG_ARC_LOOP(k, static_cast<long>(used) * cuda_ops::kArcsPerComponent) {
    if (!b.groups[k].valid) continue;
    b.fitted[atomicAdd(&b.counts[1], 1)] = b.groups[k];
  }
}

}  // namespace

void launch_cut_arcs(const uint8_t* mask, const int* ink, const int* paper, const int* own, const int* touches,
                     int width, int height, cuda_ops::ArcParams params, const ArcBuffers& buffers,
                     cudaStream_t stream) {
  const long n = static_cast<long>(width) * height;
  const long groups = static_cast<long>(buffers.capacity) * cuda_ops::kArcsPerComponent;
  VG_LAUNCH(slots_kernel, grid_for(n), kBlock, 0, stream)(mask, ink, own, touches, width, height, params.min_points, buffers);
  VG_LAUNCH(reset_kernel, grid_for(groups), kBlock, 0, stream)(buffers);
  VG_LAUNCH(sums_kernel, grid_for(n), kBlock, 0, stream)(mask, ink, paper, touches, width, height, buffers);
  VG_LAUNCH(fit_kernel, grid_for(groups), kBlock, 0, stream)(mask, width, height, params, buffers);
  VG_LAUNCH(points_kernel, grid_for(n), kBlock, 0, stream)(mask, ink, paper, touches, width, height, buffers);
  VG_LAUNCH(compact_kernel, grid_for(groups), kBlock, 0, stream)(buffers);
}

}  // namespace vg::cuda_kernels
