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
#include "cuda_timing.h"
#include "kernels/lane_kernels.cuh"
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
  const int reps = vgbench::reps_from(argc, argv);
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

    // Per kernel on the GPU, CUDA events on one stream (the plan's tables uploaded once here).
    cudaStream_t stream;
    cudaStreamCreateWithFlags(&stream, cudaStreamNonBlocking);
    using vgbench::BenchBuffer;
    const size_t px = size_t(size.area()), view_px = size_t(plan.birds_eye_size.area()),
                 near_px = size_t(std::max(1, plan.near_size.area()));
    BenchBuffer dframe(px * 3), map1(view_px * 4), map2(view_px * 2), table(vg::cuda_ops::kRemapTableEntries * 4),
        sdiv(256 * 4), hdiv(256 * 4), dview(view_px * 3), value(view_px), vmask(view_px), dnear(near_px * 3),
        nvalue(near_px), nmask(near_px), region(near_px);
    static int32_t host_table[vg::cuda_ops::kRemapTableEntries];
    vg::cuda_ops::make_bilinear_table(host_table);
    vg::cuda_ops::HsvTables hsv;
    vg::cuda_ops::make_hsv_tables(hsv);
    cudaMemcpy(map1.ptr, plan.map1.data, view_px * 4, cudaMemcpyHostToDevice);
    cudaMemcpy(map2.ptr, plan.map2.data, view_px * 2, cudaMemcpyHostToDevice);
    cudaMemcpy(table.ptr, host_table, sizeof(host_table), cudaMemcpyHostToDevice);
    cudaMemcpy(sdiv.ptr, hsv.sdiv, 256 * 4, cudaMemcpyHostToDevice);
    cudaMemcpy(hdiv.ptr, hsv.hdiv, 256 * 4, cudaMemcpyHostToDevice);
    if (!plan.near_box.empty()) cudaMemcpy(region.ptr, plan.near_region.data, near_px, cudaMemcpyHostToDevice);
    namespace k = vg::cuda_kernels;
    const auto vp = vg::cuda::lane_mask_params(plan.birds_eye_options);
    const auto np = vg::cuda::lane_mask_params(plan.near_options);
    const int vw = plan.birds_eye_size.width, vh = plan.birds_eye_size.height;
    auto t = [&](auto&& f) { return vgbench::kernel_us(stream, reps, f); };
    const double up = t([&] {
      cudaMemcpy2DAsync(dframe.ptr, size_t(size.width) * 3, frame.data, frame.step, size_t(size.width) * 3,
                        size.height, cudaMemcpyHostToDevice, stream);
    });
    const double remap = t([&] {
      k::launch_lane_remap(dframe.as<uint8_t>(), size.width * 3, 3, size.width, size.height, map1.as<int16_t>(),
                           map2.as<uint16_t>(), table.as<int32_t>(), dview.as<uint8_t>(), vw, vh, stream);
    });
    const double colour = t([&] {
      k::launch_lane_colour(dview.as<uint8_t>(), {3, 2}, vw, vh, sdiv.as<int>(), hdiv.as<int>(), vp, value.as<uint8_t>(),
                            vmask.as<uint8_t>(), stream);
    });
    const double ridge = t([&] {
      k::launch_lane_ridge_gradient(value.as<uint8_t>(), vw, vh, vp, nullptr, false, vmask.as<uint8_t>(), stream);
    });
    double near_us = 0;
    if (!plan.near_box.empty())
      near_us = t([&] {
        k::launch_lane_near(dframe.as<uint8_t>(), size.width * 3, 3, plan.near_box.x, plan.near_box.y,
                            plan.near_box.width, plan.near_box.height, dnear.as<uint8_t>(), plan.near_size.width,
                            plan.near_size.height, stream);
        k::launch_lane_colour(dnear.as<uint8_t>(), {3, 2}, plan.near_size.width, plan.near_size.height, sdiv.as<int>(),
                              hdiv.as<int>(), np, nvalue.as<uint8_t>(), nmask.as<uint8_t>(), stream);
        k::launch_lane_ridge_gradient(nvalue.as<uint8_t>(), plan.near_size.width, plan.near_size.height, np,
                                      region.as<uint8_t>(), false, nmask.as<uint8_t>(), stream);
      });
    const double down = t([&] {
      cudaMemcpyAsync(view.data, vmask.ptr, view_px, cudaMemcpyDeviceToHost, stream);
      if (!plan.near_box.empty()) cudaMemcpyAsync(near.data, nmask.ptr, near_px, cudaMemcpyDeviceToHost, stream);
    });
    std::printf("    per kernel, us: upload %.1f, remap %.1f, colour %.1f, ridge+gradient %.1f, near field %.1f, "
                "masks down %.1f\n",
                up, remap, colour, ridge, near_us, down);
    cudaStreamDestroy(stream);
  }
  return 0;
}
