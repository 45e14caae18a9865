#include "hough_kernels.cuh"
#include "launch.cuh"

namespace vg::cuda_kernels {
namespace {

__global__ void vote_kernel(const uint8_t* edges, const float* table, cuda_ops::HoughGrid g, int* acc) {
  const long count = static_cast<long>(g.width) * g.height * cuda_ops::kHoughAngles;
  for (long k = blockIdx.x * static_cast<long>(blockDim.x) + threadIdx.x; k < count;
       k += static_cast<long>(gridDim.x) * blockDim.x) {
    const long i = k / cuda_ops::kHoughAngles;
    if (!edges[i]) continue;
    const int n = static_cast<int>(k % cuda_ops::kHoughAngles);
    const int x = static_cast<int>(i % g.width), y = static_cast<int>(i / g.width);
    atomicAdd(&acc[n * g.numrho + cuda_ops::hough_rho(table, g, x, y, n)], 1);
  }
}

__global__ void peaks_kernel(cuda_ops::HoughGrid g, const int* acc, int* peaks, int capacity, int* count) {
  const long cells = static_cast<long>(cuda_ops::kHoughAngles) * g.numrho;
  for (long cell = blockIdx.x * static_cast<long>(blockDim.x) + threadIdx.x; cell < cells;
       cell += static_cast<long>(gridDim.x) * blockDim.x) {
    const int n = static_cast<int>(cell / g.numrho), r = static_cast<int>(cell % g.numrho);
    if (!cuda_ops::hough_peak_at(acc, g, n, r)) continue;
    const int slot = atomicAdd(count, 1);
    if (slot < capacity) peaks[slot] = static_cast<int>(cell);
  }
}

__global__ void claim_kernel(const uint8_t* edges, const float* table, cuda_ops::HoughGrid g, const int* acc,
                             const int* peaks, const int* count, int capacity, unsigned long long* owner) {
  const int n_peaks = *count < capacity ? *count : capacity;
  for (int k = blockIdx.x * blockDim.x + threadIdx.x; k < n_peaks; k += gridDim.x * blockDim.x) {
    const int cell = peaks[k], n = cell / g.numrho, r = cell % g.numrho;
    cuda_ops::hough_claim(edges, table, g, n, r, cuda_ops::hough_key(g, n, r, acc[cell]), owner,
                          [](unsigned long long* p, unsigned long long v) { atomicMax(p, v); });
  }
}

__global__ void walk_kernel(const uint8_t* edges, const float* table, cuda_ops::HoughGrid g, const int* acc,
                            const int* peaks, const int* count, int capacity, const unsigned long long* owner,
                            KeyedSegment* out,
                            int out_capacity, int* out_count) {
  const int n_peaks = *count < capacity ? *count : capacity;
  for (int k = blockIdx.x * blockDim.x + threadIdx.x; k < n_peaks; k += gridDim.x * blockDim.x) {
    const int cell = peaks[k], n = cell / g.numrho, r = cell % g.numrho;
    int run = 0;
    cuda_ops::hough_walk(edges, table, g, n, r, cuda_ops::hough_key(g, n, r, acc[cell]), owner,
                         [&](const cuda_ops::HoughSegment& s) {
                           const int slot = atomicAdd(out_count, 1);
                           if (slot < out_capacity) out[slot] = KeyedSegment{cell, run, s};
                           ++run;
                           return true;
                         });
  }
}

}  // namespace

void launch_hough(const uint8_t* edges, const float* table, const cuda_ops::HoughGrid& g, int* acc, int* peaks,
                  int peak_capacity, int* peak_count, unsigned long long* owner, KeyedSegment* out, int capacity,
                  int* count, cudaStream_t stream) {
  cudaMemsetAsync(acc, 0, sizeof(int) * static_cast<size_t>(cuda_ops::kHoughAngles) * g.numrho, stream);
  cudaMemsetAsync(owner, 0, sizeof(unsigned long long) * static_cast<size_t>(g.width) * g.height, stream);  // no line
  cudaMemsetAsync(peak_count, 0, sizeof(int), stream);
  cudaMemsetAsync(count, 0, sizeof(int), stream);
  const long votes = static_cast<long>(g.width) * g.height * cuda_ops::kHoughAngles;
  const long cells = static_cast<long>(cuda_ops::kHoughAngles) * g.numrho;
  VG_LAUNCH(vote_kernel, grid_for(votes), kBlock, 0, stream)(edges, table, g, acc);
  VG_LAUNCH(peaks_kernel, grid_for(cells), kBlock, 0, stream)(g, acc, peaks, peak_capacity, peak_count);
  VG_LAUNCH(claim_kernel, grid_for(peak_capacity), kBlock, 0, stream)(edges, table, g, acc, peaks, peak_count, peak_capacity,
                                                                owner);
  VG_LAUNCH(walk_kernel, grid_for(peak_capacity), kBlock, 0, stream)(edges, table, g, acc, peaks, peak_count, peak_capacity,
                                                               owner, out, capacity, count);
}

}  // namespace vg::cuda_kernels
