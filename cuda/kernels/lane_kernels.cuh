// The lane finder's per-pixel kernels: grid-stride loops over the functions
// of lane_ops.h, each launched on a given stream; none synchronises.
#pragma once

#include <cuda_runtime.h>

#include "lane_ops.h"

namespace vg::cuda_kernels {

// frame (packed, `channels` bytes a pixel) -> the bird's-eye view (dense),
// through the remap tables: map1 two shorts a pixel, map2 one ushort.
void launch_lane_remap(const uint8_t* frame, int frame_stride, int channels, int width, int height,
                       const int16_t* map1, const uint16_t* map2, const int32_t* table, uint8_t* view,
                       int view_width, int view_height, cudaStream_t stream);

// The frame's box (x, y, w, h) sampled to near_width x near_height (dense), nearest.
void launch_lane_near(const uint8_t* frame, int frame_stride, int channels, int box_x, int box_y, int box_w,
                      int box_h, uint8_t* near, int near_width, int near_height, cudaStream_t stream);

// A dense packed image -> its V plane and the colour bits (white, yellow).
void launch_lane_colour(const uint8_t* image, cuda_ops::PackedLayout layout, int width, int height,
                        const int* sdiv, const int* hdiv, cuda_ops::LaneMaskParams params, uint8_t* value,
                        uint8_t* mask, cudaStream_t stream);

// The ridge and gradient bits from the V plane, or'ed into the mask; then
// the mask kept inside `region` (255 inside; nullptr: everywhere); `binary`:
// any bit becomes 255 (vgbinarize mode=lanes's mask).
void launch_lane_ridge_gradient(const uint8_t* value, int width, int height, cuda_ops::LaneMaskParams params,
                                const uint8_t* region, bool binary, uint8_t* mask, cudaStream_t stream);

}  // namespace vg::cuda_kernels
