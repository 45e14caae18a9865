// The landing patterns' geometry (shared/PATTERNS.md), defined once and used by
// every renderer: raster, SVG, PDF and the synthetic scenes.
#pragma once

#include "vision/types.h"

#include <opencv2/core.hpp>

#include <vector>

namespace vg::media {

// Shapes in units of D (the ring's outer diameter), pattern centre at the
// origin, x right, y down (image convention): the pattern's "up" is -y.
struct PatternGeometry {
  double field_side = 1.2;   // white square quiet zone, centred
  double ring_outer = 0.50;  // black ring radii
  double ring_inner = 0.42;
  // Black filled polygons inside the ring (the cross, or the three triangles).
  std::vector<std::vector<cv::Point2d>> polygons;
  // Triangles only: the heading triangle's apex (the centre) and the midpoint
  // of its base; heading = direction apex -> base midpoint.
  bool has_heading = false;
  cv::Point2d heading_apex;
  cv::Point2d heading_base_mid;
};

const PatternGeometry& pattern_geometry(Pattern p);

// "cross" / "triangles". Local to media so it does not need vision's code.
const char* pattern_label(Pattern p);

// Unit direction `deg` degrees clockwise from up, in image coordinates.
cv::Point2d direction_clockwise_from_up(double deg);

}  // namespace vg::media
