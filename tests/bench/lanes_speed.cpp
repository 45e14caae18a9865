// Lane finder speed per 960x540 frame on one core (cv::setNumThreads(1)):
// the whole vg::LaneFinder::find, two of its steps' OpenCV work timed alone
// (warpPerspective, which its remap tables replace; the colour mask without
// the ridge), and beside it,
// measured in the same run, the classic Python-report pipeline's OpenCV calls
// (gray, 5x5 blur, Canny, region mask, probabilistic Hough on the whole frame).
// Frames: solidWhiteRight.mp4 from ../shared/media (VGUIDE_SHARED_MEDIA), else
// generated roads.
//
//   build/tests/bench/bench-lanes-speed [REPEATS]     (default 3 passes over the frames)
#include "road/road.h"
#include "vision/lane_finder.h"

#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace {

using Clock = std::chrono::steady_clock;

struct Timing {
  std::vector<double> ms;
  void add(Clock::time_point t0) { ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count()); }
  double mean() const {
    double sum = 0;
    for (double v : ms) sum += v;
    return ms.empty() ? 0 : sum / ms.size();
  }
  double quantile(double q) const {
    auto v = ms;
    std::sort(v.begin(), v.end());
    return v.empty() ? 0 : v[static_cast<size_t>(q * (v.size() - 1))];
  }
};

void print(const char* name, const Timing& t, double reference) {
  std::printf("  %-34s mean %6.3f ms  median %6.3f  p95 %6.3f  (%5.2fx the lane finder)\n", name, t.mean(),
              t.quantile(0.5), t.quantile(0.95), reference > 0 ? t.mean() / reference : 0);
}

}  // namespace

int main(int argc, char** argv) {
  const int repeats = argc > 1 ? std::max(1, std::atoi(argv[1])) : 3;
  cv::setNumThreads(1);

  std::vector<cv::Mat> frames;
  std::string source;
  const char* root = std::getenv("VGUIDE_SHARED_MEDIA");
  const std::filesystem::path clip =
      std::filesystem::path(root ? root : "../shared/media") / "lanes/udacity-lanelines-p1/solidWhiteRight.mp4";
  cv::VideoCapture capture;
  if (std::filesystem::exists(clip) && capture.open(clip.string())) {
    cv::Mat frame;
    while (capture.read(frame)) frames.push_back(frame.clone());
    source = clip.string();
  }
  std::optional<vg::LaneFinder> finder;
  if (frames.empty()) {
    for (const auto& scene : vgroad::road_set(60, 5)) frames.push_back(vgroad::render_road(scene, 5, 30));
    source = "60 generated roads";
    const auto& scene = vgroad::RoadScene();
    finder.emplace(vg::warp_from_camera(scene.size, scene.camera, 5, 30, scene.lane_width_m));
  } else {
    finder.emplace(vg::warp_from_quad(frames[0].size(), vg::kDefaultLaneQuad, vg::kDefaultWarpLengthM, vg::kLaneWidthM));
  }
  const cv::Size size = frames[0].size();
  std::printf("lanes speed: %zu frames of %dx%d from %s, %d passes, one thread\n", frames.size(), size.width,
              size.height, source.c_str(), repeats);

  const vg::BirdsEyeWarp& warp = finder->warp();
  Timing whole, warping, masking, report;
  cv::Mat birds_eye, mask, gray, blurred, edges;
  std::vector<cv::Vec4i> segments;
  int found = 0;
  for (int pass = 0; pass < repeats; ++pass) {
    finder->reset();
    for (const cv::Mat& frame : frames) {
      auto t0 = Clock::now();
      found += finder->find(frame).has_value();
      whole.add(t0);

      t0 = Clock::now();
      cv::warpPerspective(frame, birds_eye, cv::Mat(warp.to_birds_eye), warp.size, cv::INTER_LINEAR);
      warping.add(t0);
      t0 = Clock::now();
      vg::make_lane_mask(birds_eye, finder->options().mask, mask);
      masking.add(t0);

      // The report's pipeline: its OpenCV calls only (no Python around them).
      t0 = Clock::now();
      cv::cvtColor(frame, gray, cv::COLOR_BGR2GRAY);
      cv::GaussianBlur(gray, blurred, {5, 5}, 0);
      cv::Canny(blurred, edges, 50, 150);
      cv::Mat region = cv::Mat::zeros(edges.size(), CV_8U);
      std::vector<cv::Point> quad;
      for (const auto& p : warp.source) quad.emplace_back(cvRound(p.x), cvRound(p.y));
      cv::fillConvexPoly(region, quad, 255);
      edges &= region;
      cv::HoughLinesP(edges, segments, 2, CV_PI / 180, 15, 40, 20);
      report.add(t0);
    }
  }
  const double reference = whole.mean();
  std::printf("  lane found in %d of %zu frames\n", found, frames.size() * repeats);
  print("LaneFinder::find (end to end)", whole, reference);
  print("  warpPerspective, for scale", warping, reference);
  print("  colour mask of the view", masking, reference);
  print("report pipeline (Canny + Hough)", report, reference);
  std::printf("  target: <= 3 ms per frame end to end: %s\n", reference <= 3.0 ? "met" : "NOT met");
  return 0;
}
