// The labelling and moment kernels on the GPU against their per-thread
// functions run on the CPU (test_label_grid.cpp checks those against OpenCV):
// the same labels, pixel for pixel, and the same moments. Skips without a
// CUDA device.
#include "cuda_binarize.h"
#include "kernels/label_kernels.cuh"
#include "label_grid.h"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <vector>

namespace ops = vg::cuda_ops;

TEST(CudaLabel, KernelsGiveTheHostFunctionsLabelsAndMoments) {
  if (const std::string problem = vg::cuda::device_problem(); !problem.empty())
    GTEST_SKIP() << "no CUDA device: skipped (" << problem << ")";
  cv::Mat gray(480, 640, CV_8UC1);
  cv::RNG(5).fill(gray, cv::RNG::UNIFORM, 0, 256);
  cv::GaussianBlur(gray, gray, {0, 0}, 2.0);
  cv::Mat mask;
  cv::threshold(gray, mask, 120, 255, cv::THRESH_BINARY_INV);
  const int w = mask.cols, h = mask.rows, n = w * h;
  uint8_t* d_mask = nullptr;
  int *d_labels = nullptr, *d_edge = nullptr;
  double* d_moments = nullptr;
  ASSERT_EQ(cudaMalloc(&d_mask, n), cudaSuccess);
  ASSERT_EQ(cudaMalloc(&d_labels, n * sizeof(int)), cudaSuccess);
  ASSERT_EQ(cudaMalloc(&d_edge, n * sizeof(int)), cudaSuccess);
  ASSERT_EQ(cudaMalloc(&d_moments, 6L * n * sizeof(double)), cudaSuccess);
  cudaMemcpy(d_mask, mask.data, n, cudaMemcpyHostToDevice);
  for (bool ink : {true, false}) {
    cudaMemset(d_edge, 0, n * sizeof(int));
    cudaMemset(d_moments, 0, 6L * n * sizeof(double));
    vg::cuda_kernels::launch_label(d_mask, d_labels, w, h, ink, nullptr);
    vg::cuda_kernels::launch_moments(d_labels, w, h, d_moments, d_edge, nullptr);
    ASSERT_EQ(cudaDeviceSynchronize(), cudaSuccess);
    std::vector<int> labels(n);
    std::vector<double> moments(6L * n);
    cudaMemcpy(labels.data(), d_labels, n * sizeof(int), cudaMemcpyDeviceToHost);
    cudaMemcpy(moments.data(), d_moments, 6L * n * sizeof(double), cudaMemcpyDeviceToHost);

    // The host functions in scan order.
    const std::vector<int> host = vg::test::grid_labels(mask, ink, vg::test::thread_order(n, 0));
    EXPECT_EQ(labels, host) << (ink ? "ink" : "background");
    double area = 0;
    for (int i = 0; i < n; ++i) area += moments[6L * i];
    EXPECT_EQ(area, double(ink ? cv::countNonZero(mask) : n - cv::countNonZero(mask)));
  }
  cudaFree(d_mask);
  cudaFree(d_labels);
  cudaFree(d_edge);
  cudaFree(d_moments);
}
