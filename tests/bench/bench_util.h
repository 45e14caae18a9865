// What the benchmarks share: the median of repeated timings, in microseconds.
#pragma once

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <cstring>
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

// The benchmarks' one option: --reps N (at least 3; `fallback` without it).
inline int reps_from(int argc, char** argv, int fallback = 50) {
  for (int i = 1; i + 1 < argc; ++i)
    if (!std::strcmp(argv[i], "--reps")) return std::max(3, std::atoi(argv[i + 1]));
  return fallback;
}

}  // namespace vgbench
