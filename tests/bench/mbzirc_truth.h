// The MBZIRC pad photos' annotations (../shared/media/landing/mbzirc-castacks),
// read the same way by the test and the benchmark.
#pragma once

#include <opencv2/core.hpp>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace vg::bench {

struct MbzircEntry {
  std::string file;
  bool has_target = false;
  cv::Point2f center;
  float width = 0, height = 0;
};

// ground_truth.txt: a header line, then Filename HasTarget X Y W H Angle,
// tab-separated; entries with -1 were not annotated and are left out.
inline std::vector<MbzircEntry> read_mbzirc_truth(const std::filesystem::path& folder) {
  std::vector<MbzircEntry> out;
  std::ifstream in(folder / "ground_truth.txt");
  std::string line;
  std::getline(in, line);
  while (std::getline(in, line)) {
    std::istringstream fields(line);
    MbzircEntry e;
    int has = 0;
    float angle = 0;
    if (!(fields >> e.file >> has >> e.center.x >> e.center.y >> e.width >> e.height >> angle)) continue;
    if (has < 0 || e.center.x == -1 || e.center.y == -1 || e.width == -1 || e.height == -1) continue;
    e.has_target = has == 1;
    out.push_back(e);
  }
  return out;
}

}  // namespace vg::bench
