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

// A join's input made on the device by a kernel before
// (CudaLineJoiner::launch_on_device), in the joiner's context.
struct JoinInputOnDevice {
  const cuda_ops::JoinSegment* segments = nullptr;  // [room]
  const cuda_ops::JoinRegion* regions = nullptr;    // [settings.regions]
  const int* count = nullptr;                       // the segments there
};

// A frame's join answer where the device left it (CudaJoinedFrame::on_device),
// for a CUDA stage after that reads it there (CudaLineRules::run_joined): no
// CUDA types here, pointers in the joiner's context.
struct JoinedOnDevice {
  const cuda_ops::JoinHeader* header = nullptr;
  const cuda_ops::JoinLine* lines = nullptr;          // [max_lines]
  const cuda_ops::JoinCrossing* crossings = nullptr;  // [cuda_ops::kMaxJoinCrossings]
  int max_lines = 0;   // the frame's segments
  int frame_slot = 0;  // the whole frame's region slot (the ellipses' count)
  void* ready = nullptr;  // a cudaEvent_t that passes when the answer is written
};

}  // namespace vg::cuda
