// What the benchmarks share: the median of repeated timings, in microseconds.
#pragma once

#include <algorithm>
#include <chrono>
#include <vector>

namespace vgbench {

template <class F>
double median_us(int reps, F&& f) {
  std::vector<double> t;
  t.reserve(static_cast<size_t>(reps));
  for (int i = 0; i < reps; ++i) {
    const auto a = std::chrono::steady_clock::now();
    f();
    t.push_back(std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - a).count());
  }
  std::sort(t.begin(), t.end());
  return t[t.size() / 2];
}

}  // namespace vgbench
