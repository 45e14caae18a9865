// Landing speed benchmark: microseconds per frame for each stage and end to
// end, on one thread, at three frame sizes, beside the thesis baseline
// measured in the same run.
//
//   ninja -C build tests/bench/bench-landing-speed && build/tests/bench/bench-landing-speed [--reps 50]
//
// Scenes per size: three with a pad about a quarter of the frame height across
// (cross, triangles, triangles tilted 35 degrees; mild noise) and one without
// a pad (ground and distractors). Each stage is timed on its own inputs,
// taken from one untimed run of the chain; a figure is the median over the
// repetitions of one scene, averaged over the scenes with a pad; the frame
// without one is reported beside them.
#include "scene/scene.h"
#include "thesis_baseline.h"
#include "vision/landing_detector.h"

#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

namespace {

using Clock = std::chrono::steady_clock;

enum Stage { Binarize, Ellipses, Segments, Join, Match, EndToEnd, kStages };
const char* const kStageNames[kStages] = {"binarize", "ellipses", "segments", "join", "match", "end to end"};

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

template <class F>
double time_us(F&& f) {
  const auto t = Clock::now();
  f();
  return std::chrono::duration<double, std::micro>(Clock::now() - t).count();
}

std::vector<vg::media::SceneParams> scenes_for(cv::Size frame) {
  std::vector<vg::media::SceneParams> out;
  const float d = 0.25f * float(frame.height);
  const cv::Point2f centre(0.55f * float(frame.width), 0.45f * float(frame.height));
  auto pad = [&](vg::Pattern pattern, float rotation, float tilt, uint32_t seed) {
    vg::media::SceneParams p;
    p.frame = frame;
    p.pattern = pattern;
    p.diameter_px = d;
    p.center = centre;
    p.rotation_deg = rotation;
    p.tilt_deg = tilt;
    p.tilt_axis_deg = 20;
    p.noise_sigma = 3;
    p.distractors = 4;
    p.seed = seed;
    return p;
  };
  out.push_back(pad(vg::Pattern::Cross, 20, 0, 1));
  out.push_back(pad(vg::Pattern::Triangles, 110, 0, 2));
  out.push_back(pad(vg::Pattern::Triangles, 250, 35, 3));
  vg::media::SceneParams empty = pad(vg::Pattern::Cross, 0, 0, 4);
  empty.pattern = std::nullopt;
  empty.distractors = 8;
  out.push_back(empty);
  return out;
}

struct Row {
  double ours[kStages] = {};
  double base[kStages] = {};
  size_t found = 0, base_found = 0;  // detections, to see that the timed chain works
};

// One scene: per-stage medians over `reps` repetitions, vguide and baseline.
Row measure(const cv::Mat& gray, int reps) {
  const vg::LandingParams params;
  const vg::Binarizer binarizer(params.binarize);
  const vg::EllipseFinder ellipse_finder(params.ellipses);
  const vg::SegmentFinder segment_finder(params.segments);
  const vg::LineJoiner joiner(params.join);
  const vg::PatternMatcher matcher(params.match);
  const vg::LandingDetector detector(params);

  // The stages' inputs, from one untimed run (also warms caches and buffers).
  vg::LandingResult chain;
  detector.run(gray, chain);

  std::vector<double> ours[kStages], base[kStages];
  vg::BinarizeResult binary;
  vg::LandingResult result;
  for (int r = 0; r < reps; ++r) {
    ours[Binarize].push_back(time_us([&] { binarizer.run(gray, binary); }));
    ours[Ellipses].push_back(time_us([&] { (void)ellipse_finder.run(chain.binary.mask, gray); }));
    ours[Segments].push_back(
        time_us([&] { (void)vg::find_segments(segment_finder, joiner, matcher, gray, chain.binary.mask, chain.ellipses); }));
    ours[Join].push_back(time_us([&] { (void)joiner.run(chain.segments, chain.ellipses, gray); }));
    ours[Match].push_back(time_us([&] {
      (void)matcher.run(chain.joined.lines, chain.joined.intersections, chain.ellipses, gray);
    }));
    ours[EndToEnd].push_back(time_us([&] { detector.run(gray, result); }));

    vg::bench::BaselineTimes t;
    const double total = time_us([&] { (void)vg::bench::thesis_detect(gray, &t); });
    base[Binarize].push_back(t.binarize_us);
    base[Ellipses].push_back(t.ellipses_us);
    base[Segments].push_back(t.segments_us);
    base[Join].push_back(t.join_us);
    base[Match].push_back(t.match_us);
    base[EndToEnd].push_back(total);
  }
  Row row;
  for (int s = 0; s < kStages; ++s) row.ours[s] = median(ours[s]), row.base[s] = median(base[s]);
  row.found = result.detections.size();
  row.base_found = vg::bench::thesis_detect(gray).size();
  return row;
}

}  // namespace

