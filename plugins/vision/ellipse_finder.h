// Stage 2: rings. Contours of the mask, an ellipse fitted to each, kept when the
// contour's area agrees with the ellipse's; the two edges of a ring become one.
#pragma once

#include "types.h"

namespace vg {

struct EllipseParams {
  float min_radius = 5.f;        // px, mean radius of the outer edge
  float max_radius = 0.f;        // px, 0 = no limit
  float area_tolerance = 0.12f;  // |contour area - ellipse area| / ellipse area
  float boundary_tolerance = 0.08f;  // largest radial distance of a contour point from the ellipse, fraction of the radius (plus 1 px)
  float max_axis_ratio = 4.f;    // major/minor; 4 = tilt up to ~75 degrees
  int max_ellipses = 16;         // the best ones by area error are kept
};

class EllipseFinder {
 public:
  explicit EllipseFinder(EllipseParams params = {}) : params_(params) {}
  const EllipseParams& params() const { return params_; }
  std::vector<Ellipse> run(const cv::Mat& mask) const;

 private:
  EllipseParams params_;
};

}  // namespace vg
