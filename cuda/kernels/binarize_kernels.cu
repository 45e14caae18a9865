#include "launch.cuh"
#include "binarize_kernels.cuh"

namespace vg::cuda_kernels {
namespace {

__global__ void gray_kernel(const uint8_t* src, int src_stride, cuda_ops::PackedLayout layout, uint8_t* gray,
                            int width, int height) {
  const long count = static_cast<long>(width) * height;
  for (long i = blockIdx.x * static_cast<long>(blockDim.x) + threadIdx.x; i < count;
       i += static_cast<long>(gridDim.x) * blockDim.x)
    gray[i] = cuda_ops::gray_at(src, src_stride, layout, static_cast<int>(i % width), static_cast<int>(i / width));
}

__global__ void blur_row_kernel(const uint8_t* gray, float* rows, int width, int height,
                                cuda_ops::GaussianTaps taps) {
  const long count = static_cast<long>(width) * height;
  for (long i = blockIdx.x * static_cast<long>(blockDim.x) + threadIdx.x; i < count;
       i += static_cast<long>(gridDim.x) * blockDim.x)
    rows[i] = cuda_ops::blur_row_at(gray, width, width, taps, static_cast<int>(i % width), static_cast<int>(i / width));
}

__global__ void blur_column_kernel(const float* rows, uint8_t* blurred, int width, int height,
                                   cuda_ops::GaussianTaps taps) {
  const long count = static_cast<long>(width) * height;
  for (long i = blockIdx.x * static_cast<long>(blockDim.x) + threadIdx.x; i < count;
       i += static_cast<long>(gridDim.x) * blockDim.x)
    blurred[i] = cuda_ops::blur_column_at(rows, width, height, taps, static_cast<int>(i % width),
                                          static_cast<int>(i / width));
}

// Per-block bins in shared memory first, so the global atomics are 256 a block.
__global__ void histogram_kernel(const uint8_t* image, int count, unsigned int* hist) {
  __shared__ unsigned int local[256];
  for (int b = threadIdx.x; b < 256; b += blockDim.x) local[b] = 0;
  __syncthreads();
  for (int i = blockIdx.x * blockDim.x + threadIdx.x; i < count; i += gridDim.x * blockDim.x)
    atomicAdd(&local[image[i]], 1u);
  __syncthreads();
  for (int b = threadIdx.x; b < 256; b += blockDim.x)
    if (local[b]) atomicAdd(&hist[b], local[b]);
}

__global__ void otsu_kernel(const unsigned int* hist, int count, int* threshold) {
  if (blockIdx.x == 0 && threadIdx.x == 0) *threshold = cuda_ops::otsu_threshold(hist, count);
}

// One block of 256 threads: thread t1 scores its lower threshold.
__global__ void otsu3_kernel(const unsigned int* hist, bool invert, int* level) {
  __shared__ double n[257], s[257], best[256];
  if (threadIdx.x == 0) cuda_ops::otsu3_prefix(hist, invert, n, s);
  __syncthreads();
  const int t1 = threadIdx.x;
  if (t1 >= 1 && t1 < 255) best[t1] = cuda_ops::otsu3_best_for(n, s, t1);
  __syncthreads();
  if (threadIdx.x == 0) *level = cuda_ops::otsu3_mask_level(cuda_ops::otsu3_pick(best), invert);
}

__global__ void threshold_kernel(const uint8_t* image, int count, const int* threshold, bool invert, uint8_t* mask) {
  const int t = *threshold;
  for (int i = blockIdx.x * blockDim.x + threadIdx.x; i < count; i += gridDim.x * blockDim.x)
    mask[i] = cuda_ops::threshold_at(image[i], t, invert);
}

__global__ void box_row_kernel(const uint8_t* image, int* rows, int width, int height, int block) {
  const long count = static_cast<long>(width) * height;
  for (long i = blockIdx.x * static_cast<long>(blockDim.x) + threadIdx.x; i < count;
       i += static_cast<long>(gridDim.x) * blockDim.x)
    rows[i] = cuda_ops::box_row_at(image, width, block, static_cast<int>(i % width), static_cast<int>(i / width));
}

__global__ void box_column_kernel(const int* rows, uint8_t* mean, int width, int height, int block) {
  const long count = static_cast<long>(width) * height;
  for (long i = blockIdx.x * static_cast<long>(blockDim.x) + threadIdx.x; i < count;
       i += static_cast<long>(gridDim.x) * blockDim.x)
    mean[i] = cuda_ops::box_column_at(rows, width, height, block, static_cast<int>(i % width),
                                      static_cast<int>(i / width));
}

__global__ void noise_histogram_kernel(const uint8_t* image, const uint8_t* mean, int width, int height,
                                       unsigned int* hist) {
  __shared__ unsigned int local[256];
  for (int b = threadIdx.x; b < 256; b += blockDim.x) local[b] = 0;
  __syncthreads();
  const long count = static_cast<long>(width) * height;
  for (long i = blockIdx.x * static_cast<long>(blockDim.x) + threadIdx.x; i < count;
       i += static_cast<long>(gridDim.x) * blockDim.x) {
    const int x = static_cast<int>(i % width), y = static_cast<int>(i / width);
    if (cuda_ops::noise_sample(x, y)) atomicAdd(&local[cuda_ops::abs_difference(image[i], mean[i])], 1u);
  }
  __syncthreads();
  for (int b = threadIdx.x; b < 256; b += blockDim.x)
    if (local[b]) atomicAdd(&hist[b], local[b]);
}

__global__ void adaptive_offset_kernel(const unsigned int* hist, int samples, double least, double noise_factor,
                                       double most, const double* floor, double* keep, int* offset) {
  if (blockIdx.x == 0 && threadIdx.x == 0) {
    if (floor) cuda_ops::region_offset_params(*floor, least, noise_factor);
    const double value = cuda_ops::adaptive_offset_value(hist, samples, least, noise_factor, most);
    if (keep) *keep = value;
    *offset = cuda_ops::adaptive_offset_level(value);
  }
}

__global__ void adaptive_threshold_kernel(const uint8_t* image, const uint8_t* mean, int count, const int* offset,
                                          bool invert, uint8_t* mask) {
  const int d = *offset;
  for (int i = blockIdx.x * blockDim.x + threadIdx.x; i < count; i += gridDim.x * blockDim.x)
    mask[i] = cuda_ops::adaptive_at(image[i], mean[i], d, invert);
}

}  // namespace

void launch_box_mean(const uint8_t* image, int* rows, uint8_t* mean, int width, int height, int block,
                     cudaStream_t stream) {
  const int grid = grid_for(static_cast<long>(width) * height);
  VG_LAUNCH(box_row_kernel, grid, kBlock, 0, stream)(image, rows, width, height, block);
  VG_LAUNCH(box_column_kernel, grid, kBlock, 0, stream)(rows, mean, width, height, block);
}

void launch_noise_histogram(const uint8_t* image, const uint8_t* mean, int width, int height, unsigned int* hist,
                            cudaStream_t stream) {
  const long count = static_cast<long>(width) * height;
  const int grid = grid_for(count) < 256 ? grid_for(count) : 256;
  VG_LAUNCH(noise_histogram_kernel, grid, kBlock, 0, stream)(image, mean, width, height, hist);
}

void launch_adaptive_offset(const unsigned int* hist, int samples, double least, double noise_factor, double most,
                            const double* floor, double* keep, int* offset, cudaStream_t stream) {
  VG_LAUNCH(adaptive_offset_kernel, 1, 1, 0, stream)(hist, samples, least, noise_factor, most, floor, keep, offset);
}

void launch_adaptive_threshold(const uint8_t* image, const uint8_t* mean, int count, const int* offset, bool invert,
                               uint8_t* mask, cudaStream_t stream) {
  VG_LAUNCH(adaptive_threshold_kernel, grid_for(count), kBlock, 0, stream)(image, mean, count, offset, invert, mask);
}

void launch_gray(const uint8_t* src, int src_stride, cuda_ops::PackedLayout layout, uint8_t* gray, int width,
                 int height, cudaStream_t stream) {
  VG_LAUNCH(gray_kernel, grid_for(static_cast<long>(width) * height), kBlock, 0, stream)(src, src_stride, layout, gray,
                                                                                  width, height);
}

void launch_blur(const uint8_t* gray, float* rows, uint8_t* blurred, int width, int height,
                 const cuda_ops::GaussianTaps& taps, cudaStream_t stream) {
  const int grid = grid_for(static_cast<long>(width) * height);
  VG_LAUNCH(blur_row_kernel, grid, kBlock, 0, stream)(gray, rows, width, height, taps);
  VG_LAUNCH(blur_column_kernel, grid, kBlock, 0, stream)(rows, blurred, width, height, taps);
}

void launch_histogram(const uint8_t* image, int count, unsigned int* hist, cudaStream_t stream) {
  const int grid = grid_for(count) < 256 ? grid_for(count) : 256;
  VG_LAUNCH(histogram_kernel, grid, kBlock, 0, stream)(image, count, hist);
}

void launch_otsu(const unsigned int* hist, int count, int* threshold, cudaStream_t stream) {
  VG_LAUNCH(otsu_kernel, 1, 1, 0, stream)(hist, count, threshold);
}

void launch_otsu3(const unsigned int* hist, bool invert, int* level, cudaStream_t stream) {
  VG_LAUNCH(otsu3_kernel, 1, 256, 0, stream)(hist, invert, level);
}

void launch_threshold(const uint8_t* image, int count, const int* threshold, bool invert, uint8_t* mask,
                      cudaStream_t stream) {
  VG_LAUNCH(threshold_kernel, grid_for(count), kBlock, 0, stream)(image, count, threshold, invert, mask);
}

}  // namespace vg::cuda_kernels
