// The line joiner and the pattern matcher's far-ring figure comparison, CPU
// beside GPU in one run, microseconds per frame:
// - joiner: vg::LineJoiner::run on its own (one thread) against the whole
//   join on the GPU (CudaLineJoiner: the inputs made and uploaded, the
//   frame's upload, the kernels, the one copy back and the answer made into
//   a JoinResult, all counted), on a pad of 0.4 x the height (the rings'
//   segments) and on one larger than the frame (the whole frame's) at
//   640x480, 1280x720 and 1920x1080, and whether both give the same lines
//   (within 0.02 px) and intersections (within 0.05 px);
// - line rules: vg::line_rule_detections (every region's cross and
//   triangles, one thread) against CudaLineRules (the inputs made and
//   uploaded, the frame's upload, the kernel, the copy back and the
//   detections made, all counted) on the same scenes' joined lines, and
//   whether both find the same;
// - figures: 1, 8 and 32 far rings compared with every template, sharp and
//   seen through blur
//   (vg::match_figure on one thread against CudaFigures, the frame's upload
//   and the correlations' download counted) at 1920x1080, and whether both
//   give the same figures.
//
//   ninja -C build tests/bench/bench-cuda-lines && build/tests/bench/bench-cuda-lines [--reps 50]
//
// Without a CUDA device it says so and exits 0 (there is nothing to measure).
#include "bench_util.h"
#include "cuda_join.h"
#include "cuda_figures.h"
#include "figure_plan.h"
#include "line_plan.h"
#include "cuda_match.h"
#include "match_plan.h"
#include "scene/scene.h"
#include "vision/landing_detector.h"

#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <cstdio>

using vgbench::median_us;

