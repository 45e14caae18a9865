// The binarize stage's kernels. Each is a grid-stride loop over the pixels
// calling the per-thread function of binarize_ops.h; all take a stream and
// none synchronises with the host.
#pragma once

#include <cuda_runtime.h>

#include "binarize_ops.h"

namespace vg::cuda_kernels {

// Packed frame (GRAY8 or RGB-family) -> gray, width*height bytes, dense.
void launch_gray(const uint8_t* src, int src_stride, cuda_ops::PackedLayout layout, uint8_t* gray, int width,
                 int height, cudaStream_t stream);

// Gaussian blur of dense `gray` into dense `blurred`, through `rows` (width*height floats).
void launch_blur(const uint8_t* gray, float* rows, uint8_t* blurred, int width, int height,
                 const cuda_ops::GaussianTaps& taps, cudaStream_t stream);

// Adds the histogram of `image` into `hist` (256 bins, zeroed by the caller).
void launch_histogram(const uint8_t* image, int count, unsigned int* hist, cudaStream_t stream);

// One thread: Otsu's level of `hist` into *threshold (device memory).
void launch_otsu(const unsigned int* hist, int count, int* threshold, cudaStream_t stream);

// Block of 256: Otsu3's lower threshold, as the mask's level, into *level.
void launch_otsu3(const unsigned int* hist, bool invert, int* level, cudaStream_t stream);

// mask = 255 where `image` is ink for the level in *threshold (device memory).
void launch_threshold(const uint8_t* image, int count, const int* threshold, bool invert, uint8_t* mask,
                      cudaStream_t stream);

// The adaptive method: the box mean of `image` (through `rows`, width*height
// ints), the histogram of |pixel - mean| over the noise samples into `hist`
// (zeroed by the caller), the offset into *offset (device memory), the mask.
void launch_box_mean(const uint8_t* image, int* rows, uint8_t* mean, int width, int height, int block,
                     cudaStream_t stream);
void launch_noise_histogram(const uint8_t* image, const uint8_t* mean, int width, int height, unsigned int* hist,
                            cudaStream_t stream);
// `floor` (device memory, or null): a search region's, the last whole
// frame's offset (region_offset_params); `keep` (or null): this one's, before
// it is rounded up into `offset`.
void launch_adaptive_offset(const unsigned int* hist, int samples, double least, double noise_factor, double most,
                            const double* floor, double* keep, int* offset, cudaStream_t stream);
void launch_adaptive_threshold(const uint8_t* image, const uint8_t* mean, int count, const int* offset, bool invert,
                               uint8_t* mask, cudaStream_t stream);

}  // namespace vg::cuda_kernels
