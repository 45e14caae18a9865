// Shared by the grid tests of the kernels that label a mask
// (cuda/kernels/label_ops.h): the three labelling kernels' per-thread
// functions run on the CPU over the whole grid, in a given thread order (a
// GPU may run them in any), with a host stand-in for atomicMin.
#pragma once

#include "kernels/label_ops.h"

#include <opencv2/core.hpp>

#include <algorithm>
#include <cstdint>
#include <numeric>
#include <random>
#include <vector>

namespace vg::test {

inline int host_exchange_min(int* p, int v) {
  const int old = *p;
  if (v < old) *p = v;
  return old;
}

// 0..n-1 in scan order, or shuffled by `seed` (0: scan order).
inline std::vector<int> thread_order(int n, uint32_t seed) {
  std::vector<int> order(static_cast<size_t>(n));
  std::iota(order.begin(), order.end(), 0);
  if (seed) std::shuffle(order.begin(), order.end(), std::mt19937(seed));
  return order;
}

// Each pixel's label (its component's first pixel) after init, merge and
// flatten, the merge and flatten threads in `order`.
inline std::vector<int> grid_labels(const cv::Mat& mask, bool ink, const std::vector<int>& order) {
  const int w = mask.cols, h = mask.rows, n = w * h;
  std::vector<int> labels(static_cast<size_t>(n)), flat(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) labels[size_t(i)] = cuda_ops::label_init(mask.data, i, ink);
  for (int i : order)
    cuda_ops::label_merge_at(labels.data(), mask.data, w, h, i % w, i / w, ink, host_exchange_min);
  for (int i : order) flat[size_t(i)] = cuda_ops::label_flatten_at(labels.data(), i);
  return flat;
}

}  // namespace vg::test
