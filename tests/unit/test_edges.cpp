// The segment finder's area downscale against cv::resize(INTER_AREA), and the
// box mean against cv::boxFilter, on rendered scenes and noise: the same pixels.
#include "scene/scene.h"
#include "vision/edges.h"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

using namespace vg;

namespace {

cv::Mat scene_gray(uint32_t seed, bool pad, cv::Size size = {640, 480}) {
  media::SceneParams p;
  p.frame = size;
  p.pattern = pad ? std::optional<Pattern>(Pattern::Triangles) : std::nullopt;
  p.diameter_px = 0.4f * size.height;
  p.center = {0.5f * size.width, 0.5f * size.height};
  p.noise_sigma = 3.f + float(seed % 3);
  p.distractors = 6;
  p.blur_sigma = 0.5f * float(seed % 2);
  p.seed = seed;
  cv::Mat g;
  cv::cvtColor(media::render_scene(p).image, g, cv::COLOR_BGR2GRAY);
  return g;
}

int differing(const cv::Mat& a, const cv::Mat& b) {
  cv::Mat d;
  cv::compare(a, b, d, cv::CMP_NE);
  return cv::countNonZero(d);
}

}  // namespace

TEST(Edges, DownscaleAreaIsInterAreas) {
  // The frame fallback's factors (frames to 240 px a side) and odd sizes,
  // whose last partial block goes to OpenCV.
  const std::pair<cv::Size, int> cases[] = {{{640, 480}, 2}, {{640, 480}, 3}, {{640, 480}, 4}, {{640, 480}, 5},
                                            {{1280, 720}, 6}, {{1920, 1080}, 8}, {{643, 481}, 3}, {{643, 481}, 4}};
  for (const auto& [size, factor] : cases) {
    const cv::Mat g = scene_gray(uint32_t(factor), true, size);
    cv::Mat ours, theirs;
    downscale_area(g, factor, ours);
    cv::resize(g, theirs, {}, 1.0 / factor, 1.0 / factor, cv::INTER_AREA);
    ASSERT_EQ(ours.size(), theirs.size()) << size << " factor " << factor;
    EXPECT_EQ(differing(ours, theirs), 0) << size << " factor " << factor;
  }
}

TEST(Edges, BoxMeanIsBoxFilter) {
  // Every window up to 31 (ours: 16-bit sums to 15, 32-bit windows of
  // 16-bit sums to 31) and one wider (OpenCV's), on rendered scenes,
  // on noise, on white and black (the largest and smallest sums), on odd
  // sizes from one pixel up, and on views into a larger image (isolated: the
  // view's own edges are repeated, not the pixels around it).
  cv::RNG rng(7);
  std::vector<cv::Mat> images = {scene_gray(1, true), scene_gray(2, false, {643, 481})};
  cv::Mat noise(97, 131, CV_8U);
  rng.fill(noise, cv::RNG::UNIFORM, 0, 256);
  images.push_back(noise);
  images.push_back(cv::Mat(40, 50, CV_8U, cv::Scalar(255)));
  images.push_back(cv::Mat(33, 17, CV_8U, cv::Scalar(0)));
  for (cv::Size s : {cv::Size(1, 1), cv::Size(1, 9), cv::Size(9, 1), cv::Size(5, 3), cv::Size(15, 16), cv::Size(17, 31)}) {
    cv::Mat m(s, CV_8U);
    rng.fill(m, cv::RNG::UNIFORM, 0, 256);
    images.push_back(m);
  }
  images.push_back(images[0](cv::Rect(101, 57, 77, 63)));
  for (const cv::Mat& g : images)
    for (int k = 1; k <= 33; k += 2) {
      cv::Mat ours, theirs;
      box_mean(g, k, ours);
      cv::boxFilter(g, theirs, CV_8U, {k, k}, {-1, -1}, true, cv::BORDER_REPLICATE | cv::BORDER_ISOLATED);
      ASSERT_EQ(ours.size(), theirs.size());
      EXPECT_EQ(differing(ours, theirs), 0) << g.size() << " k " << k;
    }
}

TEST(Edges, BoxMeanRejectsEvenWindows) {
  const cv::Mat g(20, 20, CV_8U, cv::Scalar(3));
  cv::Mat out;
  EXPECT_THROW(box_mean(g, 4, out), cv::Exception);
  EXPECT_THROW(box_mean(g, 0, out), cv::Exception);
}

