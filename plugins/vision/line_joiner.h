// Stage 4: segments that lie on one line become one line; the lines of one
// region are intersected pairwise.
#pragma once

#include "types.h"

namespace vg {

struct JoinParams {
  float angle_tolerance_deg = 5.f;  // segments within this angle may join
  float distance_tolerance = 0.045f;  // perpendicular distance, fraction of the region's radius
  float min_distance_tolerance = 1.0f;  // px: small rings still allow a pixel of Hough's error
  float min_intersection_angle_deg = 8.f;  // nearly parallel lines do not intersect
  float extension = 0.35f;  // an intersection may lie this fraction of a line's length beyond its ends
  float extension_px = 3.f;  // plus this much: blur rounds a thin corner off, shortening short legs most
  bool refine = true;       // fit each joined line to the image's edge, to a fraction of a pixel
};

struct JoinResult {
  std::vector<JoinedLine> lines;
  std::vector<Intersection> intersections;
};

class LineJoiner {
 public:
  explicit LineJoiner(JoinParams params = {}) : params_(params) {}
  const JoinParams& params() const { return params_; }
  // Tolerances scale with each region's radius (an ellipse's, or half the
  // frame's smaller side). `gray` (the blurred frame) is where lines are refined.
  JoinResult run(const std::vector<Segment>& segments, const std::vector<Ellipse>& ellipses,
                 const cv::Mat& gray) const;

 private:
  JoinParams params_;
};

}  // namespace vg
