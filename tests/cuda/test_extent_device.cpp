// The frame gate on a GPU (vg::cuda::CudaInkExtent) against vg::ink_extent:
// the same extent to the pixel on rendered and drawn masks. Skips, saying
// so, without a device, and then checks that run says "no CUDA device" and
// names vgsegmentfinder.
#include "cuda_extent.h"

#include <cuda_runtime.h>
#include "extent_masks.h"
#include "vision/segment_finder.h"

#include <gtest/gtest.h>

TEST(CudaInkExtent, TheExtentIsInkExtents) {
  if (const std::string missing = vg::cuda::device_missing(); !missing.empty())
    GTEST_SKIP() << "no CUDA device: skipped (" << missing << ")";
  vg::cuda::CudaInkExtent gpu;
  for (const extenttest::Case& c : extenttest::cases()) {
    int extent = -1;
    std::string error;
    ASSERT_TRUE(gpu.run(c.mask.data, int(c.mask.step), c.mask.cols, c.mask.rows, extent, error)) << error;
    EXPECT_EQ(extent, vg::ink_extent(c.mask)) << c.name << " " << c.mask.cols << "x" << c.mask.rows;
  }
}

TEST(CudaInkExtent, WithoutADeviceRunSaysSoAndNamesTheCpuElement) {
  if (vg::cuda::device_missing().empty()) GTEST_SKIP() << "a CUDA device answers: the no-device message is not reachable";
  vg::cuda::CudaInkExtent gpu;
  const cv::Mat mask(48, 64, CV_8U, cv::Scalar(0));
  int extent = 0;
  std::string error;
  EXPECT_FALSE(gpu.run(mask.data, 64, 64, 48, extent, error));
  EXPECT_NE(error.find("no CUDA device"), std::string::npos) << error;
  EXPECT_NE(error.find("vgsegmentfinder"), std::string::npos) << error;
}

// The gate queued ahead (vgcudasegmentfinder's launch), collected after a
// later wait: the same extent, and no wait of its own.
TEST(CudaInkExtent, TheExtentQueuedAheadIsTheSameAndCollectedWithoutAWait) {
  if (const std::string missing = vg::cuda::device_missing(); !missing.empty())
    GTEST_SKIP() << "no CUDA device: skipped (" << missing << ")";
  vg::cuda::CudaInkExtent gpu;
  for (const extenttest::Case& c : extenttest::cases()) {
    std::string error;
    ASSERT_TRUE(gpu.launch(c.mask.data, int(c.mask.step), c.mask.cols, c.mask.rows, error)) << error;
    EXPECT_TRUE(gpu.pending());
    std::string ignored;
    ASSERT_EQ(cudaStreamSynchronize(static_cast<cudaStream_t>(gpu.stream(ignored))), cudaSuccess);
    const unsigned long long before = vg::cuda::host_waits();
    int extent = -1;
    ASSERT_TRUE(gpu.collect(extent, error)) << error;
    EXPECT_EQ(vg::cuda::host_waits(), before) << c.name;
    EXPECT_EQ(extent, vg::ink_extent(c.mask)) << c.name;
  }
  int extent = 0;
  std::string error;
  EXPECT_FALSE(gpu.collect(extent, error)) << "nothing launched";
}
