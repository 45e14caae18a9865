// Per-kernel timing for the CUDA benchmarks: a launch (or a copy) bracketed
// by CUDA events on its stream, the median of `reps` runs, in microseconds.
#pragma once

#include <cuda_runtime.h>

#include <algorithm>
#include <vector>

namespace vgbench {

template <class F>
double kernel_us(cudaStream_t stream, int reps, F&& launch) {
  cudaEvent_t a, b;
  cudaEventCreate(&a);
  cudaEventCreate(&b);
  std::vector<double> t;
  for (int i = 0; i < reps; ++i) {
    cudaEventRecord(a, stream);
    launch();
    cudaEventRecord(b, stream);
    cudaEventSynchronize(b);
    float ms = 0.f;
    cudaEventElapsedTime(&ms, a, b);
    t.push_back(1000.0 * ms);
  }
  cudaEventDestroy(a);
  cudaEventDestroy(b);
  std::sort(t.begin(), t.end());
  return t[t.size() / 2];
}

// A device buffer for the benchmark's own launches.
struct BenchBuffer {
  void* ptr = nullptr;
  explicit BenchBuffer(size_t bytes) { cudaMalloc(&ptr, bytes); }
  ~BenchBuffer() { cudaFree(ptr); }
  template <typename T>
  T* as() const { return static_cast<T*>(ptr); }
};

}  // namespace vgbench
