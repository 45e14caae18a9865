// Sub-pixel helpers the stages share. Plain C++ and OpenCV.
#pragma once

#include "types.h"

#include <opencv2/core.hpp>

#include <cmath>
#include <vector>

namespace vg {

// Grey level at a sub-pixel point of a CV_8UC1 image (bilinear); -1 off the image.
inline float bilinear(const cv::Mat& gray, cv::Point2f p) {
  const int x0 = int(std::floor(p.x)), y0 = int(std::floor(p.y));
  if (x0 < 0 || y0 < 0 || x0 + 1 >= gray.cols || y0 + 1 >= gray.rows) return -1.f;
  const float fx = p.x - float(x0), fy = p.y - float(y0);
  const uint8_t* r0 = gray.ptr<uint8_t>(y0) + x0;
  const uint8_t* r1 = gray.ptr<uint8_t>(y0 + 1) + x0;
  return (1 - fy) * ((1 - fx) * r0[0] + fx * r0[1]) + fy * ((1 - fx) * r1[0] + fx * r1[1]);
}

// Total least squares line through `points`, then fitted once more without the
// points farther than `outlier` from the first line (a corner or a neighbouring
// edge caught by an edge search). False when fewer than `min_points` remain.
// `points` loses the outliers.
bool fit_line_robust(std::vector<cv::Point2f>& points, float outlier, size_t min_points, cv::Point2f& point,
                     cv::Point2f& dir);

// Grey levels round a ring's ellipse scaled by `fraction` (1 = the outer
// edge), `samples` points: the median step between neighbouring samples and
// their median level; both -1 when fewer than half the points are in the frame.
struct BandStats {
  float step = -1.f;
  float level = -1.f;
};
BandStats ring_band(const cv::Mat& gray, const Ellipse& ring, float fraction, int samples = 48);

// How textured a ring's inside is, against the ring's own contrast. Between a
// pattern's figure (out to 0.68 of the radius) and the ring's hole (0.84) both
// patterns are bare paper: round that band grey levels change with noise, and
// where the figure's bars or a shadow's edge cross it; a ring drawn on a
// textured ground (a distractor, a manhole, a tyre) has the ground's grain
// there. Returns the band's median step, less 3 grey levels of noise, over
// the contrast between the band and the ring's ink (dark ink, or light ink on
// a dark pad); infinity when the inside is neither lighter nor darker than the
// ring (no paper inside: the hole an adaptive threshold leaves in a thick
// bar); a negative value when it cannot tell (the ring mostly off the frame).
float ring_interior_roughness(const cv::Mat& gray, const Ellipse& ring);

// The ellipse through `points` in the least-squares sense, constrained to be
// an ellipse (Fitzgibbon's direct fit, in Halir and Flusser's stable form).
// On a closed contour it is cv::fitEllipseDirect's answer (centre within
// 0.01 px, axes within 0.1%) in its form (width the shorter axis, `angle` its
// direction), 20 times faster: no general eigen solver. On an arc of many
// points the two part: OpenCV's scaling makes its matrix's determinant fall
// under its 1e-10 limit, and it refits points jittered by the global RNG,
// then falls back to cv::fitEllipse. This one is the direct fit whatever the
// count (the ring finder fits its cut rings' arcs with it, and the GPU's arcs
// are the same fit from the points' sums: cuda/kernels/arc_ops.h). A zero
// size when the points fit no ellipse (fewer than 5, collinear).
cv::RotatedRect fit_ellipse_direct(const std::vector<cv::Point>& points);
cv::RotatedRect fit_ellipse_direct(const std::vector<cv::Point2f>& points);

}  // namespace vg
