// The frame gate's kernels (cuda/kernels/extent_ops.h, after the labelling of
// label_ops.h) run on the CPU over whole masks, the threads in a shuffled
// order, against vg::ink_extent: the same extent to the pixel, and so the
// same answer from SegmentFinder::frame_search_wanted. Needs no GPU.
#include "extent_masks.h"
#include "kernels/extent_ops.h"
#include "label_grid.h"
#include "vision/segment_finder.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

namespace ops = vg::cuda_ops;

namespace {

int grid_extent(const cv::Mat& mask, uint32_t seed) {
  const int cw = ops::extent_cells(mask.cols), ch = ops::extent_cells(mask.rows);
  cv::Mat cells(ch, cw, CV_8U);
  for (int i : vg::test::thread_order(cw * ch, seed))  // the cells kernel
    cells.data[i] = ops::extent_cell(mask.data, int(mask.step), mask.cols, mask.rows, i % cw, i / cw);
  const std::vector<int> order = vg::test::thread_order(cw * ch, seed + 1);
  const std::vector<int> labels = vg::test::grid_labels(cells, true, order);
  std::vector<ops::ExtentBox> boxes(size_t(cw) * ch);
  for (ops::ExtentBox& b : boxes) ops::extent_box_reset(b);
  for (int i : order) {  // the box kernel: atomic min and max
    const int root = labels[size_t(i)];
    if (root == ops::kNoLabel) continue;
    ops::ExtentBox& b = boxes[size_t(root)];
    b.x0 = std::min(b.x0, i % cw), b.y0 = std::min(b.y0, i / cw);
    b.x1 = std::max(b.x1, i % cw), b.y1 = std::max(b.y1, i / cw);
  }
  int extent = 0;
  for (int i : order)  // the extent kernel, one thread a root: atomic max
    if (labels[size_t(i)] == i) extent = std::max(extent, ops::region_extent(boxes[size_t(i)], mask.cols, mask.rows));
  return extent;
}

}  // namespace

TEST(CudaExtentGrid, TheExtentIsInkExtents) {
  int nonzero = 0;
  for (const extenttest::Case& c : extenttest::cases()) {
    const int cpu = vg::ink_extent(c.mask);
    EXPECT_EQ(grid_extent(c.mask, 1), cpu) << c.name << " " << c.mask.cols << "x" << c.mask.rows;
    EXPECT_EQ(grid_extent(c.mask, 77), cpu) << c.name << ": another thread order";
    nonzero += cpu > 0;
  }
  EXPECT_GE(nonzero, 7);  // every mask but the empty one has ink
}

TEST(CudaExtentGrid, DrawnShapesHaveTheirExtent) {
  // A 2 px line from (10, 10) to (150, 90): cells 2..37 across, 141 px plus
  // its cells' slack; the bar along the right edge: the frame's height.
  const std::vector<extenttest::Case> all = extenttest::cases();
  const extenttest::Case& drawn = all[6];
  EXPECT_EQ(grid_extent(drawn.mask, 3), drawn.mask.rows);
  cv::Mat line = cv::Mat::zeros(203, 301, CV_8U);
  cv::line(line, {10, 10}, {150, 90}, cv::Scalar(255), 2);
  const int e = grid_extent(line, 5);
  EXPECT_GE(e, 141);
  EXPECT_LE(e, 141 + 6);
  EXPECT_EQ(grid_extent(all[7].mask, 1), 0);
}

TEST(CudaExtentGrid, TheGateSaysWhatTheCpusSays) {
  const vg::SegmentFinder finder;
  int searched = 0, skipped = 0;
  for (const extenttest::Case& c : extenttest::cases()) {
    const int need = int(std::ceil(finder.params().frame_min_extent * float(std::min(c.mask.cols, c.mask.rows))));
    const bool wanted = grid_extent(c.mask, 9) >= need;
    EXPECT_EQ(wanted, finder.frame_search_wanted(c.mask)) << c.name;
    (wanted ? searched : skipped)++;
  }
  EXPECT_GT(searched, 0);  // the pads larger than the frame
  EXPECT_GT(skipped, 0);   // the far pads on a textured ground
}
