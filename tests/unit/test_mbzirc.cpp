// The landing detector on real aerial photos: the MBZIRC 2017 pad (a ring with
// a thick X cross) on a moving truck, ../shared/media/landing/mbzirc-castacks.
// No detection at all on frames without the pad, and the pad found (centre
// within 0.1 x min(width, height) of the truth, the dataset authors' rule) on
// at least 90% of the annotated frames (the target; the detector finds
// 32/35 today, pads half out of the frame included). bench-mbzirc prints the
// figures per folder, beside the thesis baseline.
#include "vision/landing_detector.h"
#include "../bench/mbzirc_truth.h"

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <cstdio>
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

fs::path dataset() {
  const char* shared = std::getenv("VGUIDE_SHARED_MEDIA");
  return fs::path(shared ? shared : "../shared/media") / "landing" / "mbzirc-castacks";
}

}  // namespace

TEST(Mbzirc, FindsTheRealPadAndNothingWithoutIt) {
  const fs::path root = dataset();
  if (!fs::is_directory(root)) GTEST_SKIP() << root << " is absent (set VGUIDE_SHARED_MEDIA)";

  vg::LandingParams params;
  params.match.triangles = false;  // the MBZIRC pad is a cross
  const vg::LandingDetector detector(params);
  vg::LandingResult result;

  int annotated = 0, found = 0, empty_frames = 0, false_on_empty = 0;
  std::string missed, false_frames;
  for (const auto& item : fs::directory_iterator(root)) {
    if (!item.is_directory() || !fs::exists(item.path() / "ground_truth.txt")) continue;
    for (const Entry& e : read_mbzirc_truth(item.path())) {
      const fs::path image = item.path() / e.file;
      const cv::Mat gray = cv::imread(image.string(), cv::IMREAD_GRAYSCALE);
      ASSERT_FALSE(gray.empty()) << "cannot read " << image;
      detector.run(gray, result);
      const std::string name = item.path().filename().string() + "/" + e.file;
      if (!e.has_target) {
        ++empty_frames;
        false_on_empty += int(result.detections.size());
        if (!result.detections.empty()) false_frames += " " + name;
        continue;
      }
      ++annotated;
      const bool hit = std::any_of(result.detections.begin(), result.detections.end(), [&](const vg::Detection& d) {
        return cv::norm(d.center - e.center) <= 0.1 * std::min(e.width, e.height);
      });
      found += hit;
      if (!hit) missed += " " + name;
    }
  }
  ASSERT_GT(annotated, 0) << "no annotated frame under " << root;
  constexpr double kTarget = 0.90;
  EXPECT_GE(found, kTarget * annotated) << "found " << found << "/" << annotated << "; missed:" << missed;
  std::printf("MBZIRC: found %d/%d annotated pads (issue target 90%%)\n", found, annotated);
  EXPECT_EQ(false_on_empty, 0) << "on " << empty_frames << " frames without the pad:" << false_frames;
}
