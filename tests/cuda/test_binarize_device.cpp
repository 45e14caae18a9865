// The real binarize kernels on the GPU against vg::Binarizer, with the
// tolerances of binarize_compare.h. Skips when no CUDA device answers; then
// checks that the stage says so instead of failing obscurely.
#include "cuda_binarize.h"

#include "binarize_compare.h"
#include "scene/scene.h"
#include "vision/binarize.h"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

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

TEST(CudaBinarize, MaskMatchesBinarizersOtsuOnGrayAndBgrFrames) {
  if (const std::string problem = cuda::device_problem(); !problem.empty())
    GTEST_SKIP() << "no CUDA device: skipped (" << problem << ")";
  for (cv::Size frame : {cv::Size(640, 480), cv::Size(1920, 1080)})
    for (bool invert : {false, true}) {
      const cv::Mat bgr = scene_bgr(40.f, frame);
      cv::Mat gray;
      cv::cvtColor(bgr, gray, cv::COLOR_BGR2GRAY);
      BinarizeParams params;
      params.method = ThresholdMethod::Otsu;
      params.blur_size = 5;
      params.invert = invert;
      BinarizeResult expected;
      Binarizer(params).run(gray, expected);
      const cuda_test::BinarizeOutput reference{expected.blurred, expected.mask, static_cast<int>(expected.threshold)};

      // One binarizer for both frames: the second run reuses the device buffers.
      cuda::CudaBinarizer binarizer({5, 0.0, invert});
      EXPECT_TRUE(cuda_test::same_binarization(reference, cuda_binarize(binarizer, gray, cuda::FrameLayout::Gray8)));
      EXPECT_TRUE(cuda_test::same_binarization(reference, cuda_binarize(binarizer, bgr, cuda::FrameLayout::BGR)));
    }
}
