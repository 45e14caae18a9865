// The pattern matcher's far-ring comparison as the CUDA figure search takes
// it (cuda_figures.h), and its answer back as the matcher takes it. Header
// only: for code that sees both, the element, the tests and the benchmark.
#pragma once

#include <cmath>
#include <optional>
#include <vector>

#include "kernels/figure_ops.h"
#include "vision/figure_template.h"

namespace vg::cuda {

// The ring's affine frame, computed as vg::match_figure computes it.
inline cuda_ops::FigureRing figure_ring(const Ellipse& ring) {
  const float th = ring.angle_deg * (float(CV_PI) / 180.f);
  return {ring.center.x, ring.center.y, 0.5f * ring.axes.width, 0.5f * ring.axes.height, std::cos(th), std::sin(th)};
}

// vg::figure_bank() flattened: the cross's templates, then the triangles'.
template <class Flat>
void flatten_figure_bank(Flat& out) {
  const FigureBank& bank = figure_bank();
  out.points = int(bank.points.size());
  out.count = int(bank.cross.size() + bank.triangles.size());
  out.xy.clear();
  for (const cv::Point2f& p : bank.points) out.xy.push_back(p.x), out.xy.push_back(p.y);
  out.templates.clear();
  for (const auto* set : {&bank.cross, &bank.triangles})
    for (const std::vector<float>& t : *set) out.templates.insert(out.templates.end(), t.begin(), t.end());
}

// One ring's answer from its row of correlations (valid: the contrast test
// passed), for vg::figure_from_correlations.
inline std::optional<FigureMatch> figure_from_row(const Ellipse& ring, bool valid, const float* row, bool cross,
                                                  bool triangles) {
  if (!valid || (!cross && !triangles)) return std::nullopt;
  const FigureBank& bank = figure_bank();
  FigureCorrelations c;
  if (cross) c.cross.assign(row, row + bank.cross.size());
  if (triangles) c.triangles.assign(row + bank.cross.size(), row + bank.cross.size() + bank.triangles.size());
  return figure_from_correlations(ring, c, cross, triangles);
}

// vg::blurred_figure_bank() flattened (cuda_figures.h's FlatBlurredBank, or
// a test's twin): blur by blur, the cross's rotations then the triangles'.
template <class Flat>
void flatten_blurred_bank(Flat& out) {
  const FigureBank& sharp = figure_bank();
  const BlurredFigureBank& bank = blurred_figure_bank();
  out.points = int(sharp.points.size());
  out.blurs = int(bank.blurs.size());
  out.cross = int(bank.cross.at(0).size());
  out.triangles = int(bank.triangles.at(0).size());
  out.count = out.blurs * (out.cross + out.triangles);
  out.xy.clear();
  for (const cv::Point2f& p : sharp.points) out.xy.push_back(p.x), out.xy.push_back(p.y);
  out.templates.clear();
  for (size_t l = 0; l < bank.blurs.size(); ++l)
    for (const auto* set : {&bank.cross[l], &bank.triangles[l]})
      for (const std::vector<float>& t : *set) out.templates.insert(out.templates.end(), t.begin(), t.end());
  out.band = bank.band;
  out.offset = bank.offset;
  out.spread = bank.spread;
  out.plane_norm = bank.plane_norm;
  out.min_share = bank.min_unsymmetric_share;
}

// One ring's blurred answer from its row of correlations (the layout above),
// for vg::blurred_figure_from_correlations.
template <class Flat>
std::optional<FigureMatch> blurred_figure_from_row(const Ellipse& ring, bool valid, const float* row,
                                                   const Flat& bank, bool cross, bool triangles) {
  if (!valid || (!cross && !triangles)) return std::nullopt;
  BlurredFigureCorrelations c;
  const int per_blur = bank.cross + bank.triangles;
  for (int l = 0; l < bank.blurs; ++l) {
    const float* at = row + l * per_blur;
    if (cross) c.cross.emplace_back(at, at + bank.cross);
    if (triangles) c.triangles.emplace_back(at + bank.cross, at + per_blur);
  }
  return blurred_figure_from_correlations(ring, c, cross, triangles);
}

}  // namespace vg::cuda
