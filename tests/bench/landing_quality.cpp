// Landing quality benchmark: vguide's chain and the thesis baseline on one
// generated set (fixed seed), measured in the same run.
//
//   build/tests/bench/bench-landing-quality [--count 600] [--seed 1] [--width 640 --height 480]
//                                           [--method otsu|otsu3|adaptive|fixed] [--adaptive-c C] [--noise-factor F]
//                                           [--angle-step DEG] [--no-thicken] [--rn PX] [--blur K] [--block B] [--failures DIR]
//                                           [--scope ellipses|frame|ellipses-then-frame] [--frame-min-extent F]
//                                           [--blurred-min-correlation C] [--cuda-rings]
//
// --cuda-rings: the mask's rings as vgcudaellipsefinder finds them (no
// findContours: the union-find labelling and filled moments of
// cuda/kernels/ring_ops.h, the cut rings' arcs of arc_ops.h, their
// per-thread functions run on the CPU, tests/cuda/ring_grid.h): where the
// CUDA chain's answers are not the CPU's by design (its other stages are
// grid-tested to give the CPU's, but for the GPU's double rounding and a
// mask's pixels at the threshold), so close to the CUDA chain's quality,
// measured without a GPU.
//
// Prints recall by diameter and by tilt, false positives per frame, centre and
// heading error (median and p95). A detection is correct when it names the right
// pattern, its centre lies within max(2 px, 0.25 x ring radius) of the truth and
// (triangles) its heading within 15 degrees; every other detection is a false
// positive.
#include "ring_grid.h"
#include "scene/scene.h"
#include "thesis_baseline.h"
#include "vision/landing_detector.h"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

namespace {

struct Bin {
  const char* label;
  float lo, hi;
  int frames = 0, found = 0;
};

struct Tally {
  std::vector<Bin> by_diameter, by_tilt;
  int frames = 0, false_positives = 0, target_frames = 0, target_found = 0;
  int far_frames = 0, far_found = 0;  // 14-24 px at tilt <= 45
  // The same by what damaged the frame (a frame may count in several):
  // clean, blur sigma >= 0.8 px, motion blur >= 2 px, JPEG quality <= 60.
  int far_by_damage[4][2] = {};  // [kind][frames, found]
  std::vector<double> center_error, heading_error;
};

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, size_t(q * double(v.size() - 1) + 0.5))];
}

Tally make_tally(int height) {
  Tally t;
  const float h = float(height);
  t.by_diameter = {{"14-24 px", 14, 24}, {"24-48 px", 24, 48}, {"48-96 px", 48, 96}, {"96-192 px", 96, 192},
                   {"192 px-frame height", 192, h}, {"> frame height (close)", h, 1e9f}};
  t.by_tilt = {{"tilt 0-15", 0, 15}, {"tilt 15-30", 15, 30}, {"tilt 30-45", 30, 45}, {"tilt 45-60", 45, 61}};
  return t;
}

void score(Tally& t, const vg::media::SceneParams& p, const vg::media::SceneTruth& truth,
           const std::vector<vg::Detection>& found, bool& hit) {
  ++t.frames;
  hit = false;
  for (const vg::Detection& d : found) {
    // A heading off by more than 15 degrees points the vehicle the wrong way:
    // that detection is false, not merely inaccurate.
    const bool heading_ok = !truth.heading_deg || !d.heading_deg ||
                            std::min(std::abs(*d.heading_deg - *truth.heading_deg),
                                     360.f - std::abs(*d.heading_deg - *truth.heading_deg)) <= 15.f;
    const bool correct = truth.has_pattern && !hit && d.pattern == truth.pattern && heading_ok &&
                         cv::norm(d.center - truth.center) <= std::max(2.0, 0.25 * truth.radius_px);
    if (!correct) {
      ++t.false_positives;
      continue;
    }
    hit = true;
    t.center_error.push_back(cv::norm(d.center - truth.center));
    if (truth.heading_deg && d.heading_deg) {
      double e = std::abs(*d.heading_deg - *truth.heading_deg);
      t.heading_error.push_back(std::min(e, 360.0 - e));
    }
  }
  if (!truth.has_pattern) return;
  for (Bin& b : t.by_diameter)
    if (p.diameter_px >= b.lo && p.diameter_px < b.hi) b.frames++, b.found += hit;
  for (Bin& b : t.by_tilt)
    if (p.tilt_deg >= b.lo && p.tilt_deg < b.hi && p.diameter_px < float(p.frame.height))
      b.frames++, b.found += hit;
  // The target: diameters from 24 px to the frame height at tilt <= 45.
  if (p.diameter_px >= 24 && p.diameter_px <= float(p.frame.height) && p.tilt_deg <= 45)
    t.target_frames++, t.target_found += hit;
  // The far target (>= 90%) for 14-24 px; the issue names the tilt for the
  // other range only, so both readings are printed.
  if (p.diameter_px < 24 && p.tilt_deg <= 45) {
    t.far_frames++, t.far_found += hit;
    const bool blurred = p.blur_sigma >= 0.8f, smeared = p.motion_blur_px >= 2.f;
    const bool jpeg = p.jpeg_quality > 0 && p.jpeg_quality <= 60;
    const bool kinds[4] = {!blurred && !smeared && !jpeg, blurred, smeared, jpeg};
    for (int k = 0; k < 4; ++k)
      if (kinds[k]) t.far_by_damage[k][0]++, t.far_by_damage[k][1] += hit;
  }
}

