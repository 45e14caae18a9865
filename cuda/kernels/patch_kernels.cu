#include "launch.cuh"
#include "patch_kernels.cuh"

namespace vg::cuda_kernels {
namespace {

#define VG_PATCH_LOOP(i, count)                                                             \
  for (long i = blockIdx.x * static_cast<long>(blockDim.x) + threadIdx.x; i < (count); \
       i += static_cast<long>(gridDim.x) * blockDim.x)

__global__ void warp_kernel(const uint8_t* gray, int stride, int width, int height, int side, long count,
                            PatchBuffers b) {
  const long n = static_cast<long>(side) * side;
  VG_PATCH_LOOP(idx, count) {
    const long k = idx / n, i = idx % n;
    b.warped[idx] = cuda_ops::warp_affine_at(gray, stride, width, height, b.plans[k].m, static_cast<int>(i % side),
                                             static_cast<int>(i / side), b.table);
  }
}

__global__ void gauss_row_kernel(int side, long count, PatchBuffers b) {
  const long n = static_cast<long>(side) * side;
  VG_PATCH_LOOP(idx, count) {
    const long k = idx / n, i = idx % n;
    b.rows[idx] = cuda_ops::gauss5_row_at(b.warped + k * n, side, side, static_cast<int>(i % side),
                                          static_cast<int>(i / side));
  }
}

__global__ void gauss_column_kernel(int side, long count, PatchBuffers b) {
  const long n = static_cast<long>(side) * side;
  VG_PATCH_LOOP(idx, count) {
    const long k = idx / n, i = idx % n;
    b.blurred[idx] = cuda_ops::gauss5_column_at(b.rows + k * n, side, side, static_cast<int>(i % side),
                                                static_cast<int>(i / side));
  }
}

__global__ void sobel_kernel(int side, long count, bool hough, PatchBuffers b) {
  const long n = static_cast<long>(side) * side;
  VG_PATCH_LOOP(idx, count) {
    const long k = idx / n, i = idx % n;
    int16_t gx, gy;
    cuda_ops::sobel_at(b.blurred + k * n, side, side, static_cast<int>(i % side), static_cast<int>(i / side), gx, gy);
    b.dx[idx] = gx;
    b.dy[idx] = gy;
    if (hough && b.discs[idx]) atomicAdd(&b.hist[k * cuda_ops::kMagnitudeBins + cuda_ops::magnitude_bin(gx, gy)], 1u);
  }
}

__global__ void thresholds_kernel(int patches, double canny_low, double canny_high, PatchBuffers b) {
  VG_PATCH_LOOP(k, patches) {
    cuda_ops::frame_canny_thresholds(b.hist + k * cuda_ops::kMagnitudeBins, b.plans[k].disc_pixels, canny_low,
                                     canny_high, 0, b.thresholds[2 * k], b.thresholds[2 * k + 1]);
  }
}

__global__ void peaks_kernel(int side, long count, PatchBuffers b) {
  const long n = static_cast<long>(side) * side;
  VG_PATCH_LOOP(idx, count) {
    const long k = idx / n, i = idx % n;
    b.map[idx] = cuda_ops::canny_peak_at(b.dx + k * n, b.dy + k * n, side, side, static_cast<int>(i % side),
                                         static_cast<int>(i / side), b.thresholds[2 * k], b.thresholds[2 * k + 1]);
  }
}

// One block a patch: sweeps until a sweep changes nothing.
__global__ void hysteresis_kernel(int side, PatchBuffers b) {
  __shared__ int changed;
  const long n = static_cast<long>(side) * side;
  uint8_t* map = b.map + blockIdx.x * n;
  for (;;) {
    __syncthreads();
    if (threadIdx.x == 0) changed = 0;
    __syncthreads();
    int mine = 0;
    for (long i = threadIdx.x; i < n; i += blockDim.x)
      mine |= cuda_ops::canny_grow_at(map, side, side, static_cast<int>(i % side), static_cast<int>(i / side));
    if (mine) atomicOr(&changed, 1);
    __threadfence_block();
    __syncthreads();
    if (!changed) break;
  }
}

__global__ void edges_kernel(int side, long count, PatchBuffers b) {
  const long n = static_cast<long>(side) * side;
  VG_PATCH_LOOP(idx, count) {
    const long k = idx / n, i = idx % n;
    b.edges[idx] = cuda_ops::patch_edge_at(b.map + k * n, b.discs + k * n, i);
  }
}

__global__ void dilate_kernel(int side, long count, PatchBuffers b) {
  const long n = static_cast<long>(side) * side;
  VG_PATCH_LOOP(idx, count) {
    const long k = idx / n, i = idx % n;
    b.thick[idx] = cuda_ops::dilate3_at(b.edges + k * n, side, side, static_cast<int>(i % side),
                                        static_cast<int>(i / side));
  }
}

#undef VG_PATCH_LOOP

// One block: its radius and plan (thread 0 writes the plan), its disc copied.
__global__ void tracked_plan_kernel(const cuda_ops::RefitFitOut* fit, cuda_ops::TrackedPatchParams params, int side,
                                    const uint8_t* disc_table, const int* disc_counts, cuda_ops::PatchPlan* plan,
                                    uint8_t* disc) {
  const cuda_ops::RefitFitOut e = *fit;
  cuda_ops::PatchPlan p{};
  int radius = 0;
  if (e.ok == 1) {
    radius = cuda_ops::tracked_patch_plan_at(e, params, p);
    radius = radius < 0 ? 0 : (radius > params.half ? params.half : radius);
  } else {
    p.m[0] = 1, p.m[4] = 1;  // the frame's corner: read, not taken
  }
  const long n = static_cast<long>(side) * side;
  const uint8_t* from = disc_table + radius * n;
  for (long i = threadIdx.x; i < n; i += blockDim.x) disc[i] = from[i];
  if (threadIdx.x == 0) {
    p.disc_pixels = disc_counts[radius];
    *plan = p;
  }
}

}  // namespace

void launch_ring_patches(const uint8_t* gray, int stride, int width, int height, int patches, int side,
                         double canny_low, double canny_high, bool hough, bool thicken, const PatchBuffers& b,
                         cudaStream_t stream) {
  if (patches <= 0) return;
  const long count = static_cast<long>(patches) * side * side;
  VG_LAUNCH(warp_kernel, grid_for(count), kBlock, 0, stream)(gray, stride, width, height, side, count, b);
  VG_LAUNCH(gauss_row_kernel, grid_for(count), kBlock, 0, stream)(side, count, b);
  VG_LAUNCH(gauss_column_kernel, grid_for(count), kBlock, 0, stream)(side, count, b);
  VG_LAUNCH(sobel_kernel, grid_for(count), kBlock, 0, stream)(side, count, hough, b);
  if (!hough) return;
  VG_LAUNCH(thresholds_kernel, grid_for(patches), kBlock, 0, stream)(patches, canny_low, canny_high, b);
  VG_LAUNCH(peaks_kernel, grid_for(count), kBlock, 0, stream)(side, count, b);
  VG_LAUNCH(hysteresis_kernel, patches, kBlock, 0, stream)(side, b);
  VG_LAUNCH(edges_kernel, grid_for(count), kBlock, 0, stream)(side, count, b);
  if (thicken) VG_LAUNCH(dilate_kernel, grid_for(count), kBlock, 0, stream)(side, count, b);
}

void launch_tracked_plan(const cuda_ops::RefitFitOut* fit, const cuda_ops::TrackedPatchParams& params, int side,
                         const uint8_t* disc_table, const int* disc_counts, cuda_ops::PatchPlan* plan,
                         uint8_t* disc, cudaStream_t stream) {
  VG_LAUNCH(tracked_plan_kernel, 1, kBlock, 0, stream)(fit, params, side, disc_table, disc_counts, plan, disc);
}

}  // namespace vg::cuda_kernels
