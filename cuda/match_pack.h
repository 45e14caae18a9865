// The pattern matcher's line rules' input as the device takes it
// (kernels/match_ops.h's types), without vision's: match_plan.h makes it
// from vg's types, cuda_match.h runs it.
#pragma once

#include <vector>

#include "kernels/match_ops.h"

namespace vg::cuda {

struct MatchPack {
  std::vector<cuda_ops::MatchLine> lines;
  std::vector<cuda_ops::MatchCrossing> crossings;
  std::vector<cuda_ops::MatchRegion> regions;  // ellipse k in slot k, the frame last
  cuda_ops::MatchSettings settings{};
};

}  // namespace vg::cuda