int main(int argc, char** argv) {
  const int reps = vgbench::reps_from(argc, argv);
  if (const std::string missing = vg::cuda::device_missing(); !missing.empty()) {
    std::printf("bench-cuda-lines: no CUDA device (%s); nothing measured\n", missing.c_str());
    return 0;
  }
  cv::setNumThreads(1);
  const vg::LandingParams params;
  const vg::LandingDetector detector(params);
  const vg::LineJoiner joiner(params.join);
  std::string error;
  bool ok = true;

  // A triangles pad of 0.4 x the frame's height, or one larger than the frame (close).
  auto scene = [](cv::Size size, bool close) {
    vg::media::SceneParams p;
    p.frame = size;
    p.pattern = vg::Pattern::Triangles;
    p.diameter_px = (close ? 1.5f : 0.4f) * float(size.height);
    p.center = {0.5f * size.width, 0.5f * size.height};
    p.rotation_deg = 25.f;
    p.noise_sigma = 3.f;
    p.distractors = 4;
    cv::Mat gray;
    cv::cvtColor(vg::media::render_scene(p).image, gray, cv::COLOR_BGR2GRAY);
    return gray;
  };
  std::printf("line joiner, median of %d runs, microseconds per frame (CPU: one thread)\n", reps);
  std::printf("  size       search  segments lines crossings   join CPU   join GPU (all counted)   ratio   same\n");
  const vg::SegmentFinder finder(params.segments);
  vg::cuda::CudaLineJoiner gpu;
  vg::cuda::JoinPack pack;
  for (cv::Size size : {cv::Size(640, 480), cv::Size(1280, 720), cv::Size(1920, 1080)}) {
    for (bool close : {false, true}) {
      const cv::Mat gray = scene(size, close);
      vg::LandingResult r;
      detector.run(gray, r);
      const std::vector<vg::Segment> segments = close ? finder.in_frame(gray) : r.segments;
      auto gpu_join = [&] {
        vg::JoinResult out;
        std::string why;
        vg::cuda::JoinBack back;
        ok = ok && vg::cuda::pack_join(segments, r.ellipses, gray.size(), params.join, true, pack, why);
        if (!why.empty()) error = why;
        ok = ok && gpu.run(pack, gray.data, int(gray.step), nullptr, back, error);
        ok = ok && vg::cuda::unpack_join(pack, back, out, &error);
        return out;
      };
      (void)gpu_join();  // warm-up: the device buffers
      const double cpu_us = median_us(reps, [&] { (void)joiner.run(segments, r.ellipses, gray); });
      const double gpu_us = median_us(reps, [&] { (void)gpu_join(); });
      const vg::JoinResult a = joiner.run(segments, r.ellipses, gray), b = gpu_join();
      if (!ok) {
        std::printf("  %dx%d: %s\n", size.width, size.height, error.c_str());
        return 1;
      }
      bool same = a.lines.size() == b.lines.size() && a.intersections.size() == b.intersections.size();
      for (size_t i = 0; same && i < a.lines.size(); ++i) {
        const cv::Point2f d = b.lines[i].point - a.lines[i].point;
        same = std::abs(d.x * a.lines[i].dir.y - d.y * a.lines[i].dir.x) <= 0.02f &&
               a.lines[i].segments == b.lines[i].segments;
      }
      for (size_t i = 0; same && i < a.intersections.size(); ++i)
        same = cv::norm(a.intersections[i].point - b.intersections[i].point) <= 0.05;
      std::printf("  %4dx%-5d %-7s %9zu %5zu %9zu %10.0f %23.0f %7.1fx   %s\n", size.width, size.height,
                  close ? "frame" : "rings", segments.size(), a.lines.size(), a.intersections.size(), cpu_us, gpu_us,
                  cpu_us / gpu_us, same ? "yes" : "NO");
    }
  }

  std::printf("line rules, median of %d runs, microseconds per frame (CPU: one thread)\n", reps);
  std::printf("  size       search  lines regions found   rules CPU   rules GPU (all counted)   ratio   same\n");
  vg::cuda::CudaLineRules rules_gpu;
  vg::cuda::MatchPack match_pack;
  std::vector<vg::cuda_ops::MatchAnswer> answers;
  for (cv::Size size : {cv::Size(640, 480), cv::Size(1280, 720), cv::Size(1920, 1080)}) {
    for (bool close : {false, true}) {
      const cv::Mat gray = scene(size, close);
      vg::LandingResult r;
      detector.run(gray, r);
      const vg::JoinResult joined = joiner.run(close ? finder.in_frame(gray) : r.segments, r.ellipses, gray);
      auto gpu_rules = [&] {
        vg::cuda::pack_match(joined.lines, joined.intersections, r.ellipses, gray.size(), params.match, match_pack);
        ok = rules_gpu.run(match_pack, gray.data, int(gray.step), nullptr, answers, error) && ok;
        std::vector<std::vector<vg::Detection>> out;
        ok = ok && vg::cuda::unpack_match(match_pack, answers.data(), out, &error);
        return out;
      };
      auto cpu_rules = [&] {
        return vg::line_rule_detections(params.match, joined.lines, joined.intersections, r.ellipses, gray);
      };
      (void)gpu_rules();  // warm-up: the device buffers
      const double cpu_us = median_us(reps, [&] { (void)cpu_rules(); });
      const double gpu_us = median_us(reps, [&] { (void)gpu_rules(); });
      const auto a = cpu_rules(), b = gpu_rules();
      if (!ok) {
        std::printf("  %dx%d: %s\n", size.width, size.height, error.c_str());
        return 1;
      }
      bool same = a.size() == b.size();
      size_t found = 0;
      for (size_t e = 0; same && e < a.size(); ++e) {
        same = a[e].size() == b[e].size();
        for (size_t k = 0; same && k < a[e].size(); ++k)
          same = a[e][k].pattern == b[e][k].pattern && cv::norm(a[e][k].center - b[e][k].center) <= 1e-3;
        found += a[e].size();
      }
      std::printf("  %4dx%-5d %-7s %5zu %7zu %5zu %11.0f %25.0f %7.1fx   %s\n", size.width, size.height,
                  close ? "frame" : "rings", joined.lines.size(), a.size(), found, cpu_us, gpu_us, cpu_us / gpu_us,
                  same ? "yes" : "NO");
    }
  }

  std::printf("far-ring figures at 1920x1080, median of %d runs, microseconds per frame (CPU: one thread)\n", reps);
  std::printf("  rings   CPU (match_figure)   GPU (up+down)   ratio   same\n");
  vg::cuda::FlatFigureBank bank;
  vg::cuda::flatten_figure_bank(bank);
  vg::cuda::CudaFigures figures;
  vg::media::SceneParams p;
  p.frame = {1920, 1080};
  p.pattern = vg::Pattern::Triangles;
  p.diameter_px = 30.f;
  p.center = {700.f, 500.f};
  p.noise_sigma = 3.f;
  cv::Mat gray;
  cv::cvtColor(vg::media::render_scene(p).image, gray, cv::COLOR_BGR2GRAY);
  vg::LandingResult r;
  detector.run(gray, r);
  if (r.ellipses.empty()) {
    std::printf("  the far pad's ring was not found: nothing to compare\n");
    return 1;
  }
  // The pad's ring, and n - 1 copies of it moved over the frame (the
  // ground's texture inside them: most are turned down, as off-pad rings
  // are), and their frames for the GPU.
  auto rings_of = [&](int n, std::vector<vg::Ellipse>& rings, std::vector<vg::cuda_ops::FigureRing>& frames) {
    rings.clear();
    frames.clear();
    for (int i = 0; i < n; ++i) {
      vg::Ellipse e = r.ellipses.front();
      e.center += cv::Point2f(float(53 * i % 1100), float(31 * i % 500));
      rings.push_back(e);
      frames.push_back(vg::cuda::figure_ring(e));
    }
  };
  for (int n : {1, 8, 32}) {
    std::vector<vg::Ellipse> rings;
    std::vector<vg::cuda_ops::FigureRing> frames;
    rings_of(n, rings, frames);
    std::vector<int> valid;
    std::vector<float> correlations;
    auto gpu_run = [&] {
      ok = figures.run(gray.data, int(gray.step), gray.cols, gray.rows, frames, params.match.min_contrast, bank,
                       valid, correlations, error) && ok;
    };
    gpu_run();
    const double cpu_us = median_us(reps, [&] {
      for (const vg::Ellipse& e : rings) (void)vg::match_figure(gray, e, true, true, params.match.min_contrast);
    });
    const double gpu_us = median_us(reps, gpu_run);
    bool same = ok;
    for (size_t i = 0; same && i < rings.size(); ++i) {
      const auto c = vg::match_figure(gray, rings[i], true, true, params.match.min_contrast);
      const auto g = vg::cuda::figure_from_row(rings[i], valid[i] != 0, correlations.data() + i * size_t(bank.count),
                                               true, true);
      same = c.has_value() == g.has_value() && (!c || (c->pattern == g->pattern &&
                                                        std::abs(c->correlation - g->correlation) < 1e-4f));
    }
    if (!ok) {
      std::printf("  %d rings: %s\n", n, error.c_str());
      return 1;
    }
    std::printf("  %5d %20.0f %15.0f %7.1fx   %s\n", n, cpu_us, gpu_us, cpu_us / gpu_us, same ? "yes" : "NO");
  }

  // The drawing seen through blur, on the same rings.
  std::printf("blurred far-ring figures at 1920x1080, median of %d runs, microseconds per frame (CPU: one thread)\n",
              reps);
  std::printf("  rings   CPU (match_blurred_figure)   GPU (up+down)   ratio   same\n");
  vg::cuda::FlatBlurredBank blurred;
  vg::cuda::flatten_blurred_bank(blurred);
  for (int n : {1, 8, 32}) {
    std::vector<vg::Ellipse> rings;
    std::vector<vg::cuda_ops::FigureRing> frames;
    rings_of(n, rings, frames);
    std::vector<int> valid;
    std::vector<float> correlations;
    auto gpu_run = [&] {
      ok = figures.run_blurred(gray.data, int(gray.step), gray.cols, gray.rows, frames, params.match.min_contrast,
                               blurred, valid, correlations, error) && ok;
    };
    gpu_run();
    const double cpu_us = median_us(reps, [&] {
      for (const vg::Ellipse& e : rings) (void)vg::match_blurred_figure(gray, e, true, true, params.match.min_contrast);
    });
    const double gpu_us = median_us(reps, gpu_run);
    bool same = ok;
    for (size_t i = 0; same && i < rings.size(); ++i) {
      const auto c = vg::match_blurred_figure(gray, rings[i], true, true, params.match.min_contrast);
      const auto g = vg::cuda::blurred_figure_from_row(rings[i], valid[i] != 0,
                                                       correlations.data() + i * size_t(blurred.count), blurred, true,
                                                       true);
      same = c.has_value() == g.has_value() && (!c || (c->pattern == g->pattern &&
                                                        std::abs(c->correlation - g->correlation) < 1e-4f));
    }
    if (!ok) {
      std::printf("  %d rings: %s\n", n, error.c_str());
      return 1;
    }
    std::printf("  %5d %28.0f %15.0f %7.1fx   %s\n", n, cpu_us, gpu_us, cpu_us / gpu_us, same ? "yes" : "NO");
  }
  return 0;
}
