// The far-ring figure comparison's kernels (cuda/kernels/figure_ops.h) over
// their whole grid on the CPU against vg::match_figure: every ring's samples,
// their normalisation and contrast test, and every template's correlation,
// then the answer picked from them (cuda/figure_plan.h) -- the same figure,
// correlation and heading, exactly, for each choice of figures; and the
// pattern matcher fed those answers finds what it finds on its own.
#include "figure_plan.h"
#include "kernels/figure_ops.h"
#include "scene/scene.h"
#include "vision/landing_detector.h"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <vector>

namespace ops = vg::cuda_ops;

namespace {

struct Flat {
  std::vector<float> xy, templates;
  int points = 0, count = 0;
};

// The samples kernel's grid: every ring's disc samples.
std::vector<float> grid_samples(const cv::Mat& gray, const std::vector<vg::Ellipse>& rings,
                                const std::vector<float>& xy, int points) {
  const int n = int(rings.size());
  std::vector<ops::FigureRing> frames;
  for (const vg::Ellipse& e : rings) frames.push_back(vg::cuda::figure_ring(e));
  std::vector<float> patches(size_t(n) * points);
  for (long k = 0; k < long(n) * points; ++k) {
    const long r = k / points, i = k % points;
    patches[size_t(k)] = ops::figure_sample(gray.data, int(gray.step), gray.cols, gray.rows, frames[size_t(r)],
                                            xy[size_t(2 * i)], xy[size_t(2 * i + 1)]);
  }
  return patches;
}

// The three kernels' grids, thread by thread, as figure_kernels.cu runs them.
void grid_correlations(const cv::Mat& gray, const std::vector<vg::Ellipse>& rings, float min_contrast,
                       const Flat& bank, std::vector<int>& valid, std::vector<float>& correlations) {
  const int n = int(rings.size());
  std::vector<float> patches = grid_samples(gray, rings, bank.xy, bank.points);
  valid.assign(size_t(n), 0);
  for (int r = 0; r < n; ++r)
    valid[size_t(r)] = ops::figure_normalise(patches.data() + long(r) * bank.points, bank.points, min_contrast);
  correlations.assign(size_t(n) * bank.count, 0.f);
  for (long k = 0; k < long(n) * bank.count; ++k) {
    const long r = k / bank.count, t = k % bank.count;
    if (valid[size_t(r)])
      correlations[size_t(k)] = ops::figure_correlation(patches.data() + r * bank.points,
                                                        bank.templates.data() + t * bank.points, bank.points);
  }
}

// The blurred bank as flatten_blurred_bank makes it (cuda_figures.h's
// FlatBlurredBank, which only a CUDA build has).
struct FlatBlurred {
  std::vector<float> xy, templates, offset;
  std::vector<int> band;
  std::vector<double> spread;
  double plane_norm = 0;
  float min_share = 0.f;
  int points = 0, count = 0, blurs = 0, cross = 0, triangles = 0;
};

// The blurred comparison's four kernels' grids, thread by thread, as
// CudaFigures::run_blurred runs them.
void grid_blurred(const cv::Mat& gray, const std::vector<vg::Ellipse>& rings, float min_contrast,
                  const FlatBlurred& bank, std::vector<int>& valid, std::vector<float>& correlations) {
  const int n = int(rings.size());
  std::vector<float> patches = grid_samples(gray, rings, bank.xy, bank.points), rms(size_t(n), 0.f);
  valid.assign(size_t(n), 0);
  for (int r = 0; r < n; ++r)
    valid[size_t(r)] = ops::figure_normalise(patches.data() + long(r) * bank.points, bank.points, min_contrast,
                                             &rms[size_t(r)]);
  for (int r = 0; r < n; ++r)
    if (valid[size_t(r)])
      valid[size_t(r)] = ops::figure_unsymmetric(patches.data() + long(r) * bank.points, bank.points,
                                                 bank.band.data(), bank.offset.data(), bank.spread.data(),
                                                 int(bank.spread.size()), bank.xy.data(), bank.plane_norm,
                                                 rms[size_t(r)], bank.min_share, min_contrast);
  correlations.assign(size_t(n) * bank.count, 0.f);
  for (long k = 0; k < long(n) * bank.count; ++k) {
    const long r = k / bank.count, t = k % bank.count;
    if (valid[size_t(r)])
      correlations[size_t(k)] = ops::figure_correlation4(patches.data() + r * bank.points,
                                                         bank.templates.data() + t * bank.points, bank.points);
  }
}

cv::Mat far_scene(vg::Pattern pattern, float diameter, float rotation, uint32_t seed, float tilt = 0.f) {
  vg::media::SceneParams p;
  p.pattern = pattern;
  p.diameter_px = diameter;
  p.center = {250.3f, 190.7f};
  p.rotation_deg = rotation;
  p.tilt_deg = tilt;
  p.tilt_axis_deg = 30.f;
  p.noise_sigma = 2.f;
  p.blur_sigma = 0.6f;
  p.distractors = 3;
  p.seed = seed;
  cv::Mat g;
  cv::cvtColor(vg::media::render_scene(p).image, g, cv::COLOR_BGR2GRAY);
  return g;
}

}  // namespace

