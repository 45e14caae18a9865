// The lane finder's per-pixel work on the GPU against the CPU, in one run:
// per frame, the masks alone (cv::remap + the HSV masks of the view and the
// near field on one thread, against CudaLaneMasks: upload, kernels, the two
// masks' download) and the whole finder (LaneFinder::find against
// CudaLaneMasks + LaneFinder::find_in_masks), at 960x540, 1280x720 and
// 1920x1080, on generated roads; and that both give the same lanes.
//
//   ninja -C build tests/bench/bench-cuda-lanes && build/tests/bench/bench-cuda-lanes [--reps 50]
//
// Without a CUDA device it says so and exits 0 (there is nothing to measure).
#include "lane_plan.h"
#include "road/road.h"

#include <opencv2/core/utility.hpp>

#include "bench_util.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <vector>

using vgbench::median_us;

int main(int argc, char** argv) {
  int reps = 50;
  for (int i = 1; i + 1 < argc; ++i)
    if (!std::strcmp(argv[i], "--reps")) reps = std::max(3, std::atoi(argv[i + 1]));
  if (const std::string missing = vg::cuda::device_missing(); !missing.empty()) {
    std::printf("bench-cuda-lanes: no CUDA device (%s); nothing measured\n", missing.c_str());
    return 0;
  }
  cv::setNumThreads(1);
  std::printf("lanes, median of %d runs, microseconds per frame (CPU: one thread)\n", reps);
  std::printf("  size        masks CPU   masks GPU (up+down)   ratio   finder CPU   finder GPU+CPU   ratio   same lanes\n");
  for (cv::Size size : {cv::Size(960, 540), cv::Size(1280, 720), cv::Size(1920, 1080)}) {
    vgroad::RoadScene scene;
    scene.size = size;
    scene.camera.focal_px *= size.width / 960.0;
    scene.radius_m = -600;
    scene.tree_shadows = true;
    scene.car_ahead = true;
    const cv::Mat frame = vgroad::render_road(scene, 5, 30);
    const vg::BirdsEyeWarp warp = vg::warp_from_camera(size, scene.camera, 5, 30, scene.lane_width_m);
    vg::LaneFinder cpu(warp), gpu(warp);
    vg::cuda::CudaLaneMasks masks;
    std::string error;
    if (!masks.set_plan(vg::cuda::lane_plan(gpu.mask_plan(), size), error)) {
      std::printf("  %dx%d: %s\n", size.width, size.height, error.c_str());
      return 1;
    }
    const vg::LaneMaskPlan& plan = gpu.mask_plan();
    cv::Mat view(plan.birds_eye_size, CV_8U), near(plan.near_size, CV_8U), cpu_view, cpu_near;
    const vg::cuda::HostFrame host{vg::cuda::FrameLayout::BGR, frame.cols, frame.rows, frame.data, int(frame.step)};
    bool ok = true;
    auto gpu_masks = [&] { ok = masks.run(host, view.data, near.data, error) && ok; };
    const double masks_cpu = median_us(reps, [&] { cpu.make_masks(frame, cpu_view, cpu_near); });
    const double masks_gpu = median_us(reps, gpu_masks);
    const double finder_cpu = median_us(reps, [&] { (void)cpu.find(frame); });
    const double finder_gpu = median_us(reps, [&] {
      gpu_masks();
      (void)gpu.find_in_masks(view, near);
    });
    if (!ok) {
      std::printf("  %dx%d: %s\n", size.width, size.height, error.c_str());
      return 1;
    }
    cpu.reset();
    gpu.reset();
    const auto a = cpu.find(frame);
    gpu_masks();
    const auto b = gpu.find_in_masks(view, near);
    const bool same = a.has_value() == b.has_value() && (!a || (a->offset_m == b->offset_m && a->radius_m == b->radius_m));
    std::printf("  %4dx%-5d %10.0f %18.0f %11.1fx %11.0f %14.0f %10.1fx   %s\n", size.width, size.height, masks_cpu,
                masks_gpu, masks_cpu / masks_gpu, finder_cpu, finder_gpu, finder_cpu / finder_gpu,
                same ? "yes" : "NO");
  }
  return 0;
}