void print(const char* name, const Tally& t) {
  std::printf("\n== %s ==\n", name);
  for (const Bin& b : t.by_diameter)
    std::printf("  recall %-24s %6.1f%%  (%d/%d)\n", b.label, b.frames ? 100.0 * b.found / b.frames : NAN, b.found,
                b.frames);
  for (const Bin& b : t.by_tilt)
    std::printf("  recall %-24s %6.1f%%  (%d/%d, diameter < frame height)\n", b.label,
                b.frames ? 100.0 * b.found / b.frames : NAN, b.found, b.frames);
  std::printf("  recall 24 px-frame height, tilt <= 45: %.1f%% (%d/%d)   [target >= 99%%]\n",
              t.target_frames ? 100.0 * t.target_found / t.target_frames : NAN, t.target_found, t.target_frames);
  std::printf("  recall 14-24 px: %.1f%% at any tilt (above), %.1f%% (%d/%d) at tilt <= 45   [target >= 90%%]\n",
              t.by_diameter[0].frames ? 100.0 * t.by_diameter[0].found / t.by_diameter[0].frames : NAN,
              t.far_frames ? 100.0 * t.far_found / t.far_frames : NAN, t.far_found, t.far_frames);
  const char* damage[4] = {"clean", "blur >= 0.8 px", "motion >= 2 px", "JPEG <= 60"};
  std::printf("    14-24 px at tilt <= 45 by damage:");
  for (int k = 0; k < 4; ++k)
    std::printf(" %s %d/%d%s", damage[k], t.far_by_damage[k][1], t.far_by_damage[k][0], k < 3 ? "," : "\n");
  std::printf("  false positives: %d in %d frames = %.4f per frame   [target <= 0.001]\n", t.false_positives, t.frames,
              double(t.false_positives) / std::max(1, t.frames));
  std::printf("  centre error px: median %.3f  p95 %.3f   [target median <= 0.3]\n", percentile(t.center_error, 0.5),
              percentile(t.center_error, 0.95));
  std::printf("  heading error deg: median %.3f  p95 %.3f   [target median <= 0.5]\n",
              percentile(t.heading_error, 0.5), percentile(t.heading_error, 0.95));
}

}  // namespace

