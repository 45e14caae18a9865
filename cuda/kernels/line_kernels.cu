#include "launch.cuh"
#include "line_kernels.cuh"

namespace vg::cuda_kernels {
namespace {

using cuda_ops::JoinWork;

struct DeviceAdd {
  __device__ int operator()(int* p, int v) const { return atomicAdd(p, v); }
};

#define VG_GRID_LOOP(i, count)                                                              \
  for (long i = blockIdx.x * static_cast<long>(blockDim.x) + threadIdx.x; i < (count); \
       i += static_cast<long>(gridDim.x) * blockDim.x)

__global__ void length_kernel(JoinWork w) {
  cuda_ops::join_counted(w);
  VG_GRID_LOOP(i, w.s.segments) cuda_ops::join_length_at(w, static_cast<int>(i));
}

__global__ void rank_kernel(JoinWork w) {
  cuda_ops::join_counted(w);
  VG_GRID_LOOP(i, w.s.segments) cuda_ops::join_rank_at(w, static_cast<int>(i));
}

__global__ void group_kernel(JoinWork w) {
  cuda_ops::join_counted(w);
  VG_GRID_LOOP(r, w.s.regions) cuda_ops::join_group_region(w, static_cast<int>(r));
}

__global__ void merge_refined_kernel(JoinWork w) {
  cuda_ops::join_counted(w);
  VG_GRID_LOOP(r, w.s.regions) cuda_ops::join_merge_region(w, static_cast<int>(r), true);
}

__global__ void edge_setup_kernel(JoinWork w, int pass) {
  cuda_ops::join_counted(w);
  VG_GRID_LOOP(i, w.s.segments) cuda_ops::join_edge_setup_at(w, static_cast<int>(i), pass);
}

__global__ void edge_peak_kernel(JoinWork w) {
  cuda_ops::join_counted(w);
  VG_GRID_LOOP(k, static_cast<long>(w.s.segments) * cuda_ops::kMaxLineSamples) cuda_ops::join_edge_peak_at(w, k);
}

__global__ void refit_kernel(JoinWork w) {
  cuda_ops::join_counted(w);
  VG_GRID_LOOP(i, w.s.segments) cuda_ops::join_refit_at(w, static_cast<int>(i));
}

__global__ void index_kernel(JoinWork w) {
  cuda_ops::join_counted(w);
  VG_GRID_LOOP(i, w.s.segments) cuda_ops::join_index_at(w, static_cast<int>(i), DeviceAdd{});
}

__global__ void crossing_kernel(JoinWork w) {
  cuda_ops::join_counted(w);
  VG_GRID_LOOP(k, static_cast<long>(w.s.segments) * w.s.segments) cuda_ops::join_crossing_at(w, k, DeviceAdd{});
}

#undef VG_GRID_LOOP

}  // namespace

void launch_join(const JoinWork& w, cudaStream_t stream) {
  const long n = w.s.segments;
  if (n == 0) return;
  const long samples = n * cuda_ops::kMaxLineSamples;
  VG_LAUNCH(length_kernel, grid_for(n), kBlock, 0, stream)(w);
  VG_LAUNCH(rank_kernel, grid_for(n), kBlock, 0, stream)(w);
  // One thread a region: a few, each walking its own segments in order.
  VG_LAUNCH(group_kernel, 1, 32, 0, stream)(w);
  if (w.s.refine && w.gray) {
    for (int pass = 0; pass < 2; ++pass) {
      if (pass == 1) VG_LAUNCH(merge_refined_kernel, 1, 32, 0, stream)(w);
      VG_LAUNCH(edge_setup_kernel, grid_for(n), kBlock, 0, stream)(w, pass);
      VG_LAUNCH(edge_peak_kernel, grid_for(samples), kBlock, 0, stream)(w);
      VG_LAUNCH(refit_kernel, grid_for(n), kBlock, 0, stream)(w);
    }
  }
  VG_LAUNCH(index_kernel, grid_for(n), kBlock, 0, stream)(w);
  VG_LAUNCH(crossing_kernel, grid_for(n * n), kBlock, 0, stream)(w);
}

}  // namespace vg::cuda_kernels
