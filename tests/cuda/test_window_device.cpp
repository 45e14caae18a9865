// A window of a gray image copied down from the GPU (vg::cuda::CudaGrayWindow,
// what vgcudasegmentfinder copies of a tracked frame's gray): the window's
// pixels are the image's, landed by a later wait on the stream with no wait
// of its own; made whole, every pixel is. Skips, saying so, without a device.
#include "cuda_window.h"

#include <cuda_runtime.h>
#include "cuda_binarize.h"

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

namespace {

struct DeviceImage {
  void* ptr = nullptr;
  explicit DeviceImage(const cv::Mat& image) {
    const size_t bytes = image.total();
    if (cudaMalloc(&ptr, bytes) == cudaSuccess) cudaMemcpy(ptr, image.data, bytes, cudaMemcpyHostToDevice);
  }
  ~DeviceImage() { cudaFree(ptr); }
  const uint8_t* data() const { return static_cast<const uint8_t*>(ptr); }
};

cv::Mat noise(cv::Size size, int seed) {
  cv::Mat image(size, CV_8U);
  cv::RNG rng(static_cast<uint64_t>(seed));
  rng.fill(image, cv::RNG::UNIFORM, 0, 256);
  return image;
}

}  // namespace

TEST(CudaGrayWindow, TheWindowLandsWithTheStreamsNextWaitAndComesDownAlone) {
  if (const std::string missing = vg::cuda::device_missing(); !missing.empty())
    GTEST_SKIP() << "no CUDA device: skipped (" << missing << ")";
  const cv::Size size(320, 200);
  const cv::Mat first = noise(size, 1), second = noise(size, 2);
  DeviceImage a(first), b(second);
  ASSERT_NE(a.ptr, nullptr);
  ASSERT_NE(b.ptr, nullptr);
  vg::cuda::CudaGrayWindow window;
  std::string error;
  // The whole first image, then a window of the second: outside the
  // window the host image keeps the first's pixels.
  ASSERT_TRUE(window.launch(a.data(), size.width, size.height, 0, 0, size.width, size.height, error)) << error;
  ASSERT_TRUE(window.land(error)) << error;
  const cv::Rect box(37, 21, 101, 77);
  ASSERT_TRUE(window.launch(b.data(), size.width, size.height, box.x, box.y, box.width, box.height, error)) << error;
  std::string ignored;
  ASSERT_EQ(cudaStreamSynchronize(static_cast<cudaStream_t>(window.stream(ignored))), cudaSuccess);
  const unsigned long long waits = vg::cuda::host_waits();
  ASSERT_TRUE(window.land(error)) << error;
  EXPECT_EQ(vg::cuda::host_waits(), waits) << "the window landed with the stream's wait: no wait of its own";
  const cv::Mat host(size, CV_8U, const_cast<uint8_t*>(window.host()));
  EXPECT_EQ(cv::countNonZero(host(box) != second(box)), 0) << "the window is the second image's";
  cv::Mat outside = cv::Mat::ones(size, CV_8U);
  outside(box).setTo(0);
  EXPECT_EQ(cv::countNonZero((host != first) & outside), 0) << "outside the window nothing came down";
  EXPECT_EQ(window.bytes_down(), static_cast<unsigned long long>(size.area() + box.area()));
  // Made whole: every pixel the second image's.
  ASSERT_TRUE(window.complete(error)) << error;
  EXPECT_EQ(cv::countNonZero(host != second), 0);
  EXPECT_EQ(window.bytes_down(), static_cast<unsigned long long>(2 * size.area()));
}

TEST(CudaGrayWindow, AWindowOffTheFrameIsRefused) {
  if (const std::string missing = vg::cuda::device_missing(); !missing.empty())
    GTEST_SKIP() << "no CUDA device: skipped (" << missing << ")";
  const cv::Mat image = noise({64, 48}, 3);
  DeviceImage d(image);
  vg::cuda::CudaGrayWindow window;
  std::string error;
  EXPECT_FALSE(window.launch(d.data(), 64, 48, 40, 0, 30, 10, error));
  EXPECT_NE(error.find("off the frame"), std::string::npos) << error;
  error.clear();
  EXPECT_FALSE(window.land(error)) << "nothing launched";
}
