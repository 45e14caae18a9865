// Launch geometry shared by the kernels: grid-stride loops of 256 threads a
// block, at most 4096 blocks.
#pragma once

#include <cuda_runtime.h>

// A kernel's launch: VG_LAUNCH(kernel, grid, block[, shared[, stream]])(args...)
// is kernel<<<grid, block, shared, stream>>>(args...), which the CUDA
// emulator (cuda/emulator, -Dcuda-emulator=true) queues on the stream for
// the CPU instead. VG_DYNAMIC_SHARED(type, name) declares the launch's
// dynamic shared memory, `extern __shared__ type name[]`.
#ifdef VG_CUDA_EMULATOR
#define VG_LAUNCH(kernel, ...) ::vg_emu::launch(kernel, __VA_ARGS__)
#else
#define VG_LAUNCH(kernel, ...) kernel<<<__VA_ARGS__>>>
#define VG_DYNAMIC_SHARED(type, name) extern __shared__ type name[]
#endif

namespace vg::cuda_kernels {

constexpr int kBlock = 256;

inline int grid_for(long count) {
  const long blocks = (count + kBlock - 1) / kBlock;
  return static_cast<int>(blocks < 4096 ? (blocks > 0 ? blocks : 1) : 4096);
}

}  // namespace vg::cuda_kernels
