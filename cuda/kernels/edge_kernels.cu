#include "edge_kernels.cuh"
#include "launch.cuh"

namespace vg::cuda_kernels {
namespace {

#define VG_EDGE_LOOP(i, count)                                                           \
  for (long i = blockIdx.x * static_cast<long>(blockDim.x) + threadIdx.x; i < (count); \
       i += static_cast<long>(gridDim.x) * blockDim.x)

__global__ void downscale_kernel(const uint8_t* gray, int stride, int factor, uint8_t* small, int width, long count) {
  VG_EDGE_LOOP(i, count) {
    small[i] = cuda_ops::area_mean_at(gray, stride, factor, static_cast<int>(i % width), static_cast<int>(i / width));
  }
}

__global__ void gauss_row_kernel(const uint8_t* small, int* rows, int width, long count) {
  VG_EDGE_LOOP(i, count) {
    rows[i] = cuda_ops::gauss5_row_at(small, width, width, static_cast<int>(i % width), static_cast<int>(i / width));
  }
}

__global__ void gauss_column_kernel(const int* rows, uint8_t* blurred, int width, int height, long count) {
  VG_EDGE_LOOP(i, count) {
    blurred[i] = cuda_ops::gauss5_column_at(rows, width, height, static_cast<int>(i % width), static_cast<int>(i / width));
  }
}

__global__ void sobel_kernel(const uint8_t* blurred, int width, int height, int16_t* dx, int16_t* dy,
                             unsigned int* hist, long count) {
  __shared__ unsigned int local[cuda_ops::kMagnitudeBins];
  for (int b = threadIdx.x; b < cuda_ops::kMagnitudeBins; b += blockDim.x) local[b] = 0;
  __syncthreads();
  VG_EDGE_LOOP(i, count) {
    int16_t gx, gy;
    cuda_ops::sobel_at(blurred, width, height, static_cast<int>(i % width), static_cast<int>(i / width), gx, gy);
    dx[i] = gx;
    dy[i] = gy;
    atomicAdd(&local[cuda_ops::magnitude_bin(gx, gy)], 1u);
  }
  __syncthreads();
  for (int b = threadIdx.x; b < cuda_ops::kMagnitudeBins; b += blockDim.x)
    if (local[b]) atomicAdd(&hist[b], local[b]);
}

__global__ void thresholds_kernel(const unsigned int* hist, int count, double canny_low, double canny_high,
                                  int frame_min_edge, int* thresholds) {
  if (blockIdx.x == 0 && threadIdx.x == 0)
    cuda_ops::frame_canny_thresholds(hist, count, canny_low, canny_high, frame_min_edge, thresholds[0], thresholds[1]);
}

__global__ void peaks_kernel(const int16_t* dx, const int16_t* dy, int width, int height, const int* thresholds,
                             uint8_t* map, long count) {
  const int low = thresholds[0], high = thresholds[1];
  VG_EDGE_LOOP(i, count) {
    map[i] = cuda_ops::canny_peak_at(dx, dy, width, height, static_cast<int>(i % width), static_cast<int>(i / width),
                                     low, high);
  }
}

// One block: sweeps until a sweep changes nothing. The frame search's image
// is at most frame_max_side a side (240 by default), so one block suffices.
__global__ void __launch_bounds__(1024) hysteresis_kernel(uint8_t* map, int width, int height) {
  __shared__ int changed;
  const long count = static_cast<long>(width) * height;
  for (;;) {
    __syncthreads();
    if (threadIdx.x == 0) changed = 0;
    __syncthreads();
    int mine = 0;
    for (long i = threadIdx.x; i < count; i += blockDim.x)
      mine |= cuda_ops::canny_grow_at(map, width, height, static_cast<int>(i % width), static_cast<int>(i / width));
    if (mine) atomicOr(&changed, 1);
    __threadfence_block();
    __syncthreads();
    if (!changed) break;
  }
}

__global__ void edges_kernel(const uint8_t* map, const uint8_t* region, uint8_t* edges, long count) {
  VG_EDGE_LOOP(i, count) {
    edges[i] = map[i] == cuda_ops::kCannyEdge && (!region || region[i]) ? 255 : 0;
  }
}

}  // namespace

void launch_area_downscale(const uint8_t* gray, int stride, int factor, uint8_t* small, int width, int height,
                           cudaStream_t stream) {
  const long count = static_cast<long>(width) * height;
  VG_LAUNCH(downscale_kernel, grid_for(count), kBlock, 0, stream)(gray, stride, factor, small, width, count);
}

void launch_gauss5(const uint8_t* small, int* rows, uint8_t* blurred, int width, int height, cudaStream_t stream) {
  const long count = static_cast<long>(width) * height;
  VG_LAUNCH(gauss_row_kernel, grid_for(count), kBlock, 0, stream)(small, rows, width, count);
  VG_LAUNCH(gauss_column_kernel, grid_for(count), kBlock, 0, stream)(rows, blurred, width, height, count);
}

void launch_sobel_histogram(const uint8_t* blurred, int width, int height, int16_t* dx, int16_t* dy,
                            unsigned int* hist, cudaStream_t stream) {
  const long count = static_cast<long>(width) * height;
  const int grid = grid_for(count) < 64 ? grid_for(count) : 64;  // few blocks: each merges 1024 bins
  VG_LAUNCH(sobel_kernel, grid, kBlock, 0, stream)(blurred, width, height, dx, dy, hist, count);
}

void launch_canny_thresholds(const unsigned int* hist, int count, double canny_low, double canny_high,
                             int frame_min_edge, int* thresholds, cudaStream_t stream) {
  VG_LAUNCH(thresholds_kernel, 1, 1, 0, stream)(hist, count, canny_low, canny_high, frame_min_edge, thresholds);
}

void launch_canny(const int16_t* dx, const int16_t* dy, int width, int height, const int* thresholds, uint8_t* map,
                  const uint8_t* region, uint8_t* edges, cudaStream_t stream) {
  const long count = static_cast<long>(width) * height;
  VG_LAUNCH(peaks_kernel, grid_for(count), kBlock, 0, stream)(dx, dy, width, height, thresholds, map, count);
  VG_LAUNCH(hysteresis_kernel, 1, 1024, 0, stream)(map, width, height);
  VG_LAUNCH(edges_kernel, grid_for(count), kBlock, 0, stream)(map, region, edges, count);
}

}  // namespace vg::cuda_kernels