int main(int argc, char** argv) {
  int reps = 50;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--reps") && i + 1 < argc) reps = std::max(1, std::atoi(argv[++i]));
    else {
      std::fprintf(stderr, "usage: %s [--reps N]\n", argv[0]);
      return 2;
    }
  }
  std::printf("bench-landing-speed: rerun with\n"
              "  ninja -C build tests/bench/bench-landing-speed && build/tests/bench/bench-landing-speed --reps %d\n"
              "one thread (cv::setNumThreads(1)); us per frame, median of %d repetitions per scene,\n"
              "3 scenes with a pad (~0.25 x height, figures averaged) and 1 without\n",
              reps, reps);
  cv::setNumThreads(1);

  // Frames with a pad and the frame without one are summarised apart: the
  // frame fallback makes the second cost something else entirely.
  double vga_pad = 0, vga_pad_base = 0, vga_empty = 0, vga_empty_base = 0;
  for (const cv::Size frame : {cv::Size(640, 480), cv::Size(1280, 720), cv::Size(1920, 1080)}) {
    Row pad, empty;
    int pads = 0;
    const auto scenes = scenes_for(frame);
    std::printf("\n== %dx%d ==\n", frame.width, frame.height);
    for (const auto& p : scenes) {
      cv::Mat gray;
      cv::cvtColor(vg::media::render_scene(p).image, gray, cv::COLOR_BGR2GRAY);
      const Row row = measure(gray, reps);
      std::printf("  scene %-9s rotation %3.0f tilt %2.0f: end to end %8.1f us (%zu found), baseline %8.1f us (%zu found)\n",
                  p.pattern ? vg::pattern_name(*p.pattern) : "no pad", p.rotation_deg, p.tilt_deg, row.ours[EndToEnd],
                  row.found, row.base[EndToEnd], row.base_found);
      Row& sum = p.pattern ? pad : empty;
      pads += bool(p.pattern);
      for (int s = 0; s < kStages; ++s) sum.ours[s] += row.ours[s], sum.base[s] += row.base[s];
    }
    for (int s = 0; s < kStages; ++s) pad.ours[s] /= pads, pad.base[s] /= pads;
    auto ratio = [](double base, double ours) { return ours > 0 ? base / ours : 0.0; };
    std::printf("  %-12s | %-32s | %-32s\n", "", "  with a pad (mean of 3 scenes)", "  without a pad");
    std::printf("  %-12s | %10s %10s %9s | %10s %10s %9s\n", "stage", "vguide us", "baseline", "ratio", "vguide us",
                "baseline", "ratio");
    for (int s = 0; s < kStages; ++s)
      std::printf("  %-12s | %10.1f %10.1f %8.2fx | %10.1f %10.1f %8.2fx\n", kStageNames[s], pad.ours[s],
                  pad.base[s], ratio(pad.base[s], pad.ours[s]), empty.ours[s], empty.base[s],
                  ratio(empty.base[s], empty.ours[s]));
    if (frame.width == 640) {
      vga_pad = pad.ours[EndToEnd], vga_pad_base = pad.base[EndToEnd];
      vga_empty = empty.ours[EndToEnd], vga_empty_base = empty.base[EndToEnd];
    }
  }
  std::printf("\n  (segments includes the frame-fallback decision: a join and a match when the ellipses'\n"
              "   segments match nothing, then the whole-frame search; end to end is LandingDetector::run,\n"
              "   measured on its own; ratio = baseline / vguide)\n");
  auto verdict = [](double ours, double base) { return ours <= 2000 && base >= 3 * ours ? "met" : "NOT met"; };
  std::printf("\ntarget: <= 2000 us end to end at 640x480 and >= 3x faster than the baseline\n"
              "  with a pad:    %8.1f us, %6.2fx  -> %s\n"
              "  without a pad: %8.1f us, %6.2fx  -> %s\n",
              vga_pad, vga_pad > 0 ? vga_pad_base / vga_pad : 0.0, verdict(vga_pad, vga_pad_base), vga_empty,
              vga_empty > 0 ? vga_empty_base / vga_empty : 0.0, verdict(vga_empty, vga_empty_base));
  return 0;
}
