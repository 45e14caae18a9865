#include "cuda_rings.h"

#include <algorithm>

#include "device_buffer.cuh"
#include "kernels/label_kernels.cuh"
#include "kernels/ring_kernels.cuh"

namespace vg::cuda {

namespace {
constexpr int kCapacity = 4096;
constexpr int kFirstCopy = 256;  // candidates copied back with the count; more need a second copy
}

struct CudaRings::DeviceState {
  cudaStream_t stream = nullptr;
  DeviceBuffer mask, ink, paper, own, touches, filled, candidate_of, candidates, deviation, count;
  // The host's side of the copy back, kept: no allocation a frame.
  std::vector<cuda_ops::RingCandidate> all;
  std::vector<int> deviation_host;
  ~DeviceState() {
    if (stream) cudaStreamDestroy(stream);
  }
};

CudaRings::CudaRings() = default;
CudaRings::~CudaRings() = default;

bool CudaRings::run(const uint8_t* mask, int stride, int width, int height, const cuda_ops::RingCandidateParams& params,
                    float boundary_tolerance, std::vector<cuda_ops::RingCandidate>& accepted, std::string& error,
                    const uint8_t* device_mask) {
  overflowed_ = false;
  accepted.clear();
  if ((!mask && !device_mask) || width <= 0 || height <= 0) {
    error = "empty mask";
    return false;
  }
  if (!start_state(state_, "vgellipsefinder", error)) return false;
  DeviceState& s = *state_;
  const size_t pixels = static_cast<size_t>(width) * height;
  if (!reserve_all({std::pair{&s.mask, device_mask ? 0 : pixels}, std::pair{&s.ink, pixels * sizeof(int)},
                    std::pair{&s.paper, pixels * sizeof(int)}, std::pair{&s.own, pixels * sizeof(int)},
                    std::pair{&s.touches, pixels * sizeof(int)}, std::pair{&s.filled, pixels * 6 * sizeof(double)},
                    std::pair{&s.candidate_of, pixels * sizeof(int)},
                    std::pair{&s.candidates, kCapacity * sizeof(cuda_ops::RingCandidate)},
                    std::pair{&s.deviation, kCapacity * sizeof(int)}, std::pair{&s.count, sizeof(int)}},
                   error))
    return false;
  const uint8_t* m = device_frame(device_mask, mask, stride, width, height, s.mask, s.stream);
  cudaMemsetAsync(s.own.ptr, 0, pixels * sizeof(int), s.stream);
  cudaMemsetAsync(s.touches.ptr, 0, pixels * sizeof(int), s.stream);
  cudaMemsetAsync(s.filled.ptr, 0, pixels * 6 * sizeof(double), s.stream);
  cudaMemsetAsync(s.candidate_of.ptr, 0xff, pixels * sizeof(int), s.stream);  // -1
  cudaMemsetAsync(s.deviation.ptr, 0, kCapacity * sizeof(int), s.stream);
  cudaMemsetAsync(s.count.ptr, 0, sizeof(int), s.stream);
  cuda_kernels::launch_label(m, s.ink.as<int>(), width, height, true, s.stream);
  cuda_kernels::launch_label(m, s.paper.as<int>(), width, height, false, s.stream);
  cuda_kernels::launch_ring_areas(m, s.ink.as<int>(), s.paper.as<int>(), width, height, s.own.as<int>(),
                                  s.touches.as<int>(), s.stream);
  cuda_kernels::launch_ring_fill(m, s.ink.as<int>(), s.paper.as<int>(), s.touches.as<int>(), width, height,
                                 s.filled.as<double>(), s.stream);
  cuda_kernels::launch_ring_candidates(m, s.ink.as<int>(), s.paper.as<int>(), s.own.as<int>(), s.touches.as<int>(),
                                       s.filled.as<double>(), width, height, params,
                                       s.candidates.as<cuda_ops::RingCandidate>(), s.candidate_of.as<int>(),
                                       kCapacity, s.count.as<int>(), s.deviation.as<int>(), s.stream);
  // The count and the first candidates in one wait; a second only when there are more.
  int found = 0;
  std::vector<cuda_ops::RingCandidate>& all = s.all;
  std::vector<int>& deviation = s.deviation_host;
  all.resize(kFirstCopy);
  deviation.resize(kFirstCopy);
  cudaMemcpyAsync(&found, s.count.ptr, sizeof(int), cudaMemcpyDeviceToHost, s.stream);
  cudaMemcpyAsync(all.data(), s.candidates.ptr, kFirstCopy * sizeof(cuda_ops::RingCandidate), cudaMemcpyDeviceToHost,
                  s.stream);
  cudaMemcpyAsync(deviation.data(), s.deviation.ptr, kFirstCopy * sizeof(int), cudaMemcpyDeviceToHost, s.stream);
  if (!finish(s.stream, "ring kernels", error)) return false;
  if (found > kCapacity) {
    overflowed_ = true;
    error = std::to_string(found) + " ring candidates in one frame, more than the device keeps (" +
            std::to_string(kCapacity) + ")";
    return false;
  }
  all.resize(static_cast<size_t>(found));
  deviation.resize(static_cast<size_t>(found));
  if (found > kFirstCopy) {
    const size_t rest = static_cast<size_t>(found - kFirstCopy);
    cudaMemcpyAsync(all.data() + kFirstCopy, s.candidates.as<cuda_ops::RingCandidate>() + kFirstCopy,
                    rest * sizeof(cuda_ops::RingCandidate), cudaMemcpyDeviceToHost, s.stream);
    cudaMemcpyAsync(deviation.data() + kFirstCopy, s.deviation.as<int>() + kFirstCopy, rest * sizeof(int),
                    cudaMemcpyDeviceToHost, s.stream);
    if (!finish(s.stream, "ring download", error)) return false;
  }
  for (size_t k = 0; k < all.size(); ++k)
    if (deviation[k] <= cuda_ops::ring_limit(all[k], boundary_tolerance)) accepted.push_back(all[k]);
  // The threads appended them in any order: their roots give the CPU's.
  std::sort(accepted.begin(), accepted.end(),
            [](const cuda_ops::RingCandidate& a, const cuda_ops::RingCandidate& b) { return a.root < b.root; });
  return true;
}

}  // namespace vg::cuda
