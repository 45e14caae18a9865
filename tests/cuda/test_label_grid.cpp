// The ring finder's per-thread functions (cuda/kernels/label_ops.h) run on
// the CPU over the whole grid, the threads in a shuffled order (as a GPU may
// run them), against OpenCV's connected components and vg::EllipseFinder.
// Needs no GPU.
#include "kernels/label_ops.h"
#include "label_grid.h"

#include "vision/binarize.h"
#include "vision/ellipse_finder.h"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <map>
#include <numeric>
#include <random>
#include <vector>

namespace ops = vg::cuda_ops;

namespace {

// The three labelling kernels, one call a thread, threads in a random order.
std::vector<int> grid_labels(const cv::Mat& mask, bool ink, uint32_t seed) {
  return vg::test::grid_labels(mask, ink, vg::test::thread_order(mask.cols * mask.rows, seed));
}

// A textured mask with rings, blobs and speckle.
cv::Mat test_mask(uint32_t seed) {
  cv::Mat gray(240, 320, CV_8UC1);
  cv::RNG rng(seed);
  rng.fill(gray, cv::RNG::UNIFORM, 0, 256);
  cv::GaussianBlur(gray, gray, {0, 0}, 2.0);
  cv::Mat mask;
  cv::threshold(gray, mask, 120, 255, cv::THRESH_BINARY_INV);
  cv::circle(mask, {160, 120}, 60, cv::Scalar(0), cv::FILLED);
  cv::circle(mask, {160, 120}, 55, cv::Scalar(255), 8);
  cv::ellipse(mask, {{70, 70}, {70, 40}, 30}, cv::Scalar(255), 5);
  return mask;
}

}  // namespace

TEST(CudaLabelGrid, InkComponentsAreOpenCvsEightConnectedOnes) {
  for (uint32_t seed : {1u, 2u, 3u}) {
    const cv::Mat mask = test_mask(seed);
    const std::vector<int> ours = grid_labels(mask, true, seed);
    cv::Mat theirs;
    const int count = cv::connectedComponents(mask, theirs, 8, CV_32S);
    // The same partition: one of our roots for each of their labels, and back.
    std::map<int, int> to_theirs, to_ours;
    bool same = true;
    for (int i = 0; i < mask.cols * mask.rows && same; ++i) {
      const int t = theirs.at<int>(i / mask.cols, i % mask.cols), o = ours[size_t(i)];
      if (t == 0) {
        same = o == ops::kNoLabel;
        continue;
      }
      same = o != ops::kNoLabel && to_theirs.emplace(o, t).first->second == t && to_ours.emplace(t, o).first->second == o;
      // A component's root is its first pixel in scan order.
      same = same && o <= i;
    }
    EXPECT_TRUE(same) << "seed " << seed;
    EXPECT_EQ(int(to_ours.size()), count - 1) << "seed " << seed;
  }
}

TEST(CudaLabelGrid, BackgroundComponentsAreFourConnectedAndOrderFree) {
  const cv::Mat mask = test_mask(4);
  cv::Mat inverse = ~mask;
  cv::Mat theirs;
  const int count = cv::connectedComponents(inverse, theirs, 4, CV_32S);
  const std::vector<int> a = grid_labels(mask, false, 1), b = grid_labels(mask, false, 99);
  EXPECT_EQ(a, b) << "the labels do not depend on the threads' order";
  std::map<int, int> seen;
  for (int i = 0; i < mask.cols * mask.rows; ++i)
    if (a[size_t(i)] != ops::kNoLabel) seen.emplace(a[size_t(i)], theirs.at<int>(i / mask.cols, i % mask.cols));
  EXPECT_EQ(int(seen.size()), count - 1);
}

TEST(CudaLabelGrid, RingFromItsInkAndHoleMomentsIsTheEllipseFindersRing) {
  // A rendered ring, tilted: the ink component's moments plus its hole's are
  // the filled outer ellipse's, the hole's alone the inner one's.
  cv::Mat gray(240, 320, CV_8UC1, cv::Scalar(220));
  const cv::RotatedRect outer({161.3f, 118.6f}, {150.f, 104.f}, 25.f), inner({161.3f, 118.6f}, {126.f, 87.4f}, 25.f);
  cv::ellipse(gray, outer, cv::Scalar(30), cv::FILLED, cv::LINE_AA);
  cv::ellipse(gray, inner, cv::Scalar(220), cv::FILLED, cv::LINE_AA);
  vg::BinarizeResult bin;
  vg::Binarizer().run(gray, bin);
  const std::vector<vg::Ellipse> rings = vg::EllipseFinder().run(bin.mask);
  ASSERT_EQ(rings.size(), 1u);

  const std::vector<int> ink = grid_labels(bin.mask, true, 7), paper = grid_labels(bin.mask, false, 7);
  std::map<int, ops::ComponentMoments> ink_m, paper_m;
  const int w = bin.mask.cols, h = bin.mask.rows;
  for (int i = 0; i < w * h; ++i) {
    const int x = i % w, y = i / w;
    for (auto [labels, table] : {std::pair{&ink, &ink_m}, std::pair{&paper, &paper_m}}) {
      const int l = (*labels)[size_t(i)];
      if (l == ops::kNoLabel) continue;
      ops::ComponentMoments& m = (*table)[l];
      const ops::PixelTerms t = ops::pixel_terms(x, y);
      m.m00 += t.m00, m.m10 += t.m10, m.m01 += t.m01, m.m20 += t.m20, m.m11 += t.m11, m.m02 += t.m02;
      m.touches_edge = m.touches_edge || ops::on_edge(x, y, w, h);
    }
  }
  ASSERT_EQ(ink_m.size(), 1u);
  // The hole: the background component that does not touch the frame's edge.
  const ops::ComponentMoments* hole = nullptr;
  for (const auto& [label, m] : paper_m)
    if (!m.touches_edge) hole = &m;
  ASSERT_NE(hole, nullptr);
  ops::ComponentMoments filled = ink_m.begin()->second;
  filled.m00 += hole->m00, filled.m10 += hole->m10, filled.m01 += hole->m01;
  filled.m20 += hole->m20, filled.m11 += hole->m11, filled.m02 += hole->m02;
  float cx, cy, width, height, angle, icx, icy, iw, ih, ia;
  ASSERT_TRUE(ops::moments_ellipse(filled, cx, cy, width, height, angle));
  ASSERT_TRUE(ops::moments_ellipse(*hole, icx, icy, iw, ih, ia));
  const vg::Ellipse& ring = rings[0];
  EXPECT_NEAR(cx, ring.center.x, 0.3);
  EXPECT_NEAR(cy, ring.center.y, 0.3);
  // Moments measure the filled region to the pixels' outer edge; the fit runs
  // through the boundary pixels' centres: half a pixel apart, or about.
  EXPECT_NEAR(0.25f * (width + height), ring.mean_radius(), 1.0);
  EXPECT_NEAR(0.25f * (iw + ih), ring.inner_radius, 1.0);
  EXPECT_NEAR(width / height, std::max(ring.axes.width, ring.axes.height) / std::min(ring.axes.width, ring.axes.height), 0.02);
}
