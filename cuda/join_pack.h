// The whole line joiner's input and output as the device takes and gives
// them (kernels/line_ops.h's types), without vision's: line_plan.h makes
// them from and into vg's types, cuda_join.h runs them.
#pragma once

#include <vector>

#include "kernels/line_ops.h"

namespace vg::cuda {

struct JoinPack {
  std::vector<cuda_ops::JoinSegment> segments;
  std::vector<cuda_ops::JoinRegion> regions;  // ellipse k in slot k, the frame last
  cuda_ops::JoinSettings settings{};
  int frame_slot = 0;
};

// The device's answer, as copied back (valid until the next run).
struct JoinBack {
  cuda_ops::JoinHeader header{};
  const int* seg_next = nullptr;                 // [segments]
  const cuda_ops::JoinLine* lines = nullptr;     // [header.lines], by index
  const cuda_ops::JoinCrossing* crossings = nullptr;  // [header.crossings], in any order
};

}  // namespace vg::cuda