TEST(CudaFigureGrid, SameAnswersAsMatchFigure) {
  Flat bank;
  vg::cuda::flatten_figure_bank(bank);
  ASSERT_GT(bank.points, 100);
  ASSERT_EQ(size_t(bank.count), vg::figure_bank().cross.size() + vg::figure_bank().triangles.size());
  const float min_contrast = vg::MatchParams{}.min_contrast;
  int compared = 0, answered = 0;
  for (uint32_t seed = 1; seed <= 6; ++seed) {
    const vg::Pattern pattern = seed % 2 ? vg::Pattern::Triangles : vg::Pattern::Cross;
    cv::Mat gray = far_scene(pattern, 22.f + 6.f * float(seed), 37.f * float(seed), seed, 10.f * float(seed % 3));
    gray(cv::Rect(570, 30, 60, 60)).setTo(140);  // plain paper, for the plain ring below
    vg::LandingResult found;
    vg::LandingDetector().run(gray, found);
    std::vector<vg::Ellipse> rings = found.ellipses;
    // Rings the device must turn down as the CPU does: one running off the
    // frame, one whose inside is plain ground.
    vg::Ellipse off = rings.empty() ? vg::Ellipse{} : rings.front();
    off.center = {2.f, 3.f};
    off.axes = {30.f, 26.f};
    rings.push_back(off);
    vg::Ellipse plain = off;
    plain.center = {600.f, 60.f};  // on the plain patch
    rings.push_back(plain);
    std::vector<int> valid;
    std::vector<float> correlations;
    grid_correlations(gray, rings, min_contrast, bank, valid, correlations);
    for (size_t r = 0; r < rings.size(); ++r)
      for (int choice = 1; choice <= 3; ++choice) {
        const bool cross = choice & 1, triangles = choice & 2;
        const auto cpu = vg::match_figure(gray, rings[r], cross, triangles, min_contrast);
        const auto grid = vg::cuda::figure_from_row(rings[r], valid[r], correlations.data() + r * bank.count, cross,
                                                    triangles);
        ++compared;
        ASSERT_EQ(cpu.has_value(), grid.has_value()) << "seed " << seed << " ring " << r;
        if (!cpu) continue;
        ++answered;
        EXPECT_EQ(cpu->pattern, grid->pattern);
        EXPECT_EQ(cpu->correlation, grid->correlation) << "seed " << seed << " ring " << r;
        EXPECT_EQ(cpu->heading_deg, grid->heading_deg) << "seed " << seed << " ring " << r;
      }
    EXPECT_FALSE(valid[rings.size() - 2]) << "a ring off the frame";
    EXPECT_FALSE(valid[rings.size() - 1]) << "a plain inside";
  }
  EXPECT_GT(answered, 12) << "of " << compared << ": the scenes' rings must have figures to compare";
}

