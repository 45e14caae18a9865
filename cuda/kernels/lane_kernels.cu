#include "launch.cuh"
#include "lane_kernels.cuh"

namespace vg::cuda_kernels {
namespace {

#define VG_GRID_LOOP(i, count)                                                           \
  for (long i = blockIdx.x * static_cast<long>(blockDim.x) + threadIdx.x; i < (count); \
       i += static_cast<long>(gridDim.x) * blockDim.x)

__global__ void remap_kernel(const uint8_t* frame, int stride, int channels, int width, int height,
                             const int16_t* map1, const uint16_t* map2, const int32_t* table, uint8_t* view,
                             int /*view_width*/, long count) {
  VG_GRID_LOOP(i, count) {
    cuda_ops::remap_linear_at(frame, stride, channels, width, height, map1[2 * i], map1[2 * i + 1], map2[i], table,
                              view + i * channels);
  }
}

__global__ void near_kernel(const uint8_t* frame, int stride, int channels, int box_x, int box_y, int box_w,
                            int box_h, uint8_t* near, int near_width, int near_height) {
  const long count = static_cast<long>(near_width) * near_height;
  VG_GRID_LOOP(i, count) {
    const int x = static_cast<int>(i % near_width), y = static_cast<int>(i / near_width);
    const int sx = box_x + cuda_ops::nearest_source(x, box_w, near_width);
    const int sy = box_y + cuda_ops::nearest_source(y, box_h, near_height);
    const uint8_t* p = frame + static_cast<long>(sy) * stride + static_cast<long>(sx) * channels;
    for (int c = 0; c < channels; ++c) near[i * channels + c] = p[c];
  }
}

__global__ void colour_kernel(const uint8_t* image, cuda_ops::PackedLayout layout, long count, const int* sdiv,
                              const int* hdiv, cuda_ops::LaneMaskParams params, uint8_t* value, uint8_t* mask) {
  VG_GRID_LOOP(i, count) {
    int b, g, r, h, s, v;
    cuda_ops::bgr_of(image + i * layout.channels, layout, b, g, r);
    cuda_ops::bgr_to_hsv(b, g, r, sdiv, hdiv, h, s, v);
    value[i] = static_cast<uint8_t>(v);
    mask[i] = cuda_ops::colour_bits(h, s, v, params);
  }
}

__global__ void ridge_gradient_kernel(const uint8_t* value, int width, int height, cuda_ops::LaneMaskParams params,
                                      const uint8_t* region, bool binary, uint8_t* mask) {
  const long count = static_cast<long>(width) * height;
  VG_GRID_LOOP(i, count) {
    const int x = static_cast<int>(i % width), y = static_cast<int>(i / width);
    uint8_t bits = mask[i] | cuda_ops::ridge_bit(value + static_cast<long>(y) * width, x, width, params) |
                   cuda_ops::gradient_bit(value, width, width, height, x, y, params);
    if (region && !region[i]) bits = 0;
    mask[i] = binary && bits ? 255 : bits;
  }
}

}  // namespace

void launch_lane_remap(const uint8_t* frame, int frame_stride, int channels, int width, int height,
                       const int16_t* map1, const uint16_t* map2, const int32_t* table, uint8_t* view,
                       int view_width, int view_height, cudaStream_t stream) {
  const long count = static_cast<long>(view_width) * view_height;
  VG_LAUNCH(remap_kernel, grid_for(count), kBlock, 0, stream)(frame, frame_stride, channels, width, height, map1, map2,
                                                      table, view, view_width, count);
}

void launch_lane_near(const uint8_t* frame, int frame_stride, int channels, int box_x, int box_y, int box_w,
                      int box_h, uint8_t* near, int near_width, int near_height, cudaStream_t stream) {
  VG_LAUNCH(near_kernel, grid_for(static_cast<long>(near_width) * near_height), kBlock, 0, stream)(
      frame, frame_stride, channels, box_x, box_y, box_w, box_h, near, near_width, near_height);
}

void launch_lane_colour(const uint8_t* image, cuda_ops::PackedLayout layout, int width, int height,
                        const int* sdiv, const int* hdiv, cuda_ops::LaneMaskParams params, uint8_t* value,
                        uint8_t* mask, cudaStream_t stream) {
  const long count = static_cast<long>(width) * height;
  VG_LAUNCH(colour_kernel, grid_for(count), kBlock, 0, stream)(image, layout, count, sdiv, hdiv, params, value, mask);
}

void launch_lane_ridge_gradient(const uint8_t* value, int width, int height, cuda_ops::LaneMaskParams params,
                                const uint8_t* region, bool binary, uint8_t* mask, cudaStream_t stream) {
  VG_LAUNCH(ridge_gradient_kernel, grid_for(static_cast<long>(width) * height), kBlock, 0, stream)(
      value, width, height, params, region, binary, mask);
}

}  // namespace vg::cuda_kernels
