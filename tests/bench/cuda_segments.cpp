// The segment finder's frame search, CPU beside GPU in one run: per frame at
// 640x480, 1280x720 and 1920x1080, the per-pixel part alone
// (SegmentFinder::frame_edges on one thread against CudaFrameEdges, the
// gray frame's upload and the small results' download counted) and the whole
// frame search (in_frame against the GPU edges + segments_from_edges, and
// against the GPU's whole search: edges, cv::HoughLinesP and the
// refinement on the device, CudaFrameEdges::run_probabilistic, what
// vgcudasegmentfinder runs, its Hough by one warp a pixel at a time, and
// again by a block a batch of pixels at once), and whether all give the same
// segments; then
// the frame gate (vg::ink_extent
// of binarize's mask against CudaInkExtent, the mask's upload counted) and
// whether both give the same extent; then the rings' search (in_ellipses on
// one thread against the same with the patches made by CudaRingPatches, the
// frame's upload and the patches' download counted) on 1, 4 and 12 rings,
// and whether both give the same segments.
//
//   ninja -C build tests/bench/bench-cuda-segments && build/tests/bench/bench-cuda-segments [--reps 50]
//
// Without a CUDA device it says so and exits 0 (there is nothing to measure).
#include "cuda_edges.h"
#include "cuda_extent.h"
#include "patch_run.h"
#include "vision/binarize.h"
#include "cuda_timing.h"
#include "kernels/edge_kernels.cuh"
#include "scene/scene.h"
#include "vision/segment_finder.h"