TEST(CudaFigureGrid, MatcherFedTheGridFindsTheSame) {
  // Far pads, where the matcher compares figures: its detections with the
  // grid's answers standing in for match_figure are its own.
  Flat bank;
  vg::cuda::flatten_figure_bank(bank);
  const vg::LandingParams params;
  const vg::LandingDetector detector(params);
  const vg::PatternMatcher matcher(params.match);
  int detections = 0;
  for (uint32_t seed = 1; seed <= 8; ++seed) {
    const vg::Pattern pattern = seed % 2 ? vg::Pattern::Triangles : vg::Pattern::Cross;
    const cv::Mat gray = far_scene(pattern, 16.f + 2.f * float(seed), 45.f * float(seed), 10 + seed);
    vg::LandingResult r;
    detector.run(gray, r);
    std::vector<int> valid;
    std::vector<float> correlations;
    grid_correlations(gray, r.ellipses, params.match.min_contrast, bank, valid, correlations);
    const vg::FigureFunc figure = [&](const vg::Ellipse& ring, bool cross, bool triangles) {
      const size_t i = size_t(&ring - r.ellipses.data());
      return vg::cuda::figure_from_row(ring, valid[i], correlations.data() + i * bank.count, cross, triangles);
    };
    const auto own = matcher.run(r.joined.lines, r.joined.intersections, r.ellipses, gray);
    const auto fed = matcher.run(r.joined.lines, r.joined.intersections, r.ellipses, gray, figure);
    ASSERT_EQ(own.size(), fed.size()) << "seed " << seed;
    for (size_t k = 0; k < own.size(); ++k) {
      EXPECT_EQ(own[k].pattern, fed[k].pattern);
      EXPECT_EQ(own[k].center, fed[k].center);
      EXPECT_EQ(own[k].score, fed[k].score);
      EXPECT_EQ(own[k].heading_deg, fed[k].heading_deg);
    }
    detections += int(own.size());
  }
  EXPECT_GE(detections, 5) << "far pads found: the comparison was exercised";
}

TEST(CudaFigureGrid, BlurredSameAnswersAsMatchBlurredFigure) {
  // Blurred far pads (and what else the finder rings): the grid's blurred
  // answers are match_blurred_figure's, exactly, for each choice of figures.
  FlatBlurred bank;
  vg::cuda::flatten_blurred_bank(bank);
  ASSERT_EQ(size_t(bank.count), bank.templates.size() / size_t(bank.points));
  ASSERT_LE(bank.spread.size(), size_t(ops::kMaxFigureBands));
  const float min_contrast = vg::MatchParams{}.min_contrast;
  int answered = 0, refused = 0;
  for (uint32_t seed = 1; seed <= 6; ++seed) {
    vg::media::SceneParams p;
    p.pattern = seed % 2 ? vg::Pattern::Triangles : vg::Pattern::Cross;
    p.diameter_px = 15.f + 2.f * float(seed);
    p.center = {250.3f, 190.7f};
    p.rotation_deg = 41.f * float(seed);
    p.tilt_deg = 8.f * float(seed % 3);
    p.noise_sigma = 2.f;
    p.blur_sigma = 1.0f + 0.1f * float(seed);
    p.distractors = 3;
    p.seed = seed;
    cv::Mat gray;
    cv::cvtColor(vg::media::render_scene(p).image, gray, cv::COLOR_BGR2GRAY);
    vg::LandingResult found;
    vg::LandingDetector().run(gray, found);
    std::vector<vg::Ellipse> rings = found.ellipses;
    vg::Ellipse off;
    off.center = {2.f, 3.f};
    off.axes = {30.f, 26.f};
    rings.push_back(off);  // off the frame
    std::vector<int> valid;
    std::vector<float> correlations;
    grid_blurred(gray, rings, min_contrast, bank, valid, correlations);
    for (size_t r = 0; r < rings.size(); ++r)
      for (int choice = 1; choice <= 3; ++choice) {
        const bool cross = choice & 1, triangles = choice & 2;
        const auto cpu = vg::match_blurred_figure(gray, rings[r], cross, triangles, min_contrast);
        const auto grid = vg::cuda::blurred_figure_from_row(rings[r], valid[r], correlations.data() + r * bank.count,
                                                            bank, cross, triangles);
        ASSERT_EQ(cpu.has_value(), grid.has_value()) << "seed " << seed << " ring " << r;
        if (!cpu) {
          ++refused;
          continue;
        }
        ++answered;
        EXPECT_EQ(cpu->pattern, grid->pattern);
        EXPECT_EQ(cpu->correlation, grid->correlation) << "seed " << seed << " ring " << r;
        EXPECT_EQ(cpu->heading_deg, grid->heading_deg) << "seed " << seed << " ring " << r;
        EXPECT_EQ(cpu->blur, grid->blur);
      }
    EXPECT_FALSE(valid[rings.size() - 1]) << "a ring off the frame";
  }
  EXPECT_GT(answered, 12) << "the scenes' rings must have figures to compare";
  EXPECT_GT(refused, 0);
}

