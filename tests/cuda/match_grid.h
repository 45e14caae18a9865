// The pattern matcher's line-rule kernel (cuda/kernels/match_ops.h) run on
// the CPU over its whole grid (one thread a region, in a shuffled order),
// then unpacked as the device's copy back is (cuda/match_plan.h).
#pragma once

#include "kernels/match_ops.h"
#include "match_plan.h"

#include <opencv2/core.hpp>

#include <algorithm>
#include <memory>
#include <numeric>
#include <random>
#include <vector>

namespace vg::cuda {

inline std::vector<std::vector<Detection>> match_on_grid(const MatchPack& pack, const cv::Mat& gray, std::mt19937& rng) {
  namespace ops = cuda_ops;
  const size_t n = pack.regions.size();
  std::vector<ops::MatchScratch> scratch(n);  // large: on the heap
  std::vector<ops::MatchAnswer> answers(n);
  const ops::MatchWork w{pack.lines.data(), pack.crossings.data(), pack.regions.data(), pack.settings,
                         gray.data, int(gray.step), scratch.data(), answers.data()};
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::shuffle(order.begin(), order.end(), rng);
  for (int r : order) ops::match_region_at(w, r);
  std::vector<std::vector<Detection>> out;
  if (!unpack_match(pack, answers.data(), out)) out.clear();
  return out;
}

}  // namespace vg::cuda
