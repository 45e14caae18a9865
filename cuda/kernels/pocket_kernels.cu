#include "launch.cuh"
#include "pocket_kernels.cuh"

namespace vg::cuda_kernels {
namespace {

#define VG_POCKET_LOOP(i, count)                                                         \
  for (long i = blockIdx.x * static_cast<long>(blockDim.x) + threadIdx.x; i < (count); \
       i += static_cast<long>(gridDim.x) * blockDim.x)

__global__ void histogram_kernel(const uint8_t* gray, const uint8_t* mean, int width, int height, unsigned int* hist) {
  __shared__ unsigned int local[256];
  for (int b = threadIdx.x; b < 256; b += blockDim.x) local[b] = 0;
  __syncthreads();
  const int sw = (width + cuda_ops::kPocketSampleStep - 1) / cuda_ops::kPocketSampleStep;
  const long count = cuda_ops::pocket_sample_count(width, height);
  VG_POCKET_LOOP(k, count) {
    const long x = (k % sw) * cuda_ops::kPocketSampleStep, y = (k / sw) * cuda_ops::kPocketSampleStep;
    const int d = static_cast<int>(gray[y * width + x]) - static_cast<int>(mean[y * width + x]);
    atomicAdd(&local[d < 0 ? -d : d], 1u);
  }
  __syncthreads();
  for (int b = threadIdx.x; b < 256; b += blockDim.x)
    if (local[b]) atomicAdd(&hist[b], local[b]);
}

__global__ void offset_kernel(const unsigned int* hist, int samples, double min_offset, double factor, int* offset) {
  if (blockIdx.x == 0 && threadIdx.x == 0) *offset = cuda_ops::pocket_offset(hist, samples, min_offset, factor);
}

__global__ void dark_kernel(const uint8_t* gray, const uint8_t* mean, int width, int height, const int* offset,
                            uint8_t* dark) {
  const int o = *offset;
  const long count = static_cast<long>(width) * height;
  VG_POCKET_LOOP(i, count)
  dark[i] = cuda_ops::fine_bridged_at(gray, mean, width, height, static_cast<int>(i % width),
                                      static_cast<int>(i / width), o);
}

__global__ void spot_grid_kernel(const uint8_t* mean, int width, int height, uint8_t* grid) {
  const int gw = cuda_ops::spot_grid_width(width);
  const long count = static_cast<long>(gw) * cuda_ops::spot_grid_height(height);
  VG_POCKET_LOOP(i, count)
  grid[i] = cuda_ops::spot_grid_at(mean, width, static_cast<int>(i % gw), static_cast<int>(i / gw));
}

__global__ void reset_kernel(cuda_ops::PocketBox* boxes, long count, int* found) {
  if (blockIdx.x == 0 && threadIdx.x == 0) *found = 0;
  VG_POCKET_LOOP(i, count) boxes[i] = cuda_ops::empty_pocket_box();
}

__global__ void box_kernel(const int* labels, int width, int height, cuda_ops::PocketBox* boxes) {
  const long count = static_cast<long>(width) * height;
  VG_POCKET_LOOP(i, count) {
    const int root = labels[i];
    if (root == cuda_ops::kNoLabel || !cuda_ops::may_be_pocket(root, width)) continue;
    const int x = static_cast<int>(i % width), y = static_cast<int>(i / width);
    cuda_ops::PocketBox& b = boxes[root];
    atomicMin(&b.min_x, x);
    atomicMin(&b.min_y, y);
    atomicMax(&b.max_x, x);
    atomicMax(&b.max_y, y);
    atomicAdd(&b.area, 1);
    if (cuda_ops::on_edge(x, y, width, height)) b.touches_edge = 1;
  }
}

__global__ void compact_kernel(const int* labels, long count, const cuda_ops::PocketBox* boxes, int min_side,
                               int max_side, int* pockets, int capacity, int* found) {
  VG_POCKET_LOOP(i, count) {
    // Roots only; those skipped by the box kernel keep an empty box (no pocket).
    if (labels[i] != static_cast<int>(i)) continue;
    const cuda_ops::PocketBox b = boxes[i];
    if (!cuda_ops::is_pocket(b, min_side, max_side)) continue;
    const int slot = atomicAdd(found, 1);
    if (slot >= capacity) continue;
    int* p = pockets + 5 * slot;
    p[0] = b.min_x;
    p[1] = b.min_y;
    p[2] = b.max_x - b.min_x + 1;
    p[3] = b.max_y - b.min_y + 1;
    p[4] = static_cast<int>(i);
  }
}

__global__ void spot_depth_kernel(const uint8_t* grid, int gw, int gh, int16_t* depth, int* count) {
  if (blockIdx.x == 0 && threadIdx.x == 0) *count = 0;
  const long n = static_cast<long>(gw) * gh;
  VG_POCKET_LOOP(i, n)
  depth[i] = static_cast<int16_t>(cuda_ops::spot_depth_at(grid, gw, gh, static_cast<int>(i % gw),
                                                          static_cast<int>(i / gw)));
}

__global__ void spot_kernel(const int16_t* depth, int gw, int gh, int min_depth9, cuda_ops::SpotOut* spots,
                            int capacity, int* count) {
  const long n = static_cast<long>(gw) * gh;
  VG_POCKET_LOOP(i, n) {
    cuda_ops::SpotOut out;
    if (!cuda_ops::spot_at(depth, gw, gh, static_cast<int>(i % gw), static_cast<int>(i / gw), min_depth9, out))
      continue;
    const int slot = atomicAdd(count, 1);
    if (slot < capacity) spots[slot] = out;
  }
}

__global__ void paper_ground_kernel(const uint8_t* grid, int gw, int gh, uint8_t* ground, uint8_t* bright) {
  const long n = static_cast<long>(gw) * gh;
  VG_POCKET_LOOP(i, n) {
    const uint8_t g = cuda_ops::paper_ground_at(grid, gw, gh, static_cast<int>(i % gw), static_cast<int>(i / gw));
    ground[i] = g;
    bright[i] = cuda_ops::paper_above(grid[i], g, cuda_ops::kPaperBright) ? 255 : 0;
  }
}

__global__ void paper_reset_kernel(cuda_ops::PaperStats* stats, long n, int* count) {
  if (blockIdx.x == 0 && threadIdx.x == 0) *count = 0;
  VG_POCKET_LOOP(i, n) stats[i] = cuda_ops::empty_paper_stats();
}

__global__ void paper_stats_kernel(const int* labels, const uint8_t* grid, const uint8_t* ground, int gw, int gh,
                                   cuda_ops::PaperStats* stats) {
  const long n = static_cast<long>(gw) * gh;
  VG_POCKET_LOOP(i, n) {
    const int root = labels[i];
    if (root == cuda_ops::kNoLabel) continue;
    const int x = static_cast<int>(i % gw), y = static_cast<int>(i / gw);
    cuda_ops::PaperStats& s = stats[root];
    atomicAdd(&s.count, 1);
    atomicMin(&s.x0, x);
    atomicMin(&s.y0, y);
    atomicMax(&s.x1, x);
    atomicMax(&s.y1, y);
    atomicMax(&s.peak, static_cast<int>(grid[i]) - static_cast<int>(ground[i]));
    if (cuda_ops::paper_above(grid[i], ground[i], cuda_ops::kPaperPeakBy)) atomicMin(&s.first, static_cast<int>(i));
  }
}

__global__ void paper_compact_kernel(const int* labels, long n, const cuda_ops::PaperStats* stats, int cells_max,
                                     double min_box_area, cuda_ops::PaperBlobOut* blobs, int capacity, int* count) {
  VG_POCKET_LOOP(i, n) {
    if (labels[i] != static_cast<int>(i)) continue;  // roots only
    const cuda_ops::PaperStats s = stats[i];
    if (!cuda_ops::paper_blob_passes(s, cells_max, min_box_area)) continue;
    const int slot = atomicAdd(count, 1);
    if (slot < capacity) blobs[slot] = {s.peak, s.x0, s.y0, s.x1, s.y1, s.first};
  }
}

}  // namespace

void launch_spot_candidates(const uint8_t* grid, int gw, int gh, int16_t* depth, int min_depth9,
                            cuda_ops::SpotOut* spots, int capacity, int* count, cudaStream_t stream) {
  const long n = static_cast<long>(gw) * gh;
  VG_LAUNCH(spot_depth_kernel, grid_for(n), kBlock, 0, stream)(grid, gw, gh, depth, count);
  VG_LAUNCH(spot_kernel, grid_for(n), kBlock, 0, stream)(depth, gw, gh, min_depth9, spots, capacity, count);
}

void launch_paper_ground(const uint8_t* grid, int gw, int gh, uint8_t* ground, uint8_t* bright,
                         cudaStream_t stream) {
  const long n = static_cast<long>(gw) * gh;
  VG_LAUNCH(paper_ground_kernel, grid_for(n), kBlock, 0, stream)(grid, gw, gh, ground, bright);
}

void launch_paper_blobs(const int* labels, const uint8_t* grid, const uint8_t* ground, int gw, int gh,
                        cuda_ops::PaperStats* stats, int cells_max, double min_box_area,
                        cuda_ops::PaperBlobOut* blobs, int capacity, int* count, cudaStream_t stream) {
  const long n = static_cast<long>(gw) * gh;
  VG_LAUNCH(paper_reset_kernel, grid_for(n), kBlock, 0, stream)(stats, n, count);
  VG_LAUNCH(paper_stats_kernel, grid_for(n), kBlock, 0, stream)(labels, grid, ground, gw, gh, stats);
  VG_LAUNCH(paper_compact_kernel, grid_for(n), kBlock, 0, stream)(labels, n, stats, cells_max, min_box_area, blobs,
                                                           capacity, count);
}

void launch_pocket_histogram(const uint8_t* gray, const uint8_t* mean, int width, int height, unsigned int* hist,
                             cudaStream_t stream) {
  const long count = cuda_ops::pocket_sample_count(width, height);
  const int grid = grid_for(count) < 64 ? grid_for(count) : 64;
  VG_LAUNCH(histogram_kernel, grid, kBlock, 0, stream)(gray, mean, width, height, hist);
}

void launch_pocket_offset(const unsigned int* hist, int samples, double min_offset, double factor, int* offset,
                          cudaStream_t stream) {
  VG_LAUNCH(offset_kernel, 1, 1, 0, stream)(hist, samples, min_offset, factor, offset);
}

void launch_fine_dark(const uint8_t* gray, const uint8_t* mean, int width, int height, const int* offset,
                      uint8_t* dark, cudaStream_t stream) {
  const long count = static_cast<long>(width) * height;
  VG_LAUNCH(dark_kernel, grid_for(count), kBlock, 0, stream)(gray, mean, width, height, offset, dark);
}

void launch_spot_grid(const uint8_t* mean, int width, int height, uint8_t* grid, cudaStream_t stream) {
  const long count = static_cast<long>(cuda_ops::spot_grid_width(width)) * cuda_ops::spot_grid_height(height);
  if (count > 0) VG_LAUNCH(spot_grid_kernel, grid_for(count), kBlock, 0, stream)(mean, width, height, grid);
}

void launch_pockets(const int* labels, int width, int height, cuda_ops::PocketBox* boxes, int min_side,
                    int max_side, int* pockets, int capacity, int* count, cudaStream_t stream) {
  const long n = static_cast<long>(width) * height;
  VG_LAUNCH(reset_kernel, grid_for(n), kBlock, 0, stream)(boxes, n, count);
  VG_LAUNCH(box_kernel, grid_for(n), kBlock, 0, stream)(labels, width, height, boxes);
  VG_LAUNCH(compact_kernel, grid_for(n), kBlock, 0, stream)(labels, n, boxes, min_side, max_side, pockets, capacity, count);
}

}  // namespace vg::cuda_kernels
