// The binarize kernels' per-thread functions (cuda/kernels/binarize_ops.h)
// run on the CPU over the whole image grid, as the kernels would, against
// OpenCV and vg::Binarizer. Needs no GPU, so every CI run checks the logic.
#include "kernels/binarize_ops.h"

#include "binarize_compare.h"
#include "scene/scene.h"
#include "vision/binarize.h"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

using namespace vg;
namespace ops = vg::cuda_ops;

namespace {

cv::Mat scene_bgr(float tilt_deg, float noise, float gradient, uint32_t seed = 1) {
  media::SceneParams p;
  p.diameter_px = 160.f;
  p.tilt_deg = tilt_deg;
  p.noise_sigma = noise;
  p.gradient = gradient;
  p.seed = seed;
  return media::render_scene(p).image;
}

// The gray kernel, one call a thread.
cv::Mat grid_gray(const cv::Mat& packed, ops::PackedLayout layout) {
  cv::Mat gray(packed.size(), CV_8UC1);
  for (int y = 0; y < packed.rows; ++y)
    for (int x = 0; x < packed.cols; ++x)
      gray.at<uint8_t>(y, x) = ops::gray_at(packed.data, static_cast<int>(packed.step), layout, x, y);
  return gray;
}

// The two blur kernels, one call a thread each.
cv::Mat grid_blur(const cv::Mat& gray, const ops::GaussianTaps& taps) {
  std::vector<float> rows(gray.total());
  for (int y = 0; y < gray.rows; ++y)
    for (int x = 0; x < gray.cols; ++x)
      rows[y * gray.cols + x] = ops::blur_row_at(gray.data, static_cast<int>(gray.step), gray.cols, taps, x, y);
  cv::Mat blurred(gray.size(), CV_8UC1);
  for (int y = 0; y < gray.rows; ++y)
    for (int x = 0; x < gray.cols; ++x)
      blurred.at<uint8_t>(y, x) = ops::blur_column_at(rows.data(), gray.cols, gray.rows, taps, x, y);
  return blurred;
}

// The histogram, Otsu and threshold kernels.
cuda_test::BinarizeOutput grid_binarize(const cv::Mat& gray, int blur_size, double blur_sigma, bool invert) {
  cuda_test::BinarizeOutput out;
  ops::GaussianTaps taps;
  EXPECT_TRUE(ops::gaussian_taps(blur_size | 1, blur_sigma, taps));
  out.blurred = grid_blur(gray, taps);
  unsigned int hist[256] = {0};
  for (int y = 0; y < gray.rows; ++y)
    for (int x = 0; x < gray.cols; ++x) ++hist[out.blurred.at<uint8_t>(y, x)];
  out.threshold = ops::otsu_threshold(hist, static_cast<double>(gray.total()));
  out.mask.create(gray.size(), CV_8UC1);
  for (int y = 0; y < gray.rows; ++y)
    for (int x = 0; x < gray.cols; ++x)
      out.mask.at<uint8_t>(y, x) = ops::threshold_at(out.blurred.at<uint8_t>(y, x), out.threshold, invert);
  return out;
}

cuda_test::BinarizeOutput cpu_binarize(const cv::Mat& gray, int blur_size, double blur_sigma, bool invert) {
  BinarizeParams params;
  params.method = ThresholdMethod::Otsu;
  params.blur_size = blur_size;
  params.blur_sigma = blur_sigma;
  params.invert = invert;
  BinarizeResult result;
  Binarizer(params).run(gray, result);
  return {result.blurred, result.mask, static_cast<int>(result.threshold)};
}

}  // namespace

TEST(CudaBinarizeGrid, GrayOfBgrAndRgbaIsOpenCvsExactly) {
  const cv::Mat bgr = scene_bgr(30.f, 6.f, 0.5f);
  cv::Mat expected, rgba;
  cv::cvtColor(bgr, expected, cv::COLOR_BGR2GRAY);
  EXPECT_EQ(cv::countNonZero(grid_gray(bgr, {3, 2}) != expected), 0);
  cv::cvtColor(bgr, rgba, cv::COLOR_BGR2RGBA);
  EXPECT_EQ(cv::countNonZero(grid_gray(rgba, {4, 0}) != expected), 0);
  EXPECT_EQ(cv::countNonZero(grid_gray(expected, {1, 0}) != expected), 0);
}

