#include "extent_kernels.cuh"
#include "launch.cuh"

namespace vg::cuda_kernels {
namespace {

#define VG_EXTENT_LOOP(i, count)                                                         \
  for (long i = blockIdx.x * static_cast<long>(blockDim.x) + threadIdx.x; i < (count); \
       i += static_cast<long>(gridDim.x) * blockDim.x)

__global__ void cells_kernel(const uint8_t* mask, int stride, int width, int height, uint8_t* cells) {
  const int cw = cuda_ops::extent_cells(width), ch = cuda_ops::extent_cells(height);
  VG_EXTENT_LOOP(i, static_cast<long>(cw) * ch) {
    cells[i] = cuda_ops::extent_cell(mask, stride, width, height, static_cast<int>(i % cw), static_cast<int>(i / cw));
  }
}

__global__ void reset_kernel(cuda_ops::ExtentBox* boxes, long count) {
  VG_EXTENT_LOOP(i, count) cuda_ops::extent_box_reset(boxes[i]);
}

__global__ void box_kernel(const int* labels, int cw, int ch, cuda_ops::ExtentBox* boxes) {
  VG_EXTENT_LOOP(i, static_cast<long>(cw) * ch) {
    const int root = labels[i];
    if (root == cuda_ops::kNoLabel) continue;
    const int x = static_cast<int>(i % cw), y = static_cast<int>(i / cw);
    atomicMin(&boxes[root].x0, x);
    atomicMin(&boxes[root].y0, y);
    atomicMax(&boxes[root].x1, x);
    atomicMax(&boxes[root].y1, y);
  }
}

__global__ void extent_kernel(const int* labels, int cw, int ch, int width, int height,
                              const cuda_ops::ExtentBox* boxes, int* extent) {
  VG_EXTENT_LOOP(i, static_cast<long>(cw) * ch) {
    if (labels[i] != static_cast<int>(i)) continue;  // roots only
    atomicMax(extent, cuda_ops::region_extent(boxes[i], width, height));
  }
}

}  // namespace

void launch_extent_cells(const uint8_t* mask, int stride, int width, int height, uint8_t* cells,
                         cudaStream_t stream) {
  const long n = static_cast<long>(cuda_ops::extent_cells(width)) * cuda_ops::extent_cells(height);
  VG_LAUNCH(cells_kernel, grid_for(n), kBlock, 0, stream)(mask, stride, width, height, cells);
}

void launch_extent(const int* labels, int width, int height, cuda_ops::ExtentBox* boxes, int* extent,
                   cudaStream_t stream) {
  const int cw = cuda_ops::extent_cells(width), ch = cuda_ops::extent_cells(height);
  const long n = static_cast<long>(cw) * ch;
  VG_LAUNCH(reset_kernel, grid_for(n), kBlock, 0, stream)(boxes, n);
  VG_LAUNCH(box_kernel, grid_for(n), kBlock, 0, stream)(labels, cw, ch, boxes);
  VG_LAUNCH(extent_kernel, grid_for(n), kBlock, 0, stream)(labels, cw, ch, width, height, boxes, extent);
}

}  // namespace vg::cuda_kernels
