// vg::LaneFinder's mask plan (vision/lane_finder.h) as the CUDA lane masks
// take it (cuda_lanes.h). Header only: for code that sees both, the element,
// the tests and the benchmark.
#pragma once

#include "cuda_lanes.h"
#include "vision/lane_finder.h"

namespace vg::cuda {

inline cuda_ops::LaneMaskParams lane_mask_params(const LaneMaskOptions& o) {
  cuda_ops::LaneMaskParams p;
  p.white_s_max = o.white_s_max;
  p.white_v_min = o.white_v_min;
  p.yellow_h_min = o.yellow_h_min;
  p.yellow_h_max = o.yellow_h_max;
  p.yellow_s_min = o.yellow_s_min;
  p.yellow_v_min = o.yellow_v_min;
  p.gradient_min = o.gradient_min;
  p.ridge_min = o.ridge_min;
  p.ridge_reach_px = o.ridge_reach_px;
  return p;
}

// The plan's arrays point into `plan` (continuous Mats): keep it alive until set_plan.
inline LanePlan lane_plan(const LaneMaskPlan& plan, cv::Size frame) {
  CV_Assert(plan.map1.isContinuous() && plan.map2.isContinuous() && plan.map1.type() == CV_16SC2 &&
            plan.map2.type() == CV_16UC1);
  LanePlan p;
  p.frame_width = frame.width;
  p.frame_height = frame.height;
  p.map1 = plan.map1.ptr<int16_t>();
  p.map2 = plan.map2.ptr<uint16_t>();
  p.view_width = plan.birds_eye_size.width;
  p.view_height = plan.birds_eye_size.height;
  p.view_params = lane_mask_params(plan.birds_eye_options);
  if (!plan.near_box.empty()) {
    CV_Assert(plan.near_region.isContinuous());
    p.box_x = plan.near_box.x;
    p.box_y = plan.near_box.y;
    p.box_width = plan.near_box.width;
    p.box_height = plan.near_box.height;
    p.near_width = plan.near_size.width;
    p.near_height = plan.near_size.height;
    p.near_region = plan.near_region.data;
  }
  p.near_params = lane_mask_params(plan.near_options);
  return p;
}

}  // namespace vg::cuda
