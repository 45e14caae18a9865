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
  // A tracked frame: the ring near where it was, found again along rays from
  // the predicted centre (the mask's ink band around 0.92 of the predicted
  // radius, its edges within 0.5..1.35 of it) instead of tracing every contour; nothing when fewer
  // than 60% of the rays see the band or the edge points do not lie on one
  // ellipse. `predicted` is last frame's ring moved to where the tracker
  // expects it.
  std::optional<Ellipse> refit(const cv::Mat& mask, const Ellipse& predicted) const;

 private:
  EllipseParams params_;
};

}  // namespace vg
