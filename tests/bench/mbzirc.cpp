// MBZIRC benchmark: vguide's chain (cross pattern) and the thesis baseline on
// the real aerial photos of ../shared/media/landing/mbzirc-castacks.
//
//   ninja -C build tests/bench/bench-mbzirc && build/tests/bench/bench-mbzirc [DATASET_DIR]
//
// DATASET_DIR defaults to $VGUIDE_SHARED_MEDIA/landing/mbzirc-castacks, then
// ../shared/media/landing/mbzirc-castacks. A pad counts as found when a
// detection's centre lies within 0.1 x min(width, height) of the annotated
// ellipse's centre (the dataset authors' rule); every detection on a frame
// without the pad is a false detection, and so is every other detection on a
// frame with it. Annotations of -1 are skipped. Only cross detections count,
// for the baseline too: the pad is a cross.
#include "thesis_baseline.h"
#include "vision/landing_detector.h"
#include "mbzirc_truth.h"
#include "ring_grid.h"

#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace {

using Entry = vg::bench::MbzircEntry;
using vg::bench::read_mbzirc_truth;

struct Tally {
  int annotated = 0, found = 0, empty_frames = 0, false_on_empty = 0, false_on_pad = 0;
  std::string missed;  // the frames whose pad was not found, or that had a false detection
  void add(const Tally& o) {
    annotated += o.annotated, found += o.found, empty_frames += o.empty_frames;
    false_on_empty += o.false_on_empty, false_on_pad += o.false_on_pad;
  }
};

void score(Tally& t, const Entry& e, const std::vector<vg::Detection>& detections) {
  int crosses = 0;
  bool hit = false;
  for (const vg::Detection& d : detections) {
    if (d.pattern != vg::Pattern::Cross) continue;
    ++crosses;
    if (e.has_target && !hit && cv::norm(d.center - e.center) <= 0.1 * std::min(e.width, e.height)) hit = true;
  }
  if ((e.has_target && !hit) || crosses > int(hit)) t.missed += " " + e.file;
  if (e.has_target) {
    ++t.annotated;
    t.found += hit;
    t.false_on_pad += crosses - int(hit);
  } else {
    ++t.empty_frames;
    t.false_on_empty += crosses;
  }
}

void print(const char* who, const std::string& folder, const Tally& t) {
  std::printf("  %-9s %-30s found %2d/%-2d (%5.1f%%)  false: %d on %d pad-less frames, %d more on pad frames\n", who,
              folder.c_str(), t.found, t.annotated, t.annotated ? 100.0 * t.found / t.annotated : 0.0,
              t.false_on_empty, t.empty_frames, t.false_on_pad);
}

}  // namespace

int main(int argc, char** argv) {
  fs::path root;
  bool cuda_rings = false;  // --cuda-rings: vgcudaellipsefinder's mask rings (its kernels on the CPU)
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--cuda-rings")) cuda_rings = true;
    else root = argv[i];
  }
  if (!root.empty()) {
    // as given
  } else if (const char* shared = std::getenv("VGUIDE_SHARED_MEDIA")) {
    root = fs::path(shared) / "landing" / "mbzirc-castacks";
  } else {
    root = "../shared/media/landing/mbzirc-castacks";
  }
  if (!fs::is_directory(root)) {
    std::fprintf(stderr, "bench-mbzirc: %s not found (pass the dataset folder, or set VGUIDE_SHARED_MEDIA)\n",
                 root.c_str());
    return 1;
  }
  std::printf("bench-mbzirc: rerun with\n"
              "  ninja -C build tests/bench/bench-mbzirc && build/tests/bench/bench-mbzirc %s%s\n"
              "[target: >= 90%% found, 0 false detections on pad-less frames]%s\n\n",
              root.c_str(), cuda_rings ? " --cuda-rings" : "",
              cuda_rings ? "\nthe mask's rings as vgcudaellipsefinder finds them (its kernels on the CPU)" : "");

  vg::LandingParams params;
  params.match.triangles = false;
  vg::LandingDetector detector(params);
  if (cuda_rings)
    detector.set_mask_rings(
        [&](const cv::Mat& mask) { return vg::test::grid_rings(mask.isContinuous() ? mask : mask.clone(), params.ellipses); });
  vg::LandingResult result;

  std::vector<fs::path> folders;
  for (const auto& item : fs::directory_iterator(root))
    if (item.is_directory() && fs::exists(item.path() / "ground_truth.txt")) folders.push_back(item.path());
  std::sort(folders.begin(), folders.end());

  Tally ours_total, base_total;
  for (const fs::path& folder : folders) {
    Tally ours, base;
    for (const Entry& e : read_mbzirc_truth(folder)) {
      const cv::Mat gray = cv::imread((folder / e.file).string(), cv::IMREAD_GRAYSCALE);
      if (gray.empty()) {
        std::fprintf(stderr, "bench-mbzirc: cannot read %s\n", (folder / e.file).c_str());
        return 1;
      }
      detector.run(gray, result);
      score(ours, e, result.detections);
      score(base, e, vg::bench::thesis_detect(gray));
    }
    print("vguide", folder.filename().string(), ours);
    if (!ours.missed.empty()) std::printf("            wrong:%s\n", ours.missed.c_str());
    print("baseline", folder.filename().string(), base);
    ours_total.add(ours);
    base_total.add(base);
  }
  std::printf("\n");
  print("vguide", "total", ours_total);
  print("baseline", "total", base_total);
  return 0;
}
