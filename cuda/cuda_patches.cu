#include "cuda_patches.h"

#include "device_buffer.cuh"
#include "kernels/patch_kernels.cuh"

#include <cstring>

namespace vg::cuda {

namespace ops = cuda_ops;

struct CudaRingPatches::DeviceState {
  cudaStream_t stream = nullptr;
  DeviceBuffer frame, table, plans, discs, warped, rows, blurred, dx, dy, hist, thresholds, map, edges, thick;
  HostBuffer staging, back;
  Downloads down{back};
  bool table_up = false;
  ~DeviceState() {
    if (stream) cudaStreamDestroy(stream);
  }
};

CudaRingPatches::CudaRingPatches() = default;
CudaRingPatches::~CudaRingPatches() = default;

bool CudaRingPatches::run(const uint8_t* gray, int stride, int width, int height, const uint8_t* device_gray,
                          const std::vector<ops::PatchPlan>& plans, const std::vector<uint8_t>& discs, int side,
                          const RingPatchParams& params, std::vector<uint8_t>& blurred, std::vector<int16_t>& dx,
                          std::vector<int16_t>& dy, std::vector<uint8_t>& edges, std::string& error) {
  const size_t patches = plans.size(), n = static_cast<size_t>(side) * static_cast<size_t>(side), all = patches * n;
  blurred.resize(all);
  dx.resize(all);
  dy.resize(all);
  edges.resize(params.hough ? all : 0);
  if (discs.size() != all || side <= 0) {
    error = "the discs are not the patches' size";
    return false;
  }
  if (!device_gray && (!gray || width <= 0 || height <= 0)) {
    error = "empty frame";
    return false;
  }
  if (!start_state(state_, "vgsegmentfinder", error)) return false;
  if (patches == 0) return true;
  DeviceState& s = *state_;
  const size_t frame_bytes = device_gray ? 0 : static_cast<size_t>(width) * height;
  const size_t plan_bytes = sizeof(ops::PatchPlan) * patches;
  if (!reserve_all({std::pair{&s.frame, frame_bytes}, std::pair{&s.table, sizeof(int32_t) * ops::kRemapTableEntries},
                    std::pair{&s.plans, plan_bytes}, std::pair{&s.discs, all}, std::pair{&s.warped, all},
                    std::pair{&s.rows, all * sizeof(int)}, std::pair{&s.blurred, all},
                    std::pair{&s.dx, all * sizeof(int16_t)}, std::pair{&s.dy, all * sizeof(int16_t)},
                    std::pair{&s.hist, patches * ops::kMagnitudeBins * sizeof(unsigned int)},
                    std::pair{&s.thresholds, patches * 2 * sizeof(int)}, std::pair{&s.map, all},
                    std::pair{&s.edges, all}, std::pair{&s.thick, all}}, error))
    return false;
  if (cudaError_t err = s.staging.reserve(plan_bytes + all); err != cudaSuccess) {
    error = cuda_error("cudaMallocHost", err);
    return false;
  }
  if (!s.table_up) {  // once: the bilinear table
    std::vector<int32_t> table(ops::kRemapTableEntries);
    ops::make_bilinear_table(table.data());
    cudaError_t err = cudaMemcpy(s.table.ptr, table.data(), table.size() * sizeof(int32_t), cudaMemcpyHostToDevice);
    // A copy from pageable memory may return before its DMA lands, and the
    // kernels' non-blocking stream does not wait for the legacy one.
    if (err == cudaSuccess) err = cudaStreamSynchronize(nullptr);
    if (err != cudaSuccess) {
      error = cuda_error("cudaMemcpy", err);
      return false;
    }
    s.table_up = true;
  }
  std::memcpy(s.staging.ptr, plans.data(), plan_bytes);
  std::memcpy(s.staging.as<char>() + plan_bytes, discs.data(), all);
  cudaMemcpyAsync(s.plans.ptr, s.staging.ptr, plan_bytes, cudaMemcpyHostToDevice, s.stream);
  cudaMemcpyAsync(s.discs.ptr, s.staging.as<char>() + plan_bytes, all, cudaMemcpyHostToDevice, s.stream);
  const uint8_t* frame = device_frame(device_gray, gray, stride, width, height, s.frame, s.stream);
  if (params.hough) cudaMemsetAsync(s.hist.ptr, 0, patches * ops::kMagnitudeBins * sizeof(unsigned int), s.stream);
  const cuda_kernels::PatchBuffers b{s.plans.as<ops::PatchPlan>(), s.discs.as<uint8_t>(), s.table.as<int32_t>(),
                                     s.warped.as<uint8_t>(), s.rows.as<int>(), s.blurred.as<uint8_t>(),
                                     s.dx.as<int16_t>(), s.dy.as<int16_t>(), s.hist.as<unsigned int>(),
                                     s.thresholds.as<int>(), s.map.as<uint8_t>(), s.edges.as<uint8_t>(),
                                     s.thick.as<uint8_t>()};
  cuda_kernels::launch_ring_patches(frame, width, width, height, static_cast<int>(patches), side,
                                    params.canny_low, params.canny_high, params.hough, params.thicken, b, s.stream);
  s.down.add(blurred.data(), s.blurred.ptr, all);
  s.down.add(dx.data(), s.dx.ptr, all * sizeof(int16_t));
  s.down.add(dy.data(), s.dy.ptr, all * sizeof(int16_t));
  if (params.hough) s.down.add(edges.data(), params.thicken ? s.thick.ptr : s.edges.ptr, all);
  return s.down.wait(s.stream, "ring patch kernels", error);
}

}  // namespace vg::cuda