#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>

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
    std::printf("bench-cuda-segments: no CUDA device (%s); nothing measured\n", missing.c_str());
    return 0;
  }
  cv::setNumThreads(1);
  std::printf("frame search, median of %d runs, microseconds per frame (CPU: one thread)\n", reps);
  std::printf("  size        edges CPU   edges GPU (up+down)   ratio   search CPU   search GPU+CPU   ratio"
              "   search all GPU   ratio   same\n");
  for (cv::Size size : {cv::Size(640, 480), cv::Size(1280, 720), cv::Size(1920, 1080)}) {
    vg::media::SceneParams p;
    p.frame = size;
    p.pattern = vg::Pattern::Triangles;
    p.diameter_px = 1.2f * float(size.height);
    p.center = {0.5f * size.width, 0.5f * size.height};
    p.noise_sigma = 3;
    cv::Mat gray;
    cv::cvtColor(vg::media::render_scene(p).image, gray, cv::COLOR_BGR2GRAY);
    const vg::SegmentFinder finder;
    vg::cuda::CudaFrameEdges edges;
    vg::SegmentFinder::FrameEdges gpu;
    gpu.factor = finder.frame_factor(size);
    int w, h;
    vg::cuda::CudaFrameEdges::edges_size(size.width, size.height, gpu.factor, w, h);
    gpu.size = {w, h};
    gpu.dx.create(h, w, CV_16S);
    gpu.dy.create(h, w, CV_16S);
    gpu.edges.create(h, w, CV_8U);
    vg::cuda::FrameEdgesParams params;
    params.factor = gpu.factor;
    std::string error;
    bool ok = true;
    auto gpu_edges = [&] {
      ok = edges.run(gray.data, int(gray.step), gray.cols, gray.rows, params, gpu.dx.ptr<int16_t>(),
                     gpu.dy.ptr<int16_t>(), gpu.edges.data, error) && ok;
    };
    gpu_edges();  // warm-up: the device buffers
    const double edges_cpu = median_us(reps, [&] { (void)finder.frame_edges(gray); });
    const double edges_gpu = median_us(reps, gpu_edges);
    const double search_cpu = median_us(reps, [&] { (void)finder.in_frame(gray); });
    const double search_gpu = median_us(reps, [&] {
      gpu_edges();
      (void)finder.segments_from_edges(gpu);
    });
    // The whole search on the device: the segments and their refinements back.
    const double unit = 0.5 * std::min(w, h);
    const vg::SegmentParams& sp = finder.params();
    const vg::cuda_ops::HoughPGrid pgrid = vg::cuda_ops::houghp_grid(w, h, CV_PI / 180.0, sp.hough_threshold * 3,
                                                                    sp.min_length * unit, sp.max_gap * unit);
    std::vector<vg::cuda_ops::HoughPSegment> plines;
    std::vector<vg::cuda_ops::RefinedSegment> prefined;
    vg::SegmentFinder::FrameEdges all;
    all.factor = gpu.factor;
    all.size = gpu.size;
    auto all_gpu = [&] {
      ok = edges.run_probabilistic(gray.data, int(gray.step), gray.cols, gray.rows, params, pgrid, CV_PI / 180.0,
                                   plines, prefined, error) && ok;
      all.lines.emplace();
      all.refined.emplace();
      for (size_t k = 0; k < plines.size(); ++k) {
        all.lines->push_back({plines[k].x0, plines[k].y0, plines[k].x1, plines[k].y1});
        all.refined->push_back({cv::Vec4f(prefined[k].x0, prefined[k].y0, prefined[k].x1, prefined[k].y1),
                                prefined[k].ok == 1});
      }
      return finder.segments_from_edges(all);
    };
    (void)all_gpu();  // warm-up
    const double search_all_gpu = median_us(reps, [&] { (void)all_gpu(); });
    // The same with the Hough by a block, a batch of pixels at once (one
    // warp a pixel at a time is the default): which is faster on this GPU.
    edges.use_batched_hough(true);
    (void)all_gpu();
    const double search_block_gpu = median_us(reps, [&] { (void)all_gpu(); });
    const auto by_block = all_gpu();
    edges.use_batched_hough(false);
    if (!ok) {
      std::printf("  %dx%d: %s\n", size.width, size.height, error.c_str());
      return 1;
    }
    gpu_edges();
    const auto a = finder.in_frame(gray);
    const auto b = finder.segments_from_edges(gpu);
    const auto c = all_gpu();
    std::printf("  %4dx%-5d %10.0f %18.0f %11.1fx %11.0f %14.0f %10.1fx %14.0f %9.1fx   %s (%zu segments)\n",
                size.width, size.height, edges_cpu, edges_gpu, edges_cpu / edges_gpu, search_cpu, search_gpu,
                search_cpu / search_gpu, search_all_gpu, search_cpu / search_all_gpu,
                a.size() == b.size() && a.size() == c.size() ? "yes" : "NO", a.size());
    auto same = [](const std::vector<vg::Segment>& x, const std::vector<vg::Segment>& y) {
      if (x.size() != y.size()) return false;
      for (size_t k = 0; k < x.size(); ++k)
        if (x[k].a != y[k].a || x[k].b != y[k].b || x[k].region != y[k].region) return false;
      return true;
    };
    std::printf("    search all GPU with the Hough batched by a block: %.0f us (by one warp %.0f us: %.2fx faster); "
                "the same segments: %s\n",
                search_block_gpu, search_all_gpu, search_all_gpu / search_block_gpu, same(by_block, c) ? "yes" : "NO");

    // Per kernel on the GPU, CUDA events on one stream.
    cudaStream_t stream;
    cudaStreamCreateWithFlags(&stream, cudaStreamNonBlocking);
    using vgbench::BenchBuffer;
    const size_t px = size_t(size.area()), small = size_t(w) * h;
    BenchBuffer dframe(px), dsmall(small), rows(small * 4), blurred(small), ddx(small * 2), ddy(small * 2),
        hist(vg::cuda_ops::kMagnitudeBins * 4), thr(8), map(small), dedges(small);
    namespace k = vg::cuda_kernels;
    auto t = [&](auto&& f) { return vgbench::kernel_us(stream, reps, f); };
    const double up = t([&] {
      cudaMemcpy2DAsync(dframe.ptr, size.width, gray.data, gray.step, size.width, size.height, cudaMemcpyHostToDevice,
                        stream);
    });
    const double down_scale = t([&] {
      k::launch_area_downscale(dframe.as<uint8_t>(), size.width, gpu.factor, dsmall.as<uint8_t>(), w, h, stream);
    });
    const double blur = t([&] { k::launch_gauss5(dsmall.as<uint8_t>(), rows.as<int>(), blurred.as<uint8_t>(), w, h, stream); });
    const double sobel = t([&] {
      cudaMemsetAsync(hist.ptr, 0, vg::cuda_ops::kMagnitudeBins * 4, stream);
      k::launch_sobel_histogram(blurred.as<uint8_t>(), w, h, ddx.as<int16_t>(), ddy.as<int16_t>(),
                                hist.as<unsigned int>(), stream);
    });
    const double thresholds = t([&] {
      k::launch_canny_thresholds(hist.as<unsigned int>(), w * h, 0, 0, finder.params().frame_min_edge, thr.as<int>(),
                                 stream);
    });
    const double canny = t([&] {
      k::launch_canny(ddx.as<int16_t>(), ddy.as<int16_t>(), w, h, thr.as<int>(), map.as<uint8_t>(), nullptr,
                      dedges.as<uint8_t>(), stream);
    });
    const double down = t([&] {
      cudaMemcpyAsync(gpu.dx.data, ddx.ptr, small * 2, cudaMemcpyDeviceToHost, stream);
      cudaMemcpyAsync(gpu.dy.data, ddy.ptr, small * 2, cudaMemcpyDeviceToHost, stream);
      cudaMemcpyAsync(gpu.edges.data, dedges.ptr, small, cudaMemcpyDeviceToHost, stream);
    });
    std::printf("    per kernel, us: upload %.1f, downscale %.1f, blur %.1f, sobel+histogram %.1f, thresholds %.1f, "
                "canny (nms+hysteresis+region) %.1f, results down %.1f\n",
                up, down_scale, blur, sobel, thresholds, canny, down);
    cudaStreamDestroy(stream);
  }
  std::printf("\nframe gate (the mask's largest ink region), microseconds per frame\n");
  std::printf("  size        ink_extent CPU   CudaInkExtent (up+down)   ratio   same\n");
  for (cv::Size size : {cv::Size(640, 480), cv::Size(1280, 720), cv::Size(1920, 1080)}) {
    vg::media::SceneParams p;
    p.frame = size;
    p.pattern = vg::Pattern::Cross;
    p.diameter_px = 0.2f * float(size.height);
    p.center = {0.4f * float(size.width), 0.6f * float(size.height)};
    p.noise_sigma = 3;
    p.distractors = 6;
    cv::Mat gray;
    cv::cvtColor(vg::media::render_scene(p).image, gray, cv::COLOR_BGR2GRAY);
    vg::BinarizeResult b;
    vg::Binarizer().run(gray, b);
    vg::cuda::CudaInkExtent gpu;
    int extent = 0;
    std::string error;
    bool ok = gpu.run(b.mask.data, int(b.mask.step), size.width, size.height, extent, error);  // warm-up
    const double cpu_us = median_us(reps, [&] { (void)vg::ink_extent(b.mask); });
    const double gpu_us = median_us(reps, [&] {
      ok = gpu.run(b.mask.data, int(b.mask.step), size.width, size.height, extent, error) && ok;
    });
    if (!ok) {
      std::printf("  %dx%d: %s\n", size.width, size.height, error.c_str());
      return 1;
    }
    std::printf("  %4dx%-5d %15.0f %25.0f %7.1fx   %s\n", size.width, size.height, cpu_us, gpu_us, cpu_us / gpu_us,
                extent == vg::ink_extent(b.mask) ? "yes" : "NO");
  }

  std::printf("\nrings' search (the patches, Hough, the ink outlines and the refinement on the GPU;\n"
              "beside, Hough, the outlines and the refinement on the CPU), microseconds per frame; same: the\n"
              "same segments, ends within 0.001 px (the GPU's double atan2, cos and sin may round otherwise)\n");
  std::printf("  size        rings   in_ellipses CPU   with CudaRingPatches   lines on the CPU   ratio   same\n");
  vg::cuda::CudaRingPatches patches_gpu;
  vg::cuda::PatchScratch scratch;
  std::string error;
  bool ok = true;
  for (cv::Size size : {cv::Size(640, 480), cv::Size(1920, 1080)}) {
    vg::media::SceneParams p;
    p.frame = size;
    p.pattern = vg::Pattern::Triangles;
    p.diameter_px = 0.3f * float(size.height);
    p.center = {0.5f * size.width, 0.5f * size.height};
    p.noise_sigma = 3.f;
    cv::Mat gray;
    cv::cvtColor(vg::media::render_scene(p).image, gray, cv::COLOR_BGR2GRAY);
    const vg::SegmentFinder finder;
    vg::Ellipse ring;
    ring.center = p.center;
    ring.axes = {p.diameter_px, p.diameter_px};
    for (int count : {1, 4, 12}) {
      // The pad's ring, and copies of it over the frame (most on the ground).
      std::vector<vg::Ellipse> rings;
      for (int i = 0; i < count; ++i) {
        vg::Ellipse e = ring;
        e.center += cv::Point2f(float(97 * i % (size.width / 2)) - 0.25f * size.width, float(61 * i % (size.height / 2)) - 0.25f * size.height);
        rings.push_back(e);
      }
      const auto on_gpu_with = [&](bool device_hough) {
        return vg::SegmentFinder::PatchFunc([&, device_hough](std::vector<vg::SegmentFinder::RingPatch>& patches) {
          ok = vg::cuda::make_patches_on_device(patches_gpu, finder, gray, nullptr, patches, scratch, device_hough,
                                                error) && ok;
          if (!ok) patches.clear();  // as the element: no patch, no segment
        });
      };
      const vg::SegmentFinder::PatchFunc on_gpu = on_gpu_with(true), lines_on_cpu = on_gpu_with(false);
      (void)finder.in_ellipses(gray, rings, on_gpu);  // warm-up: the device buffers
      const double cpu_us = median_us(reps, [&] { (void)finder.in_ellipses(gray, rings); });
      (void)finder.in_ellipses(gray, rings, lines_on_cpu);
      const double gpu_us = median_us(reps, [&] { (void)finder.in_ellipses(gray, rings, on_gpu); });
      const double half_us = median_us(reps, [&] { (void)finder.in_ellipses(gray, rings, lines_on_cpu); });
      const auto a = finder.in_ellipses(gray, rings), c = finder.in_ellipses(gray, rings, on_gpu),
                 d = finder.in_ellipses(gray, rings, lines_on_cpu);
      if (!ok) {
        std::printf("  %dx%d: %s\n", size.width, size.height, error.c_str());
        return 1;
      }
      bool same = a.size() == c.size() && a.size() == d.size();
      auto close = [](cv::Point2f p, cv::Point2f q) { return cv::norm(p - q) <= 1e-3; };
      for (size_t k = 0; same && k < a.size(); ++k)
        same = close(a[k].a, c[k].a) && close(a[k].b, c[k].b) && close(a[k].a, d[k].a) && close(a[k].b, d[k].b);
      std::printf("  %4dx%-5d %6d %17.0f %22.0f %21.0f %7.1fx   %s\n", size.width, size.height, count, cpu_us, gpu_us,
                  half_us, cpu_us / gpu_us, same ? "yes" : "NO");
    }
  }
  return 0;
}
