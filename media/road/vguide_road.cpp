// vguide-road: writes generated road scenes with their lane truth.
//
//   vguide-road stills --out DIR [--count 50] [--seed 7]
//   vguide-road clip --out DIR [--frames 100] [--seed 7] [--radius 300] [--offset 0.3]
//
// Each frame is DIR/00000.png, ...; DIR/truth.jsonl has one line a frame: the
// scene, the lane lines' bird's-eye fits (metres, the warp from 5 to 30 m of
// the default camera), radius, offset, colours, types and the TuSimple rows.
// A clip plays with: vguide run configs/lanes-file.yaml --var input='DIR/%05d.png'
// (set the lane finder's camera-height=1.3 camera-pitch=2 focal-length=900).
#include "road.h"

#include <opencv2/imgcodecs.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

namespace {

constexpr double kNearM = 5, kFarM = 30;

void write_truth(std::ofstream& out, int frame, const vgroad::RoadScene& s, const vgroad::RoadTruth& t) {
  auto fit = [](const vg::Polynomial2& p) {
    char text[96];
    std::snprintf(text, sizeof text, "[%.8f, %.8f, %.6f]", p.a, p.b, p.c);
    return std::string(text);
  };
  auto xs = [](const std::vector<float>& v) {
    std::string text = "[";
    for (size_t i = 0; i < v.size(); ++i) {
      char n[32];
      if (std::isnan(v[i])) std::snprintf(n, sizeof n, "null");
      else std::snprintf(n, sizeof n, "%.1f", v[i]);
      text += (i ? ", " : "") + std::string(n);
    }
    return text + "]";
  };
  char head[512];
  std::snprintf(head, sizeof head,
                "{\"frame\": %d, \"radius_m\": %.1f, \"offset_m\": %.4f, \"wear\": %.2f, \"tree_shadows\": %s, "
                "\"car_ahead\": %s, \"pavement_change\": %s, ",
                frame, t.radius_m, t.offset_m, s.wear, s.tree_shadows ? "true" : "false",
                s.car_ahead ? "true" : "false", s.pavement_change ? "true" : "false");
  out << head << "\"left\": {\"color\": \"" << vg::lane_color_name(t.left_color) << "\", \"type\": \""
      << vg::lane_type_name(t.left_type) << "\", \"fit\": " << fit(t.left_m) << ", \"x\": " << xs(t.left_x)
      << "}, \"right\": {\"color\": \"" << vg::lane_color_name(t.right_color) << "\", \"type\": \""
      << vg::lane_type_name(t.right_type) << "\", \"fit\": " << fit(t.right_m) << ", \"x\": " << xs(t.right_x)
      << "}, \"rows\": " << xs(t.rows) << "}\n";
}

int usage(const char* message) {
  std::fprintf(stderr,
               "vguide-road: %s\nusage:\n  vguide-road stills --out DIR [--count 50] [--seed 7]\n"
               "  vguide-road clip --out DIR [--frames 100] [--seed 7] [--radius R] [--offset M]\n",
               message);
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) return usage("stills or clip?");
  const std::string mode = argv[1];
  std::string out;
  int count = 50, frames = 100;
  uint32_t seed = 7;
  double radius = 300, offset = 0.3;
  for (int i = 2; i + 1 < argc; i += 2) {
    const std::string option = argv[i], value = argv[i + 1];
    if (option == "--out") out = value;
    else if (option == "--count") count = std::atoi(value.c_str());
    else if (option == "--frames") frames = std::atoi(value.c_str());
    else if (option == "--seed") seed = static_cast<uint32_t>(std::atoi(value.c_str()));
    else if (option == "--radius") radius = std::atof(value.c_str());
    else if (option == "--offset") offset = std::atof(value.c_str());
    else return usage(("unknown option " + option).c_str());
  }
  if (out.empty()) return usage("where to? (--out DIR)");
  if (mode != "stills" && mode != "clip") return usage(("unknown command " + mode).c_str());
  std::filesystem::create_directories(out);
  std::ofstream truth_file(out + "/truth.jsonl");

  std::vector<vgroad::RoadScene> scenes;
  if (mode == "stills") {
    scenes = vgroad::road_set(count, seed);
  } else {
    vgroad::RoadScene start = vgroad::road_set(1, seed).front();
    start.radius_m = radius;
    start.offset_m = offset;
    for (int f = 0; f < frames; ++f) {
      vgroad::RoadScene scene = start;
      scene.travelled_m += f * 1.0;  // 90 km/h at 25 frames a second
      scenes.push_back(scene);
    }
  }
  for (size_t i = 0; i < scenes.size(); ++i) {
    vgroad::RoadTruth truth;
    const cv::Mat image = vgroad::render_road(scenes[i], kNearM, kFarM, &truth);
    char name[32];
    std::snprintf(name, sizeof name, "/%05zu.png", i);
    if (!cv::imwrite(out + name, image)) {
      std::fprintf(stderr, "vguide-road: cannot write %s%s\n", out.c_str(), name);
      return 1;
    }
    write_truth(truth_file, static_cast<int>(i), scenes[i], truth);
  }
  std::fprintf(stderr, "vguide-road: %zu frames and truth.jsonl in %s\n", scenes.size(), out.c_str());
  return 0;
}
