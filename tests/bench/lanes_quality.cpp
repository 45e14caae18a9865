// Lane quality on generated roads (media/road): TuSimple-style accuracy,
// false and missed lanes, offset and radius errors, colour and type, beside
// the targets. Stills (a fresh finder each) and clips (one finder
// over consecutive frames, the car driving on).
//
//   build/tests/bench/bench-lanes-quality [STILLS [CLIPS [SEED]]]   (defaults 200, 10 x 20 frames, 7)
//   VGUIDE_LANES_SAVE=dir/ also writes each still that scored below 85%.
#include "road/lane_score.h"
#include "road/road.h"
#include "vision/lane_finder.h"

#include <opencv2/imgcodecs.hpp>

#include <cstdio>
#include <cstdlib>
#include <string>

namespace {

constexpr double kNearM = 5, kFarM = 30;

vg::LaneFinder finder_for(const vgroad::RoadScene& scene) {
  return vg::LaneFinder(vg::warp_from_camera(scene.size, scene.camera, kNearM, kFarM, scene.lane_width_m));
}

}  // namespace

int main(int argc, char** argv) {
  const int stills = argc > 1 ? std::atoi(argv[1]) : 200;
  const int clips = argc > 2 ? std::atoi(argv[2]) : 10;
  const uint32_t seed = argc > 3 ? static_cast<uint32_t>(std::atoi(argv[3])) : 7;
  constexpr int kClipFrames = 20;
  const char* save = std::getenv("VGUIDE_LANES_SAVE");

  vgroad::LaneScore still_score;
  const auto scenes = vgroad::road_set(stills, seed);
  for (size_t i = 0; i < scenes.size(); ++i) {
    vgroad::RoadTruth truth;
    const cv::Mat image = vgroad::render_road(scenes[i], kNearM, kFarM, &truth);
    auto finder = finder_for(scenes[i]);
    const int before = still_score.correct_points, total = still_score.truth_points;
    const auto lanes = finder.find(image);
    still_score.add(truth, lanes);
    const double accuracy = double(still_score.correct_points - before) / std::max(1, still_score.truth_points - total);
    if (save && accuracy < 0.85) {
      const auto& s = scenes[i];
      cv::imwrite(std::string(save) + "/still" + std::to_string(i) + ".png", image);
      std::printf("still %zu: accuracy %.2f; radius %.0f offset %.2f wear %.2f shadows %d car %d pavement %d; "
                  "found %s%s\n", i, accuracy, s.radius_m, s.offset_m, s.wear, s.tree_shadows, s.car_ahead,
                  s.pavement_change, lanes && lanes->left ? "left " : "", lanes && lanes->right ? "right" : "");
    }
  }
  std::printf("== stills (%d generated roads, a fresh finder each)\n%s\n", stills, still_score.summary().c_str());

  vgroad::LaneScore clip_score;
  const auto clip_scenes = vgroad::road_set(clips, seed + 4);
  for (const auto& start : clip_scenes) {
    auto finder = finder_for(start);
    for (int f = 0; f < kClipFrames; ++f) {
      vgroad::RoadScene scene = start;
      scene.travelled_m += f * 25.0 / 25;  // 90 km/h at 25 frames a second
      scene.seed = start.seed;
      vgroad::RoadTruth truth;
      const cv::Mat image = vgroad::render_road(scene, kNearM, kFarM, &truth);
      clip_score.add(truth, finder.find(image));
    }
  }
  if (clips > 0)
    std::printf("== clips (%d clips of %d frames, one finder each)\n%s", clips, kClipFrames,
                clip_score.summary().c_str());
  return 0;
}
