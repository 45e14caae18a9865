// The refinement of Hough segments on their gradients as the device does it
// (cuda/kernels/refine_ops.h), on the CPU, against vg::refine_on_gradients:
// the same answer (refined or dropped) and the same ends to the bit, for
// segments on drawn edges, random segments (on and off the image, short,
// long, along no edge), and every Hough line and outline side of the ring
// patches the segment finder makes.
#include "kernels/refine_ops.h"
#include "patch_scenes.h"
#include "vision/segment_finder.h"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <random>
#include <string>
#include <vector>

namespace ops = vg::cuda_ops;

namespace {

struct Tally {
  int refined = 0, dropped = 0;
};

// Both refinements of `seg` on (dx, dy): the same verdict and ends.
void expect_same_refinement(const cv::Mat& dx, const cv::Mat& dy, const cv::Vec4i& seg, const std::string& where,
                            Tally& tally) {
  cv::Vec4f want;
  const bool cpu = vg::refine_on_gradients(dx, dy, seg, want);
  const ops::Gradients g{dx.ptr<int16_t>(), dy.ptr<int16_t>(), int(dx.step1()), dx.cols, dx.rows};
  const ops::RefinedSegment got = ops::refine_segment(g, seg[0], seg[1], seg[2], seg[3]);
  ASSERT_EQ(cpu, got.ok == 1) << where << " segment " << seg;
  if (!cpu) {
    ++tally.dropped;
    return;
  }
  ++tally.refined;
  EXPECT_EQ(want[0], got.x0) << where << " segment " << seg;
  EXPECT_EQ(want[1], got.y0) << where << " segment " << seg;
  EXPECT_EQ(want[2], got.x1) << where << " segment " << seg;
  EXPECT_EQ(want[3], got.y1) << where << " segment " << seg;
}

// Filled shapes at random on a grainy ground, blurred, as a patch looks.
cv::Mat random_image(cv::Size size, std::mt19937& rng) {
  cv::Mat img(size, CV_8U, cv::Scalar(double(100 + rng() % 100)));
  std::uniform_int_distribution<int> ux(-10, size.width + 10), uy(-10, size.height + 10);
  for (int k = 0; k < 3 + int(rng() % 6); ++k) {
    const cv::Scalar ink(double(rng() % 256));
    if (rng() % 2) {
      const cv::Point pts[3] = {{ux(rng), uy(rng)}, {ux(rng), uy(rng)}, {ux(rng), uy(rng)}};
      cv::fillConvexPoly(img, pts, 3, ink, cv::LINE_AA);
    } else {
      cv::line(img, {ux(rng), uy(rng)}, {ux(rng), uy(rng)}, ink, 1 + int(rng() % 6), cv::LINE_AA);
    }
  }
  cv::Mat noise(size, CV_8U);
  cv::randn(noise, 0, 4);
  img += noise;
  cv::GaussianBlur(img, img, {5, 5}, 0.3 + 0.3 * double(rng() % 5));
  return img;
}

}  // namespace

TEST(CudaRefineGrid, DrawnEdgesAndRandomSegmentsAreRefinedAsTheCpuDoes) {
  std::mt19937 rng(11);
  Tally tally;
  for (int t = 0; t < 40; ++t) {
    const cv::Size size(40 + int(rng() % 200), 40 + int(rng() % 160));
    const cv::Mat img = random_image(size, rng);
    cv::Mat dx, dy, edges;
    cv::Sobel(img, dx, CV_16S, 1, 0, 3);
    cv::Sobel(img, dy, CV_16S, 0, 1, 3);
    cv::Canny(dx, dy, edges, 40, 100, true);
    std::vector<cv::Vec4i> segs;
    cv::HoughLinesP(edges, segs, 1.0, CV_PI / 180.0, 10, 6.0, 2.0);
    std::uniform_int_distribution<int> ux(-20, size.width + 20), uy(-20, size.height + 20);
    for (int k = 0; k < 60; ++k) segs.push_back({ux(rng), uy(rng), ux(rng), uy(rng)});
    segs.push_back({5, 5, 6, 5});    // shorter than two pixels
    segs.push_back({5, 5, 7, 5});    // two: the fewest steps
    segs.push_back({3, 3, 3, 3});    // no length
    for (const cv::Vec4i& s : segs)
      ASSERT_NO_FATAL_FAILURE(expect_same_refinement(dx, dy, s, "image " + std::to_string(t), tally));
  }
  // Both verdicts, many times: the comparison covered each path.
  EXPECT_GT(tally.refined, 1000);
  EXPECT_GT(tally.dropped, 300);
}

TEST(CudaRefineGrid, RingPatchesLinesAndOutlinesAreRefinedAsTheCpuDoes) {
  const vg::LandingParams params;
  const vg::SegmentFinder finder(params.segments);
  const int rn = params.segments.normalized_radius;
  Tally tally;
  vg::test::for_each_ring_patch(params, 8, [&](uint32_t seed, const vg::SegmentFinder::RingPatch& patch) {
    std::vector<cv::Vec4i> segs;
    cv::HoughLinesP(patch.edges, segs, 1.0, params.segments.hough_angle_step * CV_PI / 180.0,
                    params.segments.hough_threshold, params.segments.min_length * rn, params.segments.max_gap * rn);
    vg::outline_edges(patch.blurred, patch.disc, params.segments.min_length * rn, segs);
    for (const cv::Vec4i& s : segs)
      ASSERT_NO_FATAL_FAILURE(expect_same_refinement(patch.dx, patch.dy, s, "seed " + std::to_string(seed), tally));
  });
  EXPECT_GT(tally.refined, 150);
}
