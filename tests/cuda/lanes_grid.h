// The lane kernels' per-thread functions run over a whole frame on the CPU,
// in the order the kernels run them: shared by the grid test and the device
// test (which compares the GPU's masks with these).
#pragma once

#include "kernels/lane_ops.h"
#include "lane_plan.h"
#include "road/road.h"

#include <opencv2/core.hpp>

#include <cstring>

namespace vgtest {

inline vg::LaneFinder lane_finder_for(const vgroad::RoadScene& scene, vg::LaneFinderOptions options = {}) {
  return vg::LaneFinder(vg::warp_from_camera(scene.size, scene.camera, 5, 30, scene.lane_width_m), options);
}

// A road with everything on it: a bend, yellow and white paint, wear, shadows,
// a car, a change of pavement.
inline vgroad::RoadScene busy_road() {
  vgroad::RoadScene s;
  s.radius_m = -400;
  s.offset_m = 0.3;
  s.wear = 0.2f;
  s.tree_shadows = true;
  s.car_ahead = true;
  s.pavement_change = true;
  s.seed = 5;
  return s;
}

inline vg::cuda_ops::LaneMaskParams lane_params(const vg::LaneMaskOptions& o) { return vg::cuda::lane_mask_params(o); }

// The mask of a packed BGR-family image (pass 1: HSV and colour bits, V kept;
// pass 2: ridge and gradient from V), as the kernels make it.
inline cv::Mat grid_lane_mask(const cv::Mat& image, vg::cuda_ops::PackedLayout layout,
                              const vg::cuda_ops::LaneMaskParams& p) {
  using namespace vg::cuda_ops;
  HsvTables t;
  make_hsv_tables(t);
  cv::Mat value(image.size(), CV_8U), mask(image.size(), CV_8U);
  for (int y = 0; y < image.rows; ++y)
    for (int x = 0; x < image.cols; ++x) {
      int b, g, r, h, s, v;
      bgr_of(image.ptr<uint8_t>(y) + x * layout.channels, layout, b, g, r);
      bgr_to_hsv(b, g, r, t.sdiv, t.hdiv, h, s, v);
      value.at<uint8_t>(y, x) = static_cast<uint8_t>(v);
      mask.at<uint8_t>(y, x) = colour_bits(h, s, v, p);
    }
  for (int y = 0; y < image.rows; ++y)
    for (int x = 0; x < image.cols; ++x)
      mask.at<uint8_t>(y, x) |= ridge_bit(value.ptr<uint8_t>(y), x, value.cols, p) |
                                gradient_bit(value.data, static_cast<int>(value.step), value.cols, value.rows, x, y, p);
  return mask;
}

// The finder's two masks for one packed frame, through the per-thread functions.
inline void grid_lane_masks(const vg::LaneMaskPlan& plan, const cv::Mat& frame, vg::cuda_ops::PackedLayout layout,
                            cv::Mat& birds_eye_mask, cv::Mat& near_mask) {
  using namespace vg::cuda_ops;
  static int32_t table[kRemapTableEntries];
  make_bilinear_table(table);
  cv::Mat view(plan.birds_eye_size, CV_8UC(layout.channels));
  for (int y = 0; y < view.rows; ++y)
    for (int x = 0; x < view.cols; ++x) {
      const cv::Vec2s xy = plan.map1.at<cv::Vec2s>(y, x);
      remap_linear_at(frame.data, static_cast<int>(frame.step), layout.channels, frame.cols, frame.rows, xy[0], xy[1],
                      plan.map2.at<uint16_t>(y, x), table, view.ptr<uint8_t>(y) + x * layout.channels);
    }
  birds_eye_mask = grid_lane_mask(view, layout, lane_params(plan.birds_eye_options));
  if (plan.near_box.empty()) {
    near_mask.release();
    return;
  }
  cv::Mat near(plan.near_size, CV_8UC(layout.channels));
  for (int y = 0; y < near.rows; ++y)
    for (int x = 0; x < near.cols; ++x) {
      const int sx = plan.near_box.x + nearest_source(x, plan.near_box.width, plan.near_size.width);
      const int sy = plan.near_box.y + nearest_source(y, plan.near_box.height, plan.near_size.height);
      std::memcpy(near.ptr<uint8_t>(y) + x * layout.channels, frame.ptr<uint8_t>(sy) + sx * layout.channels,
                  layout.channels);
    }
  near_mask = grid_lane_mask(near, layout, lane_params(plan.near_options)) & plan.near_region;
}

}  // namespace vgtest