int main(int argc, char** argv) {
  int count = 600, width = 640, height = 480;
  unsigned seed = 1;
  std::string failures;
  bool cuda_rings = false;
  vg::LandingParams params;
  for (int i = 1; i < argc; ++i) {
    auto next = [&]() -> const char* {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "%s needs a value\n", argv[i]);
        std::exit(2);
      }
      return argv[++i];
    };
    if (!std::strcmp(argv[i], "--count")) count = std::atoi(next());
    else if (!std::strcmp(argv[i], "--seed")) seed = unsigned(std::atol(next()));
    else if (!std::strcmp(argv[i], "--width")) width = std::atoi(next());
    else if (!std::strcmp(argv[i], "--height")) height = std::atoi(next());
    else if (!std::strcmp(argv[i], "--failures")) failures = next();
    else if (!std::strcmp(argv[i], "--frame-hough-peaks")) params.segments.frame_hough = vg::FrameHough::Peaks;
    else if (!std::strcmp(argv[i], "--cuda-rings")) cuda_rings = true;
    else if (!std::strcmp(argv[i], "--adaptive-c")) params.binarize.adaptive_c = std::atof(next());
    else if (!std::strcmp(argv[i], "--blur")) params.binarize.blur_size = std::atoi(next());
    else if (!std::strcmp(argv[i], "--far-ring")) params.match.far_ring_radius = float(std::atof(next()));
    else if (!std::strcmp(argv[i], "--max-offset")) params.binarize.adaptive_max_offset = std::atof(next());
    else if (!std::strcmp(argv[i], "--noise-factor")) params.binarize.adaptive_noise_factor = std::atof(next());
    else if (!std::strcmp(argv[i], "--angle-step")) params.segments.hough_angle_step = std::atof(next());
    else if (!std::strcmp(argv[i], "--no-thicken")) params.segments.thicken_edges = false;
    else if (!std::strcmp(argv[i], "--rn")) params.segments.normalized_radius = std::atoi(next());
    else if (!std::strcmp(argv[i], "--block")) params.binarize.adaptive_block = std::atoi(next());
    else if (!std::strcmp(argv[i], "--small-ring-radius")) params.ellipses.small_ring_radius = float(std::atof(next()));
    else if (!std::strcmp(argv[i], "--small-ring-factor")) params.ellipses.small_ring_noise_factor = float(std::atof(next()));
    else if (!std::strcmp(argv[i], "--small-ring-offset")) params.ellipses.small_ring_min_offset = float(std::atof(next()));
    else if (!std::strcmp(argv[i], "--small-ring-block")) params.ellipses.small_ring_block = std::atoi(next());
    else if (!std::strcmp(argv[i], "--small-ring-seeds")) params.ellipses.small_ring_seeds = std::atoi(next());
    else if (!std::strcmp(argv[i], "--small-ring-papers")) params.ellipses.small_ring_papers = std::atoi(next());
    else if (!std::strcmp(argv[i], "--min-relative-correlation")) params.match.min_relative_correlation = float(std::atof(next()));
    else if (!std::strcmp(argv[i], "--min-correlation-margin")) params.match.min_correlation_margin = float(std::atof(next()));
    else if (!std::strcmp(argv[i], "--blurred-min-correlation")) params.match.blurred_min_correlation = float(std::atof(next()));
    else if (!std::strcmp(argv[i], "--frame-max-side")) params.segments.frame_max_side = std::atoi(next());
    else if (!std::strcmp(argv[i], "--frame-min-extent")) params.segments.frame_min_extent = float(std::atof(next()));
    else if (!std::strcmp(argv[i], "--scope")) {
      const std::string m = next();
      params.segments.scope = m == "ellipses" ? vg::SegmentScope::Ellipses
                              : m == "frame"  ? vg::SegmentScope::Frame
                                              : vg::SegmentScope::EllipsesThenFrame;
    }
    else if (!std::strcmp(argv[i], "--method")) {
      const std::string m = next();
      params.binarize.method = m == "adaptive" ? vg::ThresholdMethod::Adaptive
                               : m == "fixed"  ? vg::ThresholdMethod::Fixed
                               : m == "otsu3"  ? vg::ThresholdMethod::Otsu3
                                               : vg::ThresholdMethod::Otsu;
    }
    else {
      std::fprintf(stderr, "usage: %s [--count N] [--seed S] [--width W --height H] [--failures DIR]\n", argv[0]);
      return 2;
    }
  }
  cv::setNumThreads(1);
  const auto set = vg::media::make_benchmark_set(seed, count, {width, height});
  vg::LandingDetector detector(params);
  if (cuda_rings)  // vgcudaellipsefinder's mask rings, its kernels run on the CPU
    detector.set_mask_rings(
        [&](const cv::Mat& mask) { return vg::test::grid_rings(mask.isContinuous() ? mask : mask.clone(), params.ellipses); });
  vg::LandingResult result;
  Tally ours = make_tally(height), baseline = make_tally(height);
  cv::Mat gray;
  double detector_us = 0;  // vguide's time, for a rough view of what a setting costs (bench-landing-speed is the speed figure)
  for (size_t i = 0; i < set.size(); ++i) {
    const vg::media::Scene scene = vg::media::render_scene(set[i]);
    cv::cvtColor(scene.image, gray, cv::COLOR_BGR2GRAY);
    const auto started = std::chrono::steady_clock::now();
    detector.run(gray, result);
    detector_us += std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - started).count();
    bool hit = false, base_hit = false;
    score(ours, set[i], scene.truth, result.detections, hit);
    score(baseline, set[i], scene.truth, vg::bench::thesis_detect(gray), base_hit);
    const bool failed = (scene.truth.has_pattern && !hit) || result.detections.size() > size_t(hit);
    if (failed && !failures.empty()) {
      char name[64];
      std::snprintf(name, sizeof name, "/%05zu-%s-d%.0f-t%.0f.png", i,
                    scene.truth.has_pattern ? (hit ? "fp" : "miss") : "fp-empty", set[i].diameter_px, set[i].tilt_deg);
      cv::imwrite(failures + name, gray);  // exactly what the detector saw
      std::printf("failure %s: truth (%.2f, %.2f) r %.1f heading %.1f;", name + 1, scene.truth.center.x,
                  scene.truth.center.y, scene.truth.radius_px, scene.truth.heading_deg.value_or(-1.f));
      for (const vg::Detection& d : result.detections)
        std::printf(" found %s (%.2f, %.2f) heading %.1f", vg::pattern_name(d.pattern), d.center.x, d.center.y,
                    d.heading_deg.value_or(-1.f));
      std::printf("\n");
    }
  }
  std::printf("landing quality: %d frames %dx%d, seed %u (both patterns, %s)%s\n", count, width, height, seed,
              "generated by vg::media::make_benchmark_set",
              cuda_rings ? "; the mask's rings as vgcudaellipsefinder finds them (its kernels on the CPU)" : "");
  print("vguide", ours);
  std::printf("  mean time per frame: %.0f us (one thread; a rough figure, see bench-landing-speed)\n",
              detector_us / double(std::max<size_t>(1, set.size())));
  print("thesis baseline (same frames)", baseline);
  return 0;
}
