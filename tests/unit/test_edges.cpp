// The segment finder's area downscale against cv::resize(INTER_AREA), on
// rendered scenes at the frame fallback's factors: the same pixels.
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
