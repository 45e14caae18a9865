// Stage 5: the pattern rules. Within an ellipse the points are first mapped to
// the ellipse's circle, so the rules hold at any tilt; a far ring's figure,
// too small for lines, is compared with the drawing instead (figure_template.h).
// Without a ring (close range) the figure must be large and printed black on
// white, and the triangles' heading one confirmed by a small one.
#pragma once

#include "figure_template.h"
#include "types.h"

#include <functional>
#include <vector>

namespace vg {

struct MatchParams {
  bool cross = true;
  bool triangles = true;
  float center_tolerance = 0.35f;  // fraction of the radius between the figure's centre and the ring's
  float min_score = 0.5f;
  float frame_min_size = 0.4f;     // without a ring: the figure's size as a fraction of min(w, h)
  float min_contrast = 40.f;       // grey levels between the figure's ink and the paper around it
  float far_ring_radius = 40.f;    // px: below it, a ring's figure is also compared with the drawing
  float min_correlation = 0.7f;    // for that comparison (normalised cross-correlation)
  // ...or at least this, when both figures are searched and the other one
  // correlates worse by at least min_correlation_margin: blur, noise and JPEG
  // lower both figures' scores, the right one stays far ahead (0 = off).
  // It is also the least correlation at which the drawing is a second
  // opinion on a far ring's heading from lines (PatternMatcher::run).
  float min_relative_correlation = 0.4f;
  float min_correlation_margin = 0.3f;
  // ...and, accepted so, the figure must be there: the disc's middle this
  // many grey levels darker than the paper inside the ring
  // (figure_contrast). An empty ring on a textured ground can correlate with
  // one figure by a margin over the other, its grain for a figure (0 = off).
  float margin_min_contrast = 15.f;
  // A far ring whose figure none of those rules accepts is compared once more
  // with the drawing seen through blur (match_blurred_figure) and accepted
  // when it correlates at least this. Blurred drawings are smooth, and grain
  // matches them at up to 0.89 (the four benchmark sets), so the bar is high
  // (0 = off). A ring so found inside a larger pad found in the frame is a
  // part of that pad, and dropped.
  float blurred_min_correlation = 0.9f;
};

// Every setting the same (a stage after may take detections made with these).
inline bool operator==(const MatchParams& a, const MatchParams& b) {
  // A field added to MatchParams makes this fail to compile: compare it too.
  [[maybe_unused]] const auto& [f1, f2, f3, f4, f5, f6, f7, f8, f9, f10, f11, f12] = a;
  return a.cross == b.cross && a.triangles == b.triangles && a.center_tolerance == b.center_tolerance &&
         a.min_score == b.min_score && a.frame_min_size == b.frame_min_size && a.min_contrast == b.min_contrast &&
         a.far_ring_radius == b.far_ring_radius && a.min_correlation == b.min_correlation &&
         a.min_relative_correlation == b.min_relative_correlation &&
         a.min_correlation_margin == b.min_correlation_margin && a.margin_min_contrast == b.margin_min_contrast &&
         a.blurred_min_correlation == b.blurred_min_correlation;
}
inline bool operator!=(const MatchParams& a, const MatchParams& b) { return !(a == b); }

// The line rules alone, region by region, as PatternMatcher::run applies
// them: out[e] the cross (then the triangles) found from ellipse e's lines,
// out[ellipses.size()] those from the whole frame's (close range).
std::vector<std::vector<Detection>> line_rule_detections(const MatchParams& params,
                                                         const std::vector<JoinedLine>& lines,
                                                         const std::vector<Intersection>& intersections,
                                                         const std::vector<Ellipse>& ellipses, const cv::Mat& gray);
// Stands in for line_rule_detections (another device's: cuda/kernels/match_ops.h).
using RulesFunc = std::function<std::vector<std::vector<Detection>>()>;

class PatternMatcher {
 public:
  // Builds the drawing banks it will compare far rings with (tens of
  // milliseconds, once a process), so that the first far ring does not stall
  // a frame.
  explicit PatternMatcher(MatchParams params = {});
  const MatchParams& params() const { return params_; }
  // `gray` is the frame's grey image: each candidate is checked against it
  // (ink where the figure has ink, paper around it). `figure`, when given,
  // stands in for match_figure on `gray` (a far ring's figure compared on
  // another device), `blurred` for match_blurred_figure, `rules` for
  // line_rule_detections.
  std::vector<Detection> run(const std::vector<JoinedLine>& lines,
                             const std::vector<Intersection>& intersections,
                             const std::vector<Ellipse>& ellipses, const cv::Mat& gray,
                             const FigureFunc& figure = {}, const FigureFunc& blurred = {},
                             const RulesFunc& rules = {}) const;

 private:
  MatchParams params_;
};

}  // namespace vg