TEST(CudaBinarizeGrid, GaussianTapsAreOpenCvsKernel) {
  for (int side : {1, 3, 5, 7, 9, 15, 31})
    for (double sigma : {0.0, 1.2, 4.0}) {
      ops::GaussianTaps taps;
      ASSERT_TRUE(ops::gaussian_taps(side, sigma, taps));
      const cv::Mat expected = cv::getGaussianKernel(side, sigma, CV_32F);
      for (int i = 0; i < side; ++i)
        EXPECT_NEAR(taps.weight[i], expected.at<float>(i), 1e-6) << "side " << side << " sigma " << sigma;
    }
  ops::GaussianTaps taps;
  EXPECT_FALSE(ops::gaussian_taps(33, 0, taps));
  EXPECT_FALSE(ops::gaussian_taps(4, 0, taps));
}

TEST(CudaBinarizeGrid, BlurIsWithinOneLevelOfBinarizersWithReplicatedBorders) {
  cv::Mat gray;
  cv::cvtColor(scene_bgr(40.f, 8.f, 0.6f), gray, cv::COLOR_BGR2GRAY);
  for (int side : {3, 5, 7, 9, 15})
    for (double sigma : {0.0, 2.0}) {
      ops::GaussianTaps taps;
      ASSERT_TRUE(ops::gaussian_taps(side, sigma, taps));
      const cv::Mat expected = cpu_binarize(gray, side, sigma, false).blurred;
      cv::Mat diff;
      cv::absdiff(grid_blur(gray, taps), expected, diff);
      double max_diff = 0;
      cv::minMaxLoc(diff, nullptr, &max_diff);
      EXPECT_LE(max_diff, 1.0) << "side " << side << " sigma " << sigma;
    }
}

TEST(CudaBinarizeGrid, OtsuOfOneHistogramIsOpenCvsLevel) {
  for (uint32_t seed : {1u, 2u, 3u}) {
    cv::Mat gray, mask;
    cv::cvtColor(scene_bgr(20.f * seed, 5.f * seed, 0.3f * seed, seed), gray, cv::COLOR_BGR2GRAY);
    unsigned int hist[256] = {0};
    for (int y = 0; y < gray.rows; ++y)
      for (int x = 0; x < gray.cols; ++x) ++hist[gray.at<uint8_t>(y, x)];
    const double expected = cv::threshold(gray, mask, 0, 255, cv::THRESH_BINARY_INV | cv::THRESH_OTSU);
    EXPECT_EQ(ops::otsu_threshold(hist, static_cast<double>(gray.total())), static_cast<int>(expected));
  }
  unsigned int flat[256] = {0};
  flat[100] = 50;  // one grey level: no split, as OpenCV answers 0
  EXPECT_EQ(ops::otsu_threshold(flat, 50), 0);
}

TEST(CudaBinarizeGrid, MaskMatchesBinarizersOtsuOnTiltedNoisyPads) {
  for (float tilt : {0.f, 45.f})
    for (bool invert : {false, true})
      for (int side : {3, 5}) {
        cv::Mat gray;
        cv::cvtColor(scene_bgr(tilt, 6.f, 0.5f), gray, cv::COLOR_BGR2GRAY);
        EXPECT_TRUE(cuda_test::same_binarization(cpu_binarize(gray, side, 0.0, invert),
                                                 grid_binarize(gray, side, 0.0, invert)))
            << "tilt " << tilt << " invert " << invert << " blur " << side;
      }
}

namespace {

// The adaptive method's kernels, one call a thread each, on a given blurred image.
struct AdaptiveGrid {
  cv::Mat mean, mask;
  int offset = 0;
};

AdaptiveGrid grid_adaptive(const cv::Mat& blurred, int block, double least, double noise_factor, bool invert,
                           double most = 40.0) {
  AdaptiveGrid out;
  std::vector<int> rows(blurred.total());
  for (int y = 0; y < blurred.rows; ++y)
    for (int x = 0; x < blurred.cols; ++x) rows[y * blurred.cols + x] = ops::box_row_at(blurred.data, blurred.cols, block, x, y);
  out.mean.create(blurred.size(), CV_8UC1);
  for (int y = 0; y < blurred.rows; ++y)
    for (int x = 0; x < blurred.cols; ++x)
      out.mean.at<uint8_t>(y, x) = ops::box_column_at(rows.data(), blurred.cols, blurred.rows, block, x, y);
  unsigned int hist[256] = {0};
  for (int y = 0; y < blurred.rows; ++y)
    for (int x = 0; x < blurred.cols; ++x)
      if (ops::noise_sample(x, y)) ++hist[ops::abs_difference(blurred.at<uint8_t>(y, x), out.mean.at<uint8_t>(y, x))];
  out.offset =
      ops::adaptive_offset(hist, ops::noise_sample_count(blurred.cols, blurred.rows), least, noise_factor, most);
  out.mask.create(blurred.size(), CV_8UC1);
  for (int y = 0; y < blurred.rows; ++y)
    for (int x = 0; x < blurred.cols; ++x)
      out.mask.at<uint8_t>(y, x) =
          ops::adaptive_at(blurred.at<uint8_t>(y, x), out.mean.at<uint8_t>(y, x), out.offset, invert);
  return out;
}

cv::Mat textured_scene(uint32_t seed) {
  media::SceneParams p;
  p.diameter_px = 120.f;
  p.tilt_deg = 25.f;
  p.noise_sigma = 4.f;
  p.background = media::Background::Asphalt;
  p.seed = seed;
  cv::Mat gray;
  cv::cvtColor(media::render_scene(p).image, gray, cv::COLOR_BGR2GRAY);
  return gray;
}

}  // namespace

