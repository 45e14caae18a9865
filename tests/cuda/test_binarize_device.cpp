// The real binarize kernels on the GPU against vg::Binarizer, with the
// tolerances of binarize_compare.h. Skips when no CUDA device answers; then
// checks that the stage says so instead of failing obscurely.
#include "cuda_binarize.h"

#include "binarize_compare.h"
#include "scene/scene.h"
#include "vision/binarize.h"

#include <cuda_runtime.h>
#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>

using namespace vg;

namespace {

cv::Mat scene_bgr(float tilt_deg, cv::Size frame = {640, 480}) {
  media::SceneParams p;
  p.frame = frame;
  p.center = {frame.width / 2.f - 0.5f, frame.height / 2.f - 0.5f};
  p.diameter_px = 160.f;
  p.tilt_deg = tilt_deg;
  p.noise_sigma = 6.f;
  p.gradient = 0.5f;
  return media::render_scene(p).image;
}

cuda_test::BinarizeOutput cuda_binarize(cuda::CudaBinarizer& binarizer, const cv::Mat& image,
                                        cuda::FrameLayout layout) {
  std::string error;
  cuda_test::BinarizeOutput out;
  EXPECT_TRUE(binarizer.run({layout, image.cols, image.rows, image.data, static_cast<int>(image.step)}, error))
      << error;
  out.mask.create(image.size(), CV_8UC1);
  out.blurred.create(image.size(), CV_8UC1);
  EXPECT_TRUE(binarizer.download_mask(out.mask.data, static_cast<int>(out.mask.step), error)) << error;
  EXPECT_TRUE(binarizer.download_blurred(out.blurred.data, static_cast<int>(out.blurred.step), error)) << error;
  out.threshold = binarizer.threshold();
  return out;
}

}  // namespace

TEST(CudaBinarize, WithoutADeviceRunFailsPointingToTheCpuElement) {
  if (cuda::device_problem().empty()) GTEST_SKIP() << "a CUDA device answers: nothing to check";
  cuda::CudaBinarizer binarizer;
  const cv::Mat gray(16, 16, CV_8UC1, cv::Scalar(128));
  std::string error;
  EXPECT_FALSE(binarizer.run({cuda::FrameLayout::Gray8, 16, 16, gray.data, 16}, error));
  EXPECT_NE(error.find("no CUDA device"), std::string::npos) << error;
  EXPECT_NE(error.find("use vgbinarize or device=cpu"), std::string::npos) << error;
}

TEST(CudaBinarize, MaskMatchesBinarizersOtsuAndOtsu3OnGrayAndBgrFrames) {
  if (const std::string problem = cuda::device_problem(); !problem.empty())
    GTEST_SKIP() << "no CUDA device: skipped (" << problem << ")";
  for (const auto& [method, cuda_method] : {std::pair{ThresholdMethod::Otsu, cuda::CudaThreshold::Otsu},
                                            std::pair{ThresholdMethod::Otsu3, cuda::CudaThreshold::Otsu3}})
  for (cv::Size frame : {cv::Size(640, 480), cv::Size(1920, 1080)})
    for (bool invert : {false, true}) {
      const cv::Mat bgr = scene_bgr(40.f, frame);
      cv::Mat gray;
      cv::cvtColor(bgr, gray, cv::COLOR_BGR2GRAY);
      BinarizeParams params;
      params.method = method;
      params.blur_size = 5;
      params.invert = invert;
      BinarizeResult expected;
      Binarizer(params).run(gray, expected);
      const cuda_test::BinarizeOutput reference{expected.blurred, expected.mask, static_cast<int>(expected.threshold)};

      // One binarizer for both frames: the second run reuses the device buffers.
      cuda::CudaBinarizeParams cuda_params;
      cuda_params.blur_size = 5;
      cuda_params.method = cuda_method;
      cuda_params.invert = invert;
      cuda::CudaBinarizer binarizer(cuda_params);
      EXPECT_TRUE(cuda_test::same_binarization(reference, cuda_binarize(binarizer, gray, cuda::FrameLayout::Gray8)));
      EXPECT_TRUE(cuda_test::same_binarization(reference, cuda_binarize(binarizer, bgr, cuda::FrameLayout::BGR)));
    }
}

