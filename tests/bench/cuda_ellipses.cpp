// The ellipse stage's small-ring search, CPU beside GPU in one run: per frame
// at 640x480, 1280x720 and 1920x1080 on a grainy ground, the first half alone
// (EllipseFinder::small_ring_pockets on one thread against CudaPockets, the
// gray frame's upload and the pockets' download counted) and the whole stage
// (run against the GPU pockets + run_with_pockets), and whether both give the
// same rings; then the rings of the coarse mask, findContours and its fits
// (EllipseFinder::run without the frame) against CudaRings (the mask
// uploaded, the candidates downloaded and paired), and whether the pad's ring
// is there in both.
//
//   ninja -C build tests/bench/bench-cuda-ellipses && build/tests/bench/bench-cuda-ellipses [--reps 50]
//
// Without a CUDA device it says so and exits 0 (there is nothing to measure).
#include "bench_util.h"
#include "pocket_plan.h"
#include "cuda_rings.h"
#include "ring_plan.h"
#include "scene/scene.h"
#include "vision/binarize.h"
#include "vision/ellipse_finder.h"

#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <algorithm>

using vgbench::median_us;

int main(int argc, char** argv) {
  const int reps = vgbench::reps_from(argc, argv);
  if (const std::string missing = vg::cuda::device_missing(); !missing.empty()) {
    std::printf("bench-cuda-ellipses: no CUDA device (%s); nothing measured\n", missing.c_str());
    return 0;
  }
  cv::setNumThreads(1);
  std::printf("ellipse stage, median of %d runs, microseconds per frame (CPU: one thread)\n", reps);
  std::printf("  size        pockets CPU   pockets GPU (up+down)   ratio   stage CPU   stage GPU+CPU   ratio   same\n");
  const vg::EllipseFinder finder;
  vg::cuda::PocketParams params;
  vg::cuda::pocket_params(finder, params);
  for (cv::Size size : {cv::Size(640, 480), cv::Size(1280, 720), cv::Size(1920, 1080)}) {
    vg::media::SceneParams p;
    p.frame = size;
    p.pattern = vg::Pattern::Cross;
    p.diameter_px = 18.f;
    p.center = {0.4f * size.width, 0.6f * size.height};
    p.noise_sigma = 3;
    p.distractors = 6;
    cv::Mat gray;
    cv::cvtColor(vg::media::render_scene(p).image, gray, cv::COLOR_BGR2GRAY);
    vg::BinarizeResult b;
    vg::Binarizer().run(gray, b);
    vg::cuda::CudaPockets gpu;
    std::vector<vg::cuda::Pocket> found;
    vg::SmallRingPockets pockets;
    std::string error;
    bool ok = true;
    auto gpu_pockets = [&] {
      ok = gpu.run(gray.data, int(gray.step), gray.cols, gray.rows, params, pockets.offset, found, error) && ok;
      pockets.pockets.clear();
      for (const auto& q : found) pockets.pockets.emplace_back(q.x, q.y, q.width, q.height);
    };
    gpu_pockets();  // warm-up: the device buffers
    const double cpu_pockets_us = median_us(reps, [&] { (void)finder.small_ring_pockets(gray); });
    const double gpu_pockets_us = median_us(reps, gpu_pockets);
    const double cpu_stage = median_us(reps, [&] { (void)finder.run(b.mask, gray); });
    const double gpu_stage = median_us(reps, [&] {
      gpu_pockets();
      (void)finder.run_with_pockets(b.mask, gray, pockets);
    });
    if (!ok) {
      std::printf("  %dx%d: %s\n", size.width, size.height, error.c_str());
      return 1;
    }
    gpu_pockets();
    const bool same = finder.run(b.mask, gray).size() == finder.run_with_pockets(b.mask, gray, pockets).size();
    std::printf("  %4dx%-5d %12.0f %20.0f %11.1fx %10.0f %14.0f %10.1fx   %s\n", size.width, size.height,
                cpu_pockets_us, gpu_pockets_us, cpu_pockets_us / gpu_pockets_us, cpu_stage, gpu_stage,
                cpu_stage / gpu_stage, same ? "yes" : "NO");
  }
  std::printf("\nrings of the coarse mask (no small-ring search), microseconds per frame\n");
  std::printf("  size        contours CPU   rings GPU (up+down)   ratio   rings CPU  rings GPU  pad ring in both\n");
  for (cv::Size size : {cv::Size(640, 480), cv::Size(1280, 720), cv::Size(1920, 1080)}) {
    vg::media::SceneParams p;
    p.frame = size;
    p.pattern = vg::Pattern::Cross;
    p.diameter_px = 0.25f * size.height;
    p.center = {0.55f * size.width, 0.45f * size.height};
    p.noise_sigma = 3;
    p.distractors = 6;
    const vg::media::Scene scene = vg::media::render_scene(p);
    cv::Mat gray;
    cv::cvtColor(scene.image, gray, cv::COLOR_BGR2GRAY);
    vg::BinarizeResult b;
    vg::Binarizer().run(gray, b);
    vg::cuda::CudaRings gpu;
    std::vector<vg::cuda_ops::RingCandidate> accepted;
    std::vector<vg::Ellipse> rings;
    std::string error;
    bool ok = true;
    const auto params = vg::cuda::ring_candidate_params(finder.params(), size.width, size.height);
    auto gpu_rings = [&] {
      ok = gpu.run(b.mask.data, int(b.mask.step), size.width, size.height, params, finder.params().boundary_tolerance,
                   accepted, error) && ok;
      rings = vg::cuda::rings_from_candidates(accepted, finder.params());
    };
    gpu_rings();  // warm-up
    const double cpu_us = median_us(reps, [&] { (void)finder.run(b.mask); });
    const double gpu_us = median_us(reps, gpu_rings);
    if (!ok) {
      std::printf("  %dx%d: %s\n", size.width, size.height, error.c_str());
      return 1;
    }
    const auto cpu = finder.run(b.mask);
    auto has_pad = [&](const std::vector<vg::Ellipse>& r) {
      return std::any_of(r.begin(), r.end(), [&](const vg::Ellipse& e) {
        return cv::norm(e.center - scene.truth.center) < 2.0 && std::abs(e.mean_radius() - scene.truth.radius_px) < 3.f;
      });
    };
    std::printf("  %4dx%-5d %13.0f %21.0f %7.1fx %10zu %10zu   %s\n", size.width, size.height, cpu_us, gpu_us,
                cpu_us / gpu_us, cpu.size(), rings.size(), has_pad(cpu) && has_pad(rings) ? "yes" : "NO");
  }
  return 0;
}
