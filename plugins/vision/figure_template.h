// The figure inside a far ring, by comparison with the canonical drawing.
// When a ring is a few tens of pixels across, its cross or triangles are edges
// a few pixels long that Hough cannot resolve; the ring itself still gives the
// affine frame, in which the figure is compared, at every rotation, with the
// geometry of PATTERNS.md by normalised cross-correlation.
#pragma once

#include "types.h"

namespace vg {

struct FigureMatch {
  Pattern pattern = Pattern::Cross;
  float correlation = 0.f;  // normalised cross-correlation in [-1, 1]
  float heading_deg = 0.f;  // triangles: clockwise from image up, [0, 360)
};

// The best-matching figure inside `ring` (a ring's outer ellipse) in `gray`,
// or nothing when the inside has less than `min_contrast` grey levels of
// spread or matches neither figure.
std::optional<FigureMatch> match_figure(const cv::Mat& gray, const Ellipse& ring, bool cross, bool triangles,
                                        float min_contrast);

}  // namespace vg