TEST(CudaBinarize, AdaptiveMaskMatchesBinarizersOnTexturedGround) {
  if (const std::string problem = cuda::device_problem(); !problem.empty())
    GTEST_SKIP() << "no CUDA device: skipped (" << problem << ")";
  // The kernels blur in float, OpenCV in fixed point: a blurred level may be
  // one off, so the mean may be one off and the noise median (and with it the
  // offset) a level or so. The masks may differ only where a pixel's depth
  // below its mean is that close to the offset.
  for (bool invert : {false, true}) {
    media::SceneParams p;
    p.frame = {1280, 720};
    p.center = {640, 360};
    p.diameter_px = 200.f;
    p.tilt_deg = 30.f;
    p.noise_sigma = 5.f;
    p.background = media::Background::Asphalt;
    const cv::Mat bgr = media::render_scene(p).image;
    cv::Mat gray;
    cv::cvtColor(bgr, gray, cv::COLOR_BGR2GRAY);
    BinarizeParams params;
    params.invert = invert;
    BinarizeResult cpu;
    Binarizer(params).run(gray, cpu);
    const int d_cpu = std::max(1, int(std::ceil(cpu.offset)));

    cuda::CudaBinarizeParams cuda_params;
    cuda_params.invert = invert;
    cuda::CudaBinarizer binarizer(cuda_params);
    const cuda_test::BinarizeOutput gpu = cuda_binarize(binarizer, bgr, cuda::FrameLayout::BGR);
    EXPECT_LE(std::abs(gpu.threshold - d_cpu), 4) << "offset " << gpu.threshold << ", CPU " << d_cpu;
    const int slack = std::abs(gpu.threshold - d_cpu) + 2;
    int off = 0, differ = 0;
    for (int y = 0; y < gray.rows; ++y)
      for (int x = 0; x < gray.cols; ++x) {
        if (gpu.mask.at<uint8_t>(y, x) == cpu.mask.at<uint8_t>(y, x)) continue;
        ++differ;
        const int depth = invert ? cpu.blurred.at<uint8_t>(y, x) - cpu.mean.at<uint8_t>(y, x)
                                 : cpu.mean.at<uint8_t>(y, x) - cpu.blurred.at<uint8_t>(y, x);
        if (std::abs(depth - d_cpu) > slack) ++off;
      }
    EXPECT_EQ(off, 0) << differ << " mask pixels differ, " << off << " away from the offset (invert " << invert << ")";
  }
}

// A tracker's search region, as vgbinarize binarizes it: the whole frame
// first (its offset kept), then the region alone, at least that offset and
// no noise term: the mask empty outside the region, inside it the CPU's but
// where a pixel's depth below its mean is at the offset.
TEST(CudaBinarize, ASearchRegionsMaskIsVgbinarizesRegionMask) {
  if (const std::string problem = cuda::device_problem(); !problem.empty())
    GTEST_SKIP() << "no CUDA device: skipped (" << problem << ")";
  media::SceneParams p;
  p.frame = {1280, 720};
  p.center = {600, 380};
  p.diameter_px = 200.f;
  p.tilt_deg = 25.f;
  p.noise_sigma = 5.f;
  p.background = media::Background::Asphalt;
  const cv::Mat bgr = media::render_scene(p).image;
  cv::Mat gray;
  cv::cvtColor(bgr, gray, cv::COLOR_BGR2GRAY);
  const cv::Rect region(470, 250, 261, 259);

  BinarizeParams params;
  BinarizeResult whole, in_region;
  Binarizer(params).run(gray, whole);
  BinarizeParams region_params = params;  // vgbinarize's rule for a region
  region_params.adaptive_c = std::max(params.adaptive_c, whole.offset);
  region_params.adaptive_noise_factor = 0;
  Binarizer(region_params).run(gray(region), in_region);
  cv::Mat cpu_mask = cv::Mat::zeros(gray.size(), CV_8UC1);
  in_region.mask.copyTo(cpu_mask(region));
  const int d_cpu = std::max(1, int(std::ceil(in_region.offset)));

  cuda::CudaBinarizer binarizer;
  std::string error;
  ASSERT_TRUE(binarizer.run({cuda::FrameLayout::BGR, bgr.cols, bgr.rows, bgr.data, int(bgr.step)}, error)) << error;
  const cuda::BinarizeRegion r{region.x, region.y, region.width, region.height};
  ASSERT_TRUE(binarizer.run({cuda::FrameLayout::BGR, bgr.cols, bgr.rows, bgr.data, int(bgr.step)}, error, &r))
      << error;
  cv::Mat mask(gray.size(), CV_8UC1);
  ASSERT_TRUE(binarizer.download_mask(mask.data, int(mask.step), error)) << error;
  EXPECT_EQ(binarizer.threshold(), d_cpu) << "the region's offset is the whole frame's";
  EXPECT_GT(d_cpu, int(params.adaptive_c)) << "the scene's grain should raise the whole frame's offset";
  cv::Mat outside = mask.clone();
  outside(region).setTo(0);
  EXPECT_EQ(cv::countNonZero(outside), 0) << "ink outside the search region";
  int off = 0, differ = 0;
  for (int y = region.y; y < region.br().y; ++y)
    for (int x = region.x; x < region.br().x; ++x) {
      if (mask.at<uint8_t>(y, x) == cpu_mask.at<uint8_t>(y, x)) continue;
      ++differ;
      const cv::Point q(x - region.x, y - region.y);
      const int depth = in_region.mean.at<uint8_t>(q) - in_region.blurred.at<uint8_t>(q);
      if (std::abs(depth - d_cpu) > 2) ++off;
    }
  EXPECT_GT(cv::countNonZero(cpu_mask), 1000);
  EXPECT_EQ(off, 0) << differ << " mask pixels differ in the region, " << off << " away from the offset";
  // The next whole frame is the whole frame's again.
  ASSERT_TRUE(binarizer.run({cuda::FrameLayout::BGR, bgr.cols, bgr.rows, bgr.data, int(bgr.step)}, error)) << error;
  EXPECT_EQ(binarizer.threshold(), std::max(1, int(std::ceil(whole.offset))));
}