TEST(Edges, Gaussian3IsGaussianBlur) {
  // Rendered scenes, noise, white, sizes from one pixel up, and views into a
  // larger image at its corners, edges and inside: the pixels around a view
  // are read, as OpenCV reads them. (On a view, OpenCV's own rounding is off
  // by one level in places, so the truth for a view is OpenCV's blur of a
  // copy of the view and the pixel around it, cut back to the view.)
  cv::RNG rng(11);
  const cv::Mat big = scene_gray(3, true);
  std::vector<cv::Mat> images = {big, scene_gray(4, false, {643, 481}), cv::Mat(21, 37, CV_8U, cv::Scalar(255))};
  for (cv::Size s : {cv::Size(1, 1), cv::Size(1, 7), cv::Size(7, 1), cv::Size(2, 2), cv::Size(17, 16), cv::Size(33, 5)}) {
    cv::Mat m(s, CV_8U);
    rng.fill(m, cv::RNG::UNIFORM, 0, 256);
    images.push_back(m);
  }
  for (cv::Rect r : {cv::Rect(0, 0, 50, 40), cv::Rect(101, 57, 77, 63), cv::Rect(590, 440, 50, 40),
                     cv::Rect(0, 200, 640, 1), cv::Rect(300, 0, 1, 480), cv::Rect(17, 1, 33, 478)})
    images.push_back(big(r));
  for (const cv::Mat& g : images) {
    cv::Mat ours, theirs;
    gaussian3(g, ours);
    cv::Size whole;
    cv::Point ofs;
    g.locateROI(whole, ofs);
    const int top = std::min(1, ofs.y), left = std::min(1, ofs.x);
    const int bottom = std::min(1, whole.height - ofs.y - g.rows), right = std::min(1, whole.width - ofs.x - g.cols);
    cv::Mat around = g;
    around.adjustROI(top, bottom, left, right);
    cv::GaussianBlur(around.clone(), theirs, {3, 3}, 0, 0, cv::BORDER_REPLICATE);
    theirs = theirs(cv::Rect(left, top, g.cols, g.rows));
    ASSERT_EQ(ours.size(), theirs.size());
    EXPECT_EQ(differing(ours, theirs), 0) << g.size();
  }
}

TEST(Edges, CannyL1IsCanny) {
  // The frame fallback's gradients (downscaled, blurred scenes), raw noise,
  // flat images, sizes from one pixel up, and thresholds low to high, in
  // either order and fractional: the same edges as cv::Canny.
  cv::RNG rng(13);
  std::vector<cv::Mat> images;
  for (uint32_t seed = 1; seed <= 4; ++seed) {
    cv::Mat small;
    downscale_area(scene_gray(seed, seed % 2 == 1), 3, small);
    cv::GaussianBlur(small, small, {5, 5}, 0);
    images.push_back(small);
  }
  images.push_back(scene_gray(5, true));
  for (cv::Size s : {cv::Size(1, 1), cv::Size(2, 3), cv::Size(7, 1), cv::Size(1, 9), cv::Size(9, 8), cv::Size(17, 5),
                     cv::Size(33, 31)}) {
    cv::Mat m(s, CV_8U);
    rng.fill(m, cv::RNG::UNIFORM, 0, 256);
    images.push_back(m);
  }
  images.push_back(cv::Mat(20, 30, CV_8U, cv::Scalar(90)));
  const std::pair<double, double> thresholds[] = {{60, 150}, {20, 50}, {100, 300}, {150, 60}, {0, 0},
                                                  {39.7, 99.2}, {500, 900}, {-5, 10}};
  int checked = 0;
  for (const cv::Mat& g : images) {
    cv::Mat dx, dy;
    cv::Sobel(g, dx, CV_16S, 1, 0, 3);
    cv::Sobel(g, dy, CV_16S, 0, 1, 3);
    for (const auto& [low, high] : thresholds) {
      cv::Mat ours, theirs;
      canny_l1(dx, dy, low, high, ours);
      cv::Canny(dx, dy, theirs, low, high, false);
      ASSERT_EQ(ours.size(), theirs.size());
      EXPECT_EQ(differing(ours, theirs), 0) << g.size() << " thresholds " << low << ", " << high;
      checked += cv::countNonZero(theirs) > 0;
    }
  }
  EXPECT_GT(checked, 30) << "most cases must have edges to compare";
}
