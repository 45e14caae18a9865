// Pose benchmark on a rendered approach from ~30 m to touchdown
// (media::make_approach_sequence, truth from tests/bench/pose_truth.h):
// position error in % of the distance and yaw error by distance and tilt;
// jitter on a still target with and without the tracker; and the cost of a
// detector run on the tracker's search region against the full frame.
//   ninja -C build tests/bench/bench-pose-approach && build/tests/bench/bench-pose-approach [--frames N]
#include "pose_truth.h"
#include "scene/scene.h"
#include "vision/landing_detector.h"
#include "vision/pose_estimator.h"
#include "vision/target_tracker.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <map>
#include <string>
#include <vector>

namespace {

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

double median(std::vector<double> v) {
  if (v.empty()) return NAN;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

double stddev_of(const std::vector<double>& v) {
  // Jitter on a still target: the standard deviation of the values about their mean.
  if (v.size() < 2) return NAN;
  double m = 0, s = 0;
  for (double x : v) m += x;
  m /= double(v.size());
  for (double x : v) s += (x - m) * (x - m);
  return std::sqrt(s / double(v.size() - 1));
}

cv::Mat gray_of(const vg::media::SceneParams& p) {
  cv::Mat gray;
  cv::cvtColor(vg::media::render_scene(p).image, gray, cv::COLOR_BGR2GRAY);
  return gray;
}

struct Estimate {
  std::optional<vg::Detection> detection;
  std::optional<vg::TargetPose> pose;
  std::optional<vg::Ellipse> ring;  // frame pixels
};

// The detector and the pose on `gray` (a crop at `offset` of the frame). A
// tracked frame passes last frame's ring moved to the predicted centre (in
// the crop's pixels) and last frame's pose: the ring is refitted there and
// the pose checked against the prior, a full search when that fails.
Estimate estimate(const vg::LandingDetector& det, const vg::PoseEstimator& est, const cv::Mat& gray,
                  cv::Point2f offset = {0, 0}, const vg::Ellipse* predicted = nullptr,
                  const vg::TargetPose* prior = nullptr) {
  vg::LandingResult r;
  if (!predicted || !det.run_tracked(gray, *predicted, r)) det.run(gray, r);
  Estimate e;
  if (r.detections.empty()) return e;
  vg::Detection d = *std::max_element(r.detections.begin(), r.detections.end(),
                                      [](const auto& a, const auto& b) { return a.score < b.score; });
  vg::Ellipse ring;
  const bool has_ring = d.region >= 0;
  if (has_ring) ring = r.ellipses[size_t(d.region)], ring.center += offset;
  std::vector<cv::Point2f> pts;
  for (const auto& x : r.joined.intersections)
    if (x.region == d.region) pts.push_back(x.point + offset);
  d.center += offset;
  e.detection = d;
  e.pose = est.estimate(d, has_ring ? &ring : nullptr, pts, prior);
  e.ring = has_ring ? std::optional<vg::Ellipse>(ring) : std::nullopt;
  return e;
}

}  // namespace

int main(int argc, char** argv) {
  int frames = 240;
  for (int i = 1; i + 1 < argc; ++i)
    if (!std::strcmp(argv[i], "--frames")) frames = std::atoi(argv[i + 1]);
  const cv::Size size(640, 480);
  // 40 px at the start = 30 m with focal 640: D = 30 * 40 / 640.
  const double diameter = 30.0 * 40.0 / size.width;
  const vg::LandingDetector detector;
  const vg::PoseEstimator estimator(vgtruth::scene_camera(size), {diameter});

  std::printf("pose on the rendered approach (%d frames, %dx%d, D = %.3f m, 30 m to %.1f m)\n", frames,
              size.width, size.height, diameter, size.width * diameter / (1.25 * size.width));
  for (auto pattern : {vg::Pattern::Triangles, vg::Pattern::Cross}) {
    const auto seq = vg::media::make_approach_sequence(pattern, frames, size);
    std::map<std::string, std::vector<double>> pos, yaw;
    std::map<std::string, int> found, total;
    std::vector<double> pos_all, yaw_all;
    vg::TargetTracker tracker({}, size);
    std::vector<double> tracked_err;
    for (size_t i = 0; i < seq.size(); ++i) {
      const auto& p = seq[i];
      const auto truth = vgtruth::true_pose(p, diameter);
      const double z = truth.distance();
      const std::string band = z > 15 ? "a 15-30 m" : z > 6 ? "b 6-15 m" : z > 3 ? "c 3-6 m" : "d <3 m";
      total[band]++;
      const Estimate e = estimate(detector, estimator, gray_of(p));
      vg::TrackMeasurement m;
      if (e.detection) {
        m.image = e.detection->center;
        m.radius_px = e.detection->radius_px.value_or(0.25f * size.height);
        m.pose = e.pose;
      }
      const auto& ts = tracker.update(double(i) / 30, e.detection ? &m : nullptr);
      if (ts.position) tracked_err.push_back(100 * cv::norm(*ts.position - truth.position) / z);
      if (!e.pose) continue;
      found[band]++;
      const double err = 100 * cv::norm(e.pose->position - truth.position) / z;
      pos[band].push_back(err);
      pos_all.push_back(err);
      if (e.pose->yaw_deg) {
        const double y = vgtruth::angle_diff_deg(*e.pose->yaw_deg, truth.yaw_deg);
        yaw[band].push_back(y);
        yaw_all.push_back(y);
      }
    }
    std::printf("\n%s: band      frames  posed  pos err median %%  p90 %%   yaw median deg\n",
                vg::pattern_name(pattern));
    for (auto& [band, n] : total) {
      auto v = pos[band];
      std::sort(v.begin(), v.end());
      const double p90 = v.empty() ? NAN : v[size_t(0.9 * double(v.size() - 1))];
      std::printf("  %-14s %6d %6d %18.2f %7.2f %14.2f\n", band.c_str() + 2, n, found[band], median(pos[band]),
                  p90, median(yaw[band]));
    }
    std::printf("  all            %6zu %6zu %18.2f %7s %14.2f   tracked: %.2f %%\n", seq.size(), pos_all.size(),
                median(pos_all), "", median(yaw_all), median(tracked_err));
  }

  // Tilt at a fixed 10 m (64 px... D / 10 m * 640).
  std::printf("\nby tilt at 10 m (triangles, 12 rotations each): tilt  pos err median %%  yaw median deg\n");
  for (float tilt : {0.f, 15.f, 30.f, 45.f, 60.f}) {
    std::vector<double> pe, ye;
    for (int k = 0; k < 12; ++k) {
      vg::media::SceneParams p;
      p.frame = size;
      p.pattern = vg::Pattern::Triangles;
      p.diameter_px = float(size.width * diameter / 10.0);
      p.tilt_deg = tilt;
      p.tilt_axis_deg = 37.f * float(k);
      p.rotation_deg = 29.f * float(k);
      p.noise_sigma = 2.5f;
      p.seed = uint32_t(k + 1);
      const auto truth = vgtruth::true_pose(p, diameter);
      const Estimate e = estimate(detector, estimator, gray_of(p));
      if (!e.pose) continue;
      pe.push_back(100 * cv::norm(e.pose->position - truth.position) / truth.distance());
      if (e.pose->yaw_deg) ye.push_back(vgtruth::angle_diff_deg(*e.pose->yaw_deg, truth.yaw_deg));
    }
    std::printf("  %5.0f  %16.2f  %14.2f   (%zu/12 posed)\n", tilt, median(pe), median(ye), pe.size());
  }

  // Jitter and the search region on a still, noisy target at 10 m.
  vg::media::SceneParams still;
  still.frame = size;
  still.pattern = vg::Pattern::Triangles;
  still.diameter_px = float(size.width * diameter / 10.0);
  still.tilt_deg = 10;
  still.center = {350, 220};
  still.noise_sigma = 6;
  still.ground_follows_pad = true;
  vg::TargetTracker tracker({}, size);
  std::vector<double> raw_z, trk_z, raw_x, trk_x, sig_z, sig_x;
  double full_ms = 0, roi_ms = 0;
  int roi_runs = 0, roi_found = 0, tracked_hits = 0;
  std::optional<vg::Ellipse> last_ring;
  std::optional<vg::TargetPose> last_pose;
  for (int i = 0; i < 120; ++i) {
    still.frame_index = uint32_t(i);
    const cv::Mat gray = gray_of(still);
    const cv::Rect roi = tracker.state().active ? tracker.state().roi : cv::Rect();
    auto t0 = Clock::now();
    const Estimate e = estimate(detector, estimator, gray);
    full_ms += ms_since(t0);
    if (roi.area() > 0) {
      // Last frame's ring, moved to the tracker's prediction, in the crop's pixels.
      std::optional<vg::Ellipse> predicted;
      if (last_ring) {
        predicted = *last_ring;
        const cv::Point2f shift(float(tracker.state().image.x - last_ring->center.x),
                                float(tracker.state().image.y - last_ring->center.y));
        predicted->center += shift - cv::Point2f(float(roi.x), float(roi.y));
      }
      const cv::Mat crop = gray(roi).clone();
      t0 = Clock::now();
      const Estimate c = estimate(detector, estimator, crop, cv::Point2f(float(roi.x), float(roi.y)),
                                  predicted ? &*predicted : nullptr, last_pose ? &*last_pose : nullptr);
      roi_ms += ms_since(t0);
      tracked_hits += c.pose && e.pose && cv::norm(c.pose->position - e.pose->position) < 0.01 * e.pose->distance();
      ++roi_runs;
      roi_found += c.pose.has_value();
    }
    last_ring = e.ring;
    last_pose = e.pose;
    vg::TrackMeasurement m;
    if (e.detection) m.image = e.detection->center, m.radius_px = e.detection->radius_px.value_or(30), m.pose = e.pose;
    const auto& ts = tracker.update(i / 30.0, e.pose ? &m : nullptr);
    if (i < 30 || !e.pose || !ts.position) continue;  // the filter settles
    raw_z.push_back(e.pose->position[2]), trk_z.push_back((*ts.position)[2]);
    sig_z.push_back(e.pose->sigma[2]), sig_x.push_back(e.pose->sigma[0]);
    raw_x.push_back(e.pose->position[0]), trk_x.push_back((*ts.position)[0]);
  }
  std::printf("\nstill target at 10 m, noise 6 grey levels, %zu frames after 30 to settle:\n", raw_z.size());
  std::printf("  jitter z: raw %.5f m, tracked %.5f m (%.2fx); x: raw %.5f m, tracked %.5f m (%.2fx)\n",
              stddev_of(raw_z), stddev_of(trk_z), stddev_of(raw_z) / stddev_of(trk_z),
              stddev_of(raw_x), stddev_of(trk_x), stddev_of(raw_x) / stddev_of(trk_x));
  std::printf("  the estimator's sigma, median: z %.4f m, x %.4f m; the raw poses' standard deviation: z %.4f m, x %.4f m\n",
              median(sig_z), median(sig_x), stddev_of(raw_z), stddev_of(raw_x));
  std::printf("  detector + pose: full frame %.2f ms, tracked frame (the region, the ring refitted, the pose checked "
              "against the last) %.2f ms (%.2fx of full; %d/%d posed, %d within 1%% of the full search's)\n",
              full_ms / 120, roi_runs ? roi_ms / roi_runs : NAN,
              roi_runs ? (roi_ms / roi_runs) / (full_ms / 120) : NAN, roi_found, roi_runs, tracked_hits);
  return 0;
}
