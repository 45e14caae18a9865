// The lane kernels' per-thread functions (cuda/kernels/lane_ops.h) over whole
// frames on the CPU, against OpenCV and vg::LaneFinder: HSV on every 8-bit
// colour, the remap on a road frame, both masks bit for bit, and the lanes
// found from them. Needs no GPU, so the kernels' logic is checked in every CI run.
#include "lanes_grid.h"
#include "road/road.h"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <cstring>

using namespace vg::cuda_ops;

namespace {

int count_different(const cv::Mat& a, const cv::Mat& b) {
  cv::Mat d;
  cv::compare(a, b, d, cv::CMP_NE);
  return cv::countNonZero(d.reshape(1));
}

}  // namespace

TEST(LaneGrid, HsvOfEveryEightBitColourIsOpenCvs) {
  cv::Mat bgr(4096, 4096, CV_8UC3);
  for (int i = 0; i < 1 << 24; ++i) {
    uint8_t* p = bgr.data + 3L * i;
    p[0] = uint8_t(i), p[1] = uint8_t(i >> 8), p[2] = uint8_t(i >> 16);
  }
  cv::Mat hsv;
  cv::cvtColor(bgr, hsv, cv::COLOR_BGR2HSV);
  HsvTables t;
  make_hsv_tables(t);
  long wrong = 0;
  for (int i = 0; i < 1 << 24; ++i) {
    const uint8_t* p = bgr.data + 3L * i;
    const uint8_t* q = hsv.data + 3L * i;
    int h, s, v;
    bgr_to_hsv(p[0], p[1], p[2], t.sdiv, t.hdiv, h, s, v);
    wrong += h != q[0] || s != q[1] || v != q[2];
  }
  EXPECT_EQ(wrong, 0);
}

TEST(LaneGrid, RemapIsCvRemapsToTheByte) {
  const vgroad::RoadScene scene = vgtest::busy_road();
  const cv::Mat frame = vgroad::render_road(scene, 5, 30);
  const vg::LaneFinder finder = vgtest::lane_finder_for(scene);
  const vg::LaneMaskPlan& plan = finder.mask_plan();
  cv::Mat expected;
  cv::remap(frame, expected, plan.map1, plan.map2, cv::INTER_LINEAR, cv::BORDER_CONSTANT);
  static int32_t table[kRemapTableEntries];
  make_bilinear_table(table);
  cv::Mat view(plan.birds_eye_size, CV_8UC3);
  for (int y = 0; y < view.rows; ++y)
    for (int x = 0; x < view.cols; ++x) {
      const cv::Vec2s xy = plan.map1.at<cv::Vec2s>(y, x);
      remap_linear_at(frame.data, int(frame.step), 3, frame.cols, frame.rows, xy[0], xy[1], plan.map2.at<uint16_t>(y, x),
                      table, view.ptr<uint8_t>(y) + 3 * x);
    }
  EXPECT_EQ(count_different(view, expected), 0);
  // The view reaches past the frame's sides (black there): the border rule is exercised.
  EXPECT_GT(cv::countNonZero(expected.reshape(1) == 0), 0);
}

TEST(LaneGrid, BothMasksAreTheFindersBitForBit) {
  for (bool extras : {false, true}) {
    vg::LaneFinderOptions options;
    if (extras) {  // the ridge and the gradient bits too
      options.ridge_min = 20;
      options.mask.gradient_min = 60;
    }
    const vgroad::RoadScene scene = vgtest::busy_road();
    const cv::Mat frame = vgroad::render_road(scene, 5, 30);
    const vg::LaneFinder finder = vgtest::lane_finder_for(scene, options);
    cv::Mat cpu_view, cpu_near, grid_view, grid_near;
    finder.make_masks(frame, cpu_view, cpu_near);
    vgtest::grid_lane_masks(finder.mask_plan(), frame, {3, 2}, grid_view, grid_near);
    EXPECT_EQ(count_different(grid_view, cpu_view), 0) << "extras " << extras;
    EXPECT_EQ(count_different(grid_near, cpu_near), 0) << "extras " << extras;
    EXPECT_GT(cv::countNonZero(cpu_view), 500);  // paint was there to find
    if (extras) {
      cv::Mat ridge = (cpu_view & vg::kLaneMaskRidge), gradient = (cpu_view & vg::kLaneMaskGradient);
      EXPECT_GT(cv::countNonZero(ridge), 0);
      EXPECT_GT(cv::countNonZero(gradient), 0);
    }
  }
}

TEST(LaneGrid, RgbOrderFramesGiveTheSameMasks) {
  const vgroad::RoadScene scene = vgtest::busy_road();
  const cv::Mat bgr = vgroad::render_road(scene, 5, 30);
  cv::Mat rgba;
  cv::cvtColor(bgr, rgba, cv::COLOR_BGR2RGBA);
  const vg::LaneFinder finder = vgtest::lane_finder_for(scene);
  cv::Mat from_bgr_view, from_bgr_near, from_rgba_view, from_rgba_near;
  vgtest::grid_lane_masks(finder.mask_plan(), bgr, {3, 2}, from_bgr_view, from_bgr_near);
  vgtest::grid_lane_masks(finder.mask_plan(), rgba, {4, 0}, from_rgba_view, from_rgba_near);
  EXPECT_EQ(count_different(from_bgr_view, from_rgba_view), 0);
  EXPECT_EQ(count_different(from_bgr_near, from_rgba_near), 0);
}

TEST(LaneGrid, LanesFromTheGridMasksAreTheFinders) {
  // Over a short drive: the same lanes, frame by frame, from either masks.
  vgroad::RoadScene scene = vgtest::busy_road();
  vg::LaneFinder cpu = vgtest::lane_finder_for(scene), grid = vgtest::lane_finder_for(scene);
  for (int f = 0; f < 6; ++f) {
    scene.travelled_m = 2.5 * f;
    const cv::Mat frame = vgroad::render_road(scene, 5, 30);
    cv::Mat view, near;
    vgtest::grid_lane_masks(grid.mask_plan(), frame, {3, 2}, view, near);
    const auto a = cpu.find(frame);
    const auto b = grid.find_in_masks(view, near);
    ASSERT_EQ(a.has_value(), b.has_value()) << "frame " << f;
    ASSERT_TRUE(a) << "frame " << f;
    ASSERT_TRUE(a->left && b->left && a->right && b->right) << "frame " << f;
    EXPECT_EQ(a->left->fit_m.c, b->left->fit_m.c);
    EXPECT_EQ(a->right->fit_m.a, b->right->fit_m.a);
    EXPECT_EQ(a->offset_m, b->offset_m);
    EXPECT_EQ(a->radius_m, b->radius_m);
    EXPECT_EQ(a->left->type, b->left->type);
    EXPECT_EQ(a->right->color, b->right->color);
  }
}