TEST(CudaBinarize, ADeviceFramesCopyLeftToTheCallerLandsBeforeItsMemoryIsReused) {
  // A frame in device memory (a GstCudaMemory, cudaupload's): run_device
  // with `copy` does not wait for its copy of the frame; the caller waits
  // for it before the memory is reused (vgcudabinarize: when the frame's
  // buffer goes back to its pool). Once waited for, rewriting the frame's
  // memory leaves the frame's mask as it was.
  if (const std::string problem = cuda::device_problem(); !problem.empty())
    GTEST_SKIP() << "no CUDA device: skipped (" << problem << ")";
  const cv::Mat bgr = scene_bgr(30.f);
  cv::Mat gray;
  cv::cvtColor(bgr, gray, cv::COLOR_BGR2GRAY);
  cuda::CudaBinarizeParams params;
  params.blur_size = 5;
  cuda::CudaBinarizer host_run(params), device_run(params);
  const cuda_test::BinarizeOutput expected = cuda_binarize(host_run, gray, cuda::FrameLayout::Gray8);
  void* frame = nullptr;
  ASSERT_EQ(cudaMalloc(&frame, gray.total()), cudaSuccess);
  ASSERT_EQ(cudaMemcpy(frame, gray.data, gray.total(), cudaMemcpyHostToDevice), cudaSuccess);
  std::string error;
  std::shared_ptr<cuda::FrameCopy> copy;
  ASSERT_TRUE(device_run.run_device({cuda::FrameLayout::Gray8, gray.cols, gray.rows, static_cast<uint8_t*>(frame),
                                     gray.cols},
                                    error, nullptr, &copy))
      << error;
  ASSERT_NE(copy, nullptr) << "the frame's copy is the caller's to wait for";
  EXPECT_TRUE(copy->wait(error)) << error;
  ASSERT_EQ(cudaMemset(frame, 0, gray.total()), cudaSuccess);  // the memory reused: another frame in it
  ASSERT_EQ(cudaDeviceSynchronize(), cudaSuccess);
  cuda_test::BinarizeOutput got;
  got.mask.create(gray.size(), CV_8UC1);
  got.blurred.create(gray.size(), CV_8UC1);
  EXPECT_TRUE(device_run.download_mask(got.mask.data, static_cast<int>(got.mask.step), error)) << error;
  EXPECT_TRUE(device_run.download_blurred(got.blurred.data, static_cast<int>(got.blurred.step), error)) << error;
  got.threshold = device_run.threshold();
  EXPECT_TRUE(cuda_test::same_binarization(expected, got));
  cudaFree(frame);
}
