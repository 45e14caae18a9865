// LaneFinder: the ego lane's two lines in a car's forward camera, frame after
// frame. Plain C++ and OpenCV: no GStreamer.
//
// Per frame: paint masks (lane_mask.h); Hough segments in the warp's source
// quadrilateral split into left and right by slope, near-horizontal ones
// dropped, and fitted to straight near-field lines; the frame warped to a
// bird's-eye view (lane_warp.h); a sliding-window search for each line there,
// seeded from the last good fit (else from the near-field line, else a column
// histogram); second-order fits; plausibility (lane width, parallelism);
// an exponential average of the fits over frames; the last good lane held for
// a few frames when a frame has none, flagged `held`. No paint found: no lane.
#pragma once

#include "lane_mask.h"
#include "lane_types.h"
#include "lane_warp.h"

#include <optional>

namespace vg {

struct LaneFinderOptions {
  LaneMaskOptions mask;
  // The ridge mask in the bird's-eye view (see LaneMaskOptions), with its
  // reach set from the warp's scale; the near-field Hough uses colour only.
  int ridge_min = 30;
  double ridge_reach_m = 0.3;

  // Near-field Hough segments, on the mask at half resolution.
  int hough_threshold = 12;      // votes
  int hough_min_length_px = 10;  // half-resolution pixels
  int hough_max_gap_px = 6;
  float min_abs_slope = 0.35f;   // |dy/dx| below this: near-horizontal, dropped

  // Sliding-window search in the bird's-eye view.
  int windows = 10;
  int window_margin_px = 24;     // half width of a window
  int min_window_pixels = 10;    // fewer: the window follows the line's course instead
  int min_line_pixels = 60;      // fewer in all the windows: the line is not found

  // Plausibility, in metres.
  double lane_width_m = 3.7;
  double min_lane_width_m = 2.6;
  double max_lane_width_m = 5.0;
  double max_width_change_m = 1.2;  // between the near and the far edge of the view: parallelism
  // A line with under this share of the other's paint pixels, or of its
  // stretch of rows, takes the other's shape (parallel), placed on its own
  // paint. 0 = each line its own fit.
  double weak_line_ratio = 0.35;

  // Over frames.
  double smoothing = 0.35;  // weight of the new fit in the exponential average; 1 = none
  int hold_frames = 5;      // frames the last good lane is held when none is found

  // Classification.
  float solid_min_painted = 0.65f;  // painted fraction at least this: solid, else dashed
  float yellow_min_fraction = 0.3f; // fraction of a line's paint pixels that are yellow

  // Curvature and steering.
  double straight_radius_m = 5000;  // a larger radius is reported as straight (no radius)
  double hint_radius_m = 800;       // tighter bends than this give a left or right hint
  double hint_offset_m = 0.6;       // or an offset larger than this, back towards the centre
};

// The per-pixel work of one frame, fixed by the warp and the options: what a
// GPU (cuda/cuda_lanes.h) needs to make the two masks LaneFinder::find makes.
struct LaneMaskPlan {
  // The bird's-eye view: cv::remap of the frame with these fixed-point tables
  // (CV_16SC2 and CV_16UC1, cv::convertMaps), INTER_LINEAR, black outside;
  // then make_lane_mask with birds_eye_options.
  cv::Mat map1, map2;
  cv::Size birds_eye_size;
  LaneMaskOptions birds_eye_options;
  // The near field: the frame's `near_box` resized to `near_size` with
  // INTER_NEAREST, make_lane_mask with near_options, kept inside
  // `near_region` (CV_8U, 255 inside the warp's source quad). Empty box: none.
  cv::Rect near_box;
  cv::Size near_size;
  cv::Mat near_region;
  LaneMaskOptions near_options;
};

class LaneFinder {
 public:
  LaneFinder(const BirdsEyeWarp& warp, const LaneFinderOptions& options = {});

  // One frame (BGR, or gray: white paint only), in order. Empty: no lane.
  std::optional<Lanes> find(const cv::Mat& frame);
  // The same from the frame's two masks, made elsewhere as mask_plan() says
  // (on a GPU): everything after the per-pixel work.
  std::optional<Lanes> find_in_masks(const cv::Mat& birds_eye_mask, const cv::Mat& near_mask);
  const LaneMaskPlan& mask_plan() const { return plan_; }
  // The masks of one frame on the CPU, as find() makes them.
  void make_masks(const cv::Mat& bgr, cv::Mat& birds_eye_mask, cv::Mat& near_mask) const;
  void reset();

  const BirdsEyeWarp& warp() const { return warp_; }
  const LaneFinderOptions& options() const { return options_; }
  // The last frame's bird's-eye mask (LaneMaskBits), for overlays and tests.
  const cv::Mat& birds_eye_mask() const { return birds_eye_mask_; }

 private:
  struct Side;  // one line's search result
  struct Track {  // one line over frames, bird's-eye pixel polynomial in rows up from the bottom
    std::optional<Polynomial2> fit_px;
    float painted = 0.f, yellow = 0.f;
    int n_pixels = 0;
  };

  void find_near_field(const cv::Mat& near_mask, Lanes& lanes);
  Side search(const std::optional<Polynomial2>& prior, double seed_x) const;
  LaneLine make_line(const Track& track) const;
  Polynomial2 to_metres(const Polynomial2& px) const;

  BirdsEyeWarp warp_;
  LaneFinderOptions options_;
  LaneMaskPlan plan_;
  mutable cv::Mat birds_eye_, near_bgr_;  // make_masks' scratch
  cv::Mat birds_eye_mask_, near_mask_;
  Track left_, right_;
  int frames_held_ = 0;
  bool has_lane_ = false;
};

}  // namespace vg
