// The far-ring figure comparisons on a GPU (cuda/cuda_figures.h) against
// vg::match_figure and vg::match_blurred_figure on rendered far pads: the same rings turned down, and
// the same figure with its correlation within 1e-4 and its heading within
// 0.5 degrees (a margin: with --fmad=false the kernels round as the CPU
// does, and the grid tests find the answers equal). Skips, saying so,
// without a device.
#include "cuda_figures.h"
#include "figure_plan.h"
#include "scene/scene.h"
#include "vision/landing_detector.h"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <cmath>

namespace {

// A far pad on a noisy ground with distractors, at 640x480 or 1920x1080,
// and the rings the detector finds there.
cv::Mat far_pad(uint32_t seed, float diameter, float blur, vg::LandingResult& found) {
  vg::media::SceneParams p;
  p.frame = seed % 2 ? cv::Size(640, 480) : cv::Size(1920, 1080);
  p.pattern = seed % 3 ? vg::Pattern::Triangles : vg::Pattern::Cross;
  p.diameter_px = diameter;
  p.center = {0.4f * p.frame.width, 0.6f * p.frame.height};
  p.rotation_deg = 41.f * float(seed);
  p.blur_sigma = blur;
  p.noise_sigma = 3.f;
  p.distractors = 4;
  p.seed = seed;
  cv::Mat gray;
  cv::cvtColor(vg::media::render_scene(p).image, gray, cv::COLOR_BGR2GRAY);
  vg::LandingDetector().run(gray, found);
  return gray;
}

std::vector<vg::cuda_ops::FigureRing> ring_frames(const std::vector<vg::Ellipse>& rings) {
  std::vector<vg::cuda_ops::FigureRing> out;
  for (const vg::Ellipse& e : rings) out.push_back(vg::cuda::figure_ring(e));
  return out;
}

// The device's answer against the CPU's: the same figure, its correlation
// within 1e-4, its heading within 0.5 degrees.
void expect_same(const std::optional<vg::FigureMatch>& cpu, const std::optional<vg::FigureMatch>& dev, uint32_t seed,
                 int& answered) {
  ASSERT_EQ(cpu.has_value(), dev.has_value()) << "seed " << seed;
  if (!cpu) return;
  ++answered;
  EXPECT_EQ(cpu->pattern, dev->pattern) << "seed " << seed;
  EXPECT_NEAR(cpu->correlation, dev->correlation, 1e-4) << "seed " << seed;
  if (cpu->pattern == vg::Pattern::Triangles) {
    const float d = std::abs(cpu->heading_deg - dev->heading_deg);
    EXPECT_LE(std::min(d, 360.f - d), 0.5f) << "seed " << seed;
  }
}

}  // namespace

TEST(CudaFigures, SameFiguresAsMatchFigure) {
  if (const std::string missing = vg::cuda::device_missing(); !missing.empty())
    GTEST_SKIP() << "no CUDA device: skipped (" << missing << ")";
  vg::cuda::FlatFigureBank bank;
  vg::cuda::flatten_figure_bank(bank);
  vg::cuda::CudaFigures gpu;
  const float min_contrast = vg::MatchParams{}.min_contrast;
  int answered = 0;
  for (uint32_t seed = 1; seed <= 8; ++seed) {
    vg::LandingResult r;
    const cv::Mat gray = far_pad(seed, 18.f + 5.f * float(seed), 0.f, r);
    std::vector<int> valid;
    std::vector<float> correlations;
    std::string error;
    ASSERT_TRUE(gpu.run(gray.data, int(gray.step), gray.cols, gray.rows, ring_frames(r.ellipses), min_contrast, bank,
                        valid, correlations, error))
        << error;
    for (size_t i = 0; i < r.ellipses.size(); ++i)
      expect_same(vg::match_figure(gray, r.ellipses[i], true, true, min_contrast),
                  vg::cuda::figure_from_row(r.ellipses[i], valid[i] != 0,
                                            correlations.data() + i * size_t(bank.count), true, true),
                  seed, answered);
  }
  EXPECT_GE(answered, 6);
}

TEST(CudaFigures, SameBlurredFiguresAsMatchBlurredFigure) {
  if (const std::string missing = vg::cuda::device_missing(); !missing.empty())
    GTEST_SKIP() << "no CUDA device: skipped (" << missing << ")";
  vg::cuda::FlatBlurredBank bank;
  vg::cuda::flatten_blurred_bank(bank);
  vg::cuda::CudaFigures gpu;
  const float min_contrast = vg::MatchParams{}.min_contrast;
  int answered = 0;
  for (uint32_t seed = 1; seed <= 8; ++seed) {
    vg::LandingResult r;
    const cv::Mat gray = far_pad(seed, 15.f + 2.f * float(seed), 1.2f, r);
    std::vector<int> valid;
    std::vector<float> correlations;
    std::string error;
    ASSERT_TRUE(gpu.run_blurred(gray.data, int(gray.step), gray.cols, gray.rows, ring_frames(r.ellipses), min_contrast,
                                bank, valid, correlations, error))
        << error;
    for (size_t i = 0; i < r.ellipses.size(); ++i)
      expect_same(vg::match_blurred_figure(gray, r.ellipses[i], true, true, min_contrast),
                  vg::cuda::blurred_figure_from_row(r.ellipses[i], valid[i] != 0,
                                                    correlations.data() + i * size_t(bank.count), bank, true, true),
                  seed, answered);
  }
  EXPECT_GE(answered, 6);
}

TEST(CudaFigures, WithoutADeviceRunSaysSoAndNamesTheCpuElement) {
  if (vg::cuda::device_missing().empty()) GTEST_SKIP() << "a CUDA device answers: the no-device message is not reachable";
  vg::cuda::FlatFigureBank bank;
  vg::cuda::flatten_figure_bank(bank);
  vg::cuda::CudaFigures gpu;
  const cv::Mat gray(64, 64, CV_8U, cv::Scalar(100));
  std::vector<int> valid;
  std::vector<float> correlations;
  std::string error;
  EXPECT_FALSE(gpu.run(gray.data, int(gray.step), 64, 64, {vg::cuda_ops::FigureRing{32, 32, 10, 10, 1, 0}}, 40.f,
                       bank, valid, correlations, error));
  EXPECT_NE(error.find("no CUDA device"), std::string::npos) << error;
  EXPECT_NE(error.find("vgpatternmatcher"), std::string::npos) << error;
  vg::cuda::FlatBlurredBank blurred;
  vg::cuda::flatten_blurred_bank(blurred);
  error.clear();
  EXPECT_FALSE(gpu.run_blurred(gray.data, int(gray.step), 64, 64, {vg::cuda_ops::FigureRing{32, 32, 10, 10, 1, 0}},
                               40.f, blurred, valid, correlations, error));
  EXPECT_NE(error.find("no CUDA device"), std::string::npos) << error;
}
