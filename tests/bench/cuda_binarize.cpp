// The binarize stage on the GPU against the CPU stage, in one run: frames per
// second at 1280x720, 1920x1080 and 3840x2160, for the CPU (vg::Binarizer,
// one thread), the GPU with the upload and the mask's download counted (a
// system-memory frame into a CPU stage), and the GPU with the upload alone
// (the mask stays on the device for the next CUDA stage).
//
//   ninja -C build tests/bench/bench-cuda-binarize && build/tests/bench/bench-cuda-binarize [--reps 50]
//
// Without a CUDA device it says so and exits 0 (there is nothing to measure).
#include "cuda_binarize.h"
#include "cuda_timing.h"
#include "kernels/binarize_kernels.cuh"
#include "scene/scene.h"
#include "vision/binarize.h"

#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>

#include "bench_util.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

using vgbench::median_us;

int main(int argc, char** argv) {
  const int reps = vgbench::reps_from(argc, argv);
  if (const std::string problem = vg::cuda::device_problem(); !problem.empty()) {
    std::printf("bench-cuda-binarize: %s; nothing measured\n", problem.c_str());
    return 0;
  }
  cv::setNumThreads(1);
  std::printf("binarize (adaptive, the default), median of %d runs, frames per second\n", reps);
  std::printf("  size        CPU 1 thread   GPU incl. upload+download   GPU incl. upload   GPU/CPU (upload only)\n");
  std::vector<std::pair<cv::Size, cv::Mat>> per_kernel;
  for (cv::Size size : {cv::Size(1280, 720), cv::Size(1920, 1080), cv::Size(3840, 2160)}) {
    vg::media::SceneParams p;
    p.frame = size;
    p.center = {size.width * 0.5f, size.height * 0.5f};
    p.diameter_px = 0.3f * size.height;
    p.noise_sigma = 4;
    p.distractors = 4;
    cv::Mat gray;
    cv::cvtColor(vg::media::render_scene(p).image, gray, cv::COLOR_BGR2GRAY);
    vg::Binarizer cpu;
    vg::BinarizeResult out;
    const double cpu_us = median_us(reps, [&] { cpu.run(gray, out); });
    vg::cuda::CudaBinarizer gpu;
    std::string error;
    const vg::cuda::HostFrame frame{vg::cuda::FrameLayout::Gray8, gray.cols, gray.rows, gray.data,
                                    static_cast<int>(gray.step)};
    if (!gpu.run(frame, error)) {  // the first run allocates: not timed
      std::printf("  %dx%d: %s\n", size.width, size.height, error.c_str());
      return 1;
    }
    cv::Mat mask(gray.size(), CV_8UC1);
    // run() queues the work and does not wait for it; the level waits.
    const double up_us = median_us(reps, [&] {
      gpu.run(frame, error);
      (void)gpu.threshold();
    });
    const double round_us = median_us(reps, [&] {
      gpu.run(frame, error);
      gpu.download_mask(mask.data, static_cast<int>(mask.step), error);
    });
    std::printf("  %4dx%-4d  %10.1f   %18.1f          %14.1f   %10.2fx\n", size.width, size.height, 1e6 / cpu_us,
                1e6 / round_us, 1e6 / up_us, cpu_us / up_us);
    per_kernel.push_back({size, gray.clone()});
  }
  // Per kernel (the adaptive method's, on a BGR frame), microseconds, CUDA events on one stream.
  std::printf("\nper kernel, microseconds (median of %d, CUDA events)\n", reps);
  std::printf("  size        upload BGR   gray   blur   box mean   noise hist   offset   threshold   mask down\n");
  cudaStream_t stream;
  cudaStreamCreateWithFlags(&stream, cudaStreamNonBlocking);
  for (const auto& [size, gray] : per_kernel) {
    cv::Mat bgr;
    cv::cvtColor(gray, bgr, cv::COLOR_GRAY2BGR);
    const size_t pixels = size_t(size.area());
    using vgbench::BenchBuffer;
    BenchBuffer frame(pixels * 3), g(pixels), rows(pixels * sizeof(float)), blurred(pixels), mean(pixels),
        mask(pixels), hist(256 * sizeof(unsigned int)), offset(sizeof(int));
    vg::cuda_ops::GaussianTaps taps;
    vg::cuda_ops::gaussian_taps(3, 0.0, taps);
    std::vector<uint8_t> host_mask(pixels);
    namespace k = vg::cuda_kernels;
    const int w = size.width, h = size.height, count = int(pixels);
    auto t = [&](auto&& f) { return vgbench::kernel_us(stream, reps, f); };
    const double up = t([&] {
      cudaMemcpy2DAsync(frame.ptr, size_t(w) * 3, bgr.data, bgr.step, size_t(w) * 3, h, cudaMemcpyHostToDevice, stream);
    });
    const double gray_us = t([&] { k::launch_gray(frame.as<uint8_t>(), w * 3, {3, 2}, g.as<uint8_t>(), w, h, stream); });
    const double blur_us = t([&] { k::launch_blur(g.as<uint8_t>(), rows.as<float>(), blurred.as<uint8_t>(), w, h, taps, stream); });
    const double box_us = t([&] { k::launch_box_mean(blurred.as<uint8_t>(), rows.as<int>(), mean.as<uint8_t>(), w, h, 31, stream); });
    const double noise_us = t([&] {
      cudaMemsetAsync(hist.ptr, 0, 256 * sizeof(unsigned int), stream);
      k::launch_noise_histogram(blurred.as<uint8_t>(), mean.as<uint8_t>(), w, h, hist.as<unsigned int>(), stream);
    });
    const double offset_us = t([&] {
      k::launch_adaptive_offset(hist.as<unsigned int>(), vg::cuda_ops::noise_sample_count(w, h), 10, 3, 40, nullptr, nullptr,
                                offset.as<int>(), stream);
    });
    const double thr_us = t([&] {
      k::launch_adaptive_threshold(blurred.as<uint8_t>(), mean.as<uint8_t>(), count, offset.as<int>(), false,
                                   mask.as<uint8_t>(), stream);
    });
    const double down = t([&] { cudaMemcpyAsync(host_mask.data(), mask.ptr, pixels, cudaMemcpyDeviceToHost, stream); });
    std::printf("  %4dx%-5d %10.1f %7.1f %6.1f %10.1f %12.1f %8.1f %11.1f %11.1f\n", w, h, up, gray_us, blur_us, box_us,
                noise_us, offset_us, thr_us, down);
  }
  cudaStreamDestroy(stream);
  return 0;
}
