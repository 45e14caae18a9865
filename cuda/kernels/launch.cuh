// Launch geometry shared by the kernels: grid-stride loops of 256 threads a
// block, at most 4096 blocks.
#pragma once

namespace vg::cuda_kernels {

constexpr int kBlock = 256;

inline int grid_for(long count) {
  const long blocks = (count + kBlock - 1) / kBlock;
  return static_cast<int>(blocks < 4096 ? (blocks > 0 ? blocks : 1) : 4096);
}

}  // namespace vg::cuda_kernels
