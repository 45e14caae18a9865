// The figure inside a far ring, by comparison with the canonical drawing.
// When a ring is a few tens of pixels across, its cross or triangles are edges
// a few pixels long that Hough cannot resolve; the ring itself still gives the
// affine frame, in which the figure is compared, at every rotation, with the
// geometry of PATTERNS.md by normalised cross-correlation.
#pragma once

#include "types.h"

#include <functional>
#include <vector>

namespace vg {

struct FigureMatch {
  Pattern pattern = Pattern::Cross;
  float correlation = 0.f;  // normalised cross-correlation in [-1, 1]
  float heading_deg = 0.f;  // triangles: clockwise from image up, [0, 360)
  float blur = 0.f;         // match_blurred_figure: the blur of the best template, in ring radii
};

// The best-matching figure inside `ring` (a ring's outer ellipse) in `gray`,
// or nothing when the inside has less than `min_contrast` grey levels of
// spread or matches neither figure.
std::optional<FigureMatch> match_figure(const cv::Mat& gray, const Ellipse& ring, bool cross, bool triangles,
                                        float min_contrast);

// What match_figure compares, for another device to compare it the same way.
// A ring's disc is sampled at `points` (in ring radii: the ring's affine frame
// maps (1, 0) to the end of its first axis), bilinearly (vg::bilinear); the
// samples, less their mean and divided by their norm, are correlated with
// each template (zero mean, unit norm, one a rotation step).
struct FigureBank {
  std::vector<cv::Point2f> points;
  std::vector<std::vector<float>> cross;      // rotations 0, step, ... < 90 degrees
  std::vector<std::vector<float>> triangles;  // rotations 0, step, ... < 360 degrees
  float step_deg = 0.f;
};
const FigureBank& figure_bank();

// One ring's correlation with each template of a bank (empty: not compared).
struct FigureCorrelations {
  std::vector<float> cross, triangles;
};

// match_figure's answer from the correlations: the best rotation of each
// figure compared (refined between steps), the better figure, its heading.
std::optional<FigureMatch> figure_from_correlations(const Ellipse& ring, const FigureCorrelations& correlations,
                                                    bool cross, bool triangles);

// A small ring's figure seen through blur: a 14 px pad blurred by a pixel
// (defocus, or a smear of a few pixels) keeps a third of its strokes'
// contrast, and its ring darkens the disc's rim, so it correlates with the
// sharp drawing at 0.3-0.6. Here the templates are the whole pattern, ring
// included, seen through Gaussian blurs of 0.12, 0.2 and 0.28 ring radii,
// and only their part that is not radially symmetric is compared, with the
// patch's (on each radial band its mean and its slope across the band are
// taken out): every ring, whatever its width, blur and fit, and a round
// speck or blob in its middle, are symmetric and explain none of it; nor
// does a lighting gradient across the pad (the plane is taken out too); a
// figure's arms and points are what is left, and must spread at least an
// eighth of `min_contrast` (RMS). The best over blurs and rotations;
// `blur` says which blur. Blurred templates are smoother, so grain matches
// them better than the sharp ones: the pattern matcher asks more of this
// correlation (MatchParams::blurred_min_correlation).
struct BlurredFigureBank {
  std::vector<float> blurs;                                  // Gaussian sigmas, in ring radii
  std::vector<std::vector<std::vector<float>>> cross;        // per blur, per rotation (< 90 degrees)
  std::vector<std::vector<std::vector<float>>> triangles;    // per blur, per rotation (< 360 degrees)
  float step_deg = 0.f;
  // The symmetric part's bands, for another device to take it out as here:
  // per disc point (FigureBank::points' order) its band and its radius less
  // the band's mean radius; per band the sum of those offsets squared; the
  // sum of x^2 over the points (that of y^2 is the same).
  std::vector<int> band;
  std::vector<float> offset;
  std::vector<double> spread;
  double plane_norm = 0;
  // What is left of a unit patch must spread this fraction of min_contrast
  // (RMS grey levels).
  float min_unsymmetric_share = 0.125f;
};
const BlurredFigureBank& blurred_figure_bank();
std::optional<FigureMatch> match_blurred_figure(const cv::Mat& gray, const Ellipse& ring, bool cross, bool triangles,
                                                float min_contrast);

// One ring's correlations with the blurred bank, per blur (as
// BlurredFigureBank holds them; a figure not compared: empty), and the
// answer match_blurred_figure gives from them.
struct BlurredFigureCorrelations {
  std::vector<std::vector<float>> cross, triangles;
};
std::optional<FigureMatch> blurred_figure_from_correlations(const Ellipse& ring, const BlurredFigureCorrelations& c,
                                                            bool cross, bool triangles);

// Stands in for match_figure(gray, ring, cross, triangles, min_contrast),
// for a matcher whose figures are compared elsewhere (another device).
using FigureFunc = std::function<std::optional<FigureMatch>(const Ellipse& ring, bool cross, bool triangles)>;

}  // namespace vg
