// The CUDA lane masks on a GPU: the same two masks as vg::LaneFinder's CPU
// path, bit for bit (the grid test checks the functions; this, the kernels
// and their launches), for BGR, RGBA and gray frames, and the same lanes over
// a short drive. Skips, saying so, without a device.
#include "lanes_grid.h"
#include "road/road.h"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

namespace {

#define SKIP_WITHOUT_DEVICE()                                                        \
  do {                                                                               \
    const std::string problem = vg::cuda::device_problem();                          \
    if (!problem.empty()) GTEST_SKIP() << "no CUDA device: skipped (" << problem << ")"; \
  } while (0)

}  // namespace

TEST(CudaLanes, MasksAreTheCpusBitForBit) {
  SKIP_WITHOUT_DEVICE();
  const vgroad::RoadScene scene = vgtest::busy_road();
  const cv::Mat bgr = vgroad::render_road(scene, 5, 30);
  vg::LaneFinder finder = vgtest::lane_finder_for(scene);
  cv::Mat cpu_view, cpu_near;
  finder.make_masks(bgr, cpu_view, cpu_near);
  vg::cuda::CudaLaneMasks masks;
  std::string error;
  ASSERT_TRUE(masks.set_plan(vg::cuda::lane_plan(finder.mask_plan(), bgr.size()), error)) << error;
  cv::Mat rgba, gray, gray_bgr;
  cv::cvtColor(bgr, rgba, cv::COLOR_BGR2RGBA);
  cv::cvtColor(bgr, gray, cv::COLOR_BGR2GRAY);
  cv::cvtColor(gray, gray_bgr, cv::COLOR_GRAY2BGR);
  struct Case { const cv::Mat* image; vg::cuda::FrameLayout layout; const cv::Mat* reference; };
  cv::Mat gray_view, gray_near;
  finder.make_masks(gray_bgr, gray_view, gray_near);
  for (const Case& c : {Case{&bgr, vg::cuda::FrameLayout::BGR, &bgr}, Case{&rgba, vg::cuda::FrameLayout::RGBA, &bgr},
                        Case{&gray, vg::cuda::FrameLayout::Gray8, &gray_bgr}}) {
    cv::Mat view(cpu_view.size(), CV_8U), near(cpu_near.size(), CV_8U);
    vg::cuda::HostFrame f{c.layout, c.image->cols, c.image->rows, c.image->data, static_cast<int>(c.image->step)};
    ASSERT_TRUE(masks.run(f, view.data, near.data, error)) << error;
    const cv::Mat& want_view = c.reference == &bgr ? cpu_view : gray_view;
    const cv::Mat& want_near = c.reference == &bgr ? cpu_near : gray_near;
    EXPECT_EQ(cv::countNonZero(view != want_view), 0) << int(c.layout);
    EXPECT_EQ(cv::countNonZero(near != want_near), 0) << int(c.layout);
  }
}

TEST(CudaLanes, TheSameLanesOverADrive) {
  SKIP_WITHOUT_DEVICE();
  vgroad::RoadScene scene = vgtest::busy_road();
  vg::LaneFinder cpu = vgtest::lane_finder_for(scene), gpu = vgtest::lane_finder_for(scene);
  vg::cuda::CudaLaneMasks masks;
  std::string error;
  ASSERT_TRUE(masks.set_plan(vg::cuda::lane_plan(gpu.mask_plan(), scene.size), error)) << error;
  const vg::LaneMaskPlan& plan = gpu.mask_plan();
  cv::Mat view(plan.birds_eye_size, CV_8U), near(plan.near_size, CV_8U);
  for (int f = 0; f < 10; ++f) {
    scene.travelled_m = 2.5 * f;
    const cv::Mat frame = vgroad::render_road(scene, 5, 30);
    ASSERT_TRUE(masks.run({vg::cuda::FrameLayout::BGR, frame.cols, frame.rows, frame.data, int(frame.step)},
                          view.data, near.data, error)) << error;
    const auto a = cpu.find(frame);
    const auto b = gpu.find_in_masks(view, near);
    ASSERT_EQ(a.has_value(), b.has_value()) << "frame " << f;
    if (!a) continue;
    EXPECT_EQ(a->offset_m, b->offset_m) << "frame " << f;
    EXPECT_EQ(a->radius_m, b->radius_m) << "frame " << f;
  }
}

TEST(CudaLanes, AFrameOfAnotherSizeIsRefused) {
  SKIP_WITHOUT_DEVICE();
  const vgroad::RoadScene scene = vgtest::busy_road();
  vg::LaneFinder finder = vgtest::lane_finder_for(scene);
  vg::cuda::CudaLaneMasks masks;
  std::string error;
  ASSERT_TRUE(masks.set_plan(vg::cuda::lane_plan(finder.mask_plan(), scene.size), error)) << error;
  const cv::Mat small(100, 100, CV_8UC3, cv::Scalar::all(0));
  uint8_t out[16];
  EXPECT_FALSE(masks.run({vg::cuda::FrameLayout::BGR, 100, 100, small.data, 300}, out, out, error));
  EXPECT_NE(error.find("plan is for 960x540"), std::string::npos) << error;
}

TEST(CudaLanes, WithoutADeviceSetPlanSaysSoAndNamesTheCpuElement) {
  const std::string problem = vg::cuda::device_problem();
  if (problem.empty()) GTEST_SKIP() << "a CUDA device answers: the no-device message is not reachable here";
  const vgroad::RoadScene scene = vgtest::busy_road();
  vg::LaneFinder finder = vgtest::lane_finder_for(scene);
  vg::cuda::CudaLaneMasks masks;
  std::string error;
  EXPECT_FALSE(masks.set_plan(vg::cuda::lane_plan(finder.mask_plan(), scene.size), error));
  EXPECT_NE(error.find("no CUDA device"), std::string::npos) << error;
  EXPECT_NE(error.find("vglanefinder"), std::string::npos) << error;
}