TEST(CudaBinarizeGrid, BoxMeanIsOpenCvsExactly) {
  const cv::Mat gray = textured_scene(1);
  for (int block : {3, 15, 31, 51}) {
    cv::Mat expected;
    cv::boxFilter(gray, expected, CV_8U, {block, block}, {-1, -1}, true, cv::BORDER_REPLICATE | cv::BORDER_ISOLATED);
    const AdaptiveGrid grid = grid_adaptive(gray, block, 10, 0, false);
    EXPECT_EQ(cv::countNonZero(grid.mean != expected), 0) << "block " << block;
  }
}

TEST(CudaBinarizeGrid, AdaptiveMaskIsBinarizersExactlyOnItsBlurredImage) {
  // From the same blurred image the kernels give the same mean, the same
  // noise-scaled offset and the same mask as vg::Binarizer, to the pixel.
  for (uint32_t seed : {1u, 2u})
    for (double factor : {0.0, 3.0})
      for (bool invert : {false, true}) {
        const cv::Mat gray = textured_scene(seed);
        BinarizeParams params;
        params.adaptive_noise_factor = factor;
        params.invert = invert;
        BinarizeResult cpu;
        Binarizer(params).run(gray, cpu);
        const AdaptiveGrid grid = grid_adaptive(cpu.blurred, params.adaptive_block | 1, params.adaptive_c, factor, invert,
                                                params.adaptive_max_offset);
        EXPECT_EQ(grid.offset, std::max(1, int(std::ceil(cpu.offset)))) << "seed " << seed << " factor " << factor;
        EXPECT_EQ(cv::countNonZero(grid.mask != cpu.mask), 0)
            << "seed " << seed << " factor " << factor << " invert " << invert;
        if (factor > 0) {
          EXPECT_GT(grid.offset, int(params.adaptive_c)) << "asphalt's grain raises the offset";
        }
      }
}

TEST(CudaBinarizeGrid, Otsu3IsBinarizersLowerThresholdForBothInkSides) {
  // One thread a lower threshold, then the first best: vg::otsu3_lower_threshold's scan.
  for (uint32_t seed : {1u, 2u, 3u, 4u}) {
    cv::Mat gray;
    cv::cvtColor(scene_bgr(20.f * seed, 5.f * seed, 0.3f * seed, seed), gray, cv::COLOR_BGR2GRAY);
    unsigned int hist[256] = {0};
    for (int y = 0; y < gray.rows; ++y)
      for (int x = 0; x < gray.cols; ++x) ++hist[gray.at<uint8_t>(y, x)];
    for (bool invert : {false, true}) {
      double n[257], s[257], best[256] = {0};
      ops::otsu3_prefix(hist, invert, n, s);
      for (int t1 = 1; t1 < 255; ++t1) best[t1] = ops::otsu3_best_for(n, s, t1);
      const int t = ops::otsu3_pick(best);
      cv::Mat side = gray.clone();
      if (invert) cv::bitwise_not(gray, side);
      EXPECT_EQ(t, vg::otsu3_lower_threshold(side)) << "seed " << seed << " invert " << invert;
      // The mask from the level is vg::Binarizer's (on the same image, unblurred).
      vg::BinarizeParams p;
      p.method = vg::ThresholdMethod::Otsu3;
      p.blur_size = 0;
      p.invert = invert;
      vg::BinarizeResult r;
      vg::Binarizer(p).run(gray, r);
      const int level = ops::otsu3_mask_level(t, invert);
      int wrong = 0;
      for (int y = 0; y < gray.rows; ++y)
        for (int x = 0; x < gray.cols; ++x)
          wrong += ops::threshold_at(gray.at<uint8_t>(y, x), level, invert) != r.mask.at<uint8_t>(y, x);
      EXPECT_EQ(wrong, 0) << "seed " << seed << " invert " << invert;
      EXPECT_EQ(invert ? level : level + 1, int(r.threshold)) << "the reported threshold";
    }
  }
}