TEST(CudaFigureGrid, MatcherFedBothGridsFindsTheSame) {
  // Frames of the quality benchmark's sets whose blurred far pads the
  // matcher finds only through blur: its detections with both grids'
  // answers standing in are its own.
  Flat sharp;
  vg::cuda::flatten_figure_bank(sharp);
  FlatBlurred bank;
  vg::cuda::flatten_blurred_bank(bank);
  const vg::LandingParams params;
  const vg::LandingDetector detector(params);
  const vg::PatternMatcher matcher(params.match);
  vg::MatchParams sharp_only = params.match;
  sharp_only.blurred_min_correlation = 0.f;
  const vg::PatternMatcher without_blur(sharp_only);
  int detections = 0, detections_without_blur = 0;
  const struct { uint32_t seed; int count; size_t index; } frames[] = {
      {1, 600, 179}, {1, 600, 557}, {2, 1000, 849}, {2, 1000, 911}, {4, 1000, 155}, {4, 1000, 341}};
  for (const auto& f : frames) {
    const vg::media::Scene scene = vg::media::render_scene(vg::media::make_benchmark_set(f.seed, f.count, {640, 480}).at(f.index));
    cv::Mat gray;
    cv::cvtColor(scene.image, gray, cv::COLOR_BGR2GRAY);
    vg::LandingResult r;
    detector.run(gray, r);
    std::vector<int> valid, blurred_valid;
    std::vector<float> correlations, blurred_correlations;
    grid_correlations(gray, r.ellipses, params.match.min_contrast, sharp, valid, correlations);
    grid_blurred(gray, r.ellipses, params.match.min_contrast, bank, blurred_valid, blurred_correlations);
    const vg::FigureFunc figure = [&](const vg::Ellipse& ring, bool cross, bool triangles) {
      const size_t i = size_t(&ring - r.ellipses.data());
      return vg::cuda::figure_from_row(ring, valid[i], correlations.data() + i * sharp.count, cross, triangles);
    };
    const vg::FigureFunc blurred = [&](const vg::Ellipse& ring, bool cross, bool triangles) {
      const size_t i = size_t(&ring - r.ellipses.data());
      return vg::cuda::blurred_figure_from_row(ring, blurred_valid[i], blurred_correlations.data() + i * bank.count,
                                               bank, cross, triangles);
    };
    const auto own = matcher.run(r.joined.lines, r.joined.intersections, r.ellipses, gray);
    const auto fed = matcher.run(r.joined.lines, r.joined.intersections, r.ellipses, gray, figure, blurred);
    ASSERT_EQ(own.size(), fed.size()) << "seed " << f.seed << " frame " << f.index;
    for (size_t k = 0; k < own.size(); ++k) {
      EXPECT_EQ(own[k].pattern, fed[k].pattern);
      EXPECT_EQ(own[k].center, fed[k].center);
      EXPECT_EQ(own[k].score, fed[k].score);
      EXPECT_EQ(own[k].heading_deg, fed[k].heading_deg);
    }
    detections += int(own.size());
    detections_without_blur += int(without_blur.run(r.joined.lines, r.joined.intersections, r.ellipses, gray).size());
  }
  EXPECT_GT(detections, detections_without_blur) << "some pads are found only through blur: that path was exercised";
}
