// Masks for the frame gate's tests (grid and device): binarize's masks of
// rendered frames (a far pad, a pad larger than the frame, a frame with no
// pad), sizes that are not multiples of the 4 px cells, and drawn shapes
// whose extent is known.
#pragma once

#include "ring_chain.h"

#include <opencv2/imgproc.hpp>

#include <vector>

namespace extenttest {

struct Case {
  const char* name;
  cv::Mat mask;
};

inline std::vector<Case> cases() {
  std::vector<Case> out;
  const cv::Size sizes[3] = {{640, 480}, {643, 481}, {1282, 722}};
  for (int k = 0; k < 6; ++k) {
    vg::media::SceneParams p;
    p.frame = sizes[k % 3];
    p.pattern = k % 3 == 2 ? std::nullopt : std::optional<vg::Pattern>(k % 2 ? vg::Pattern::Cross : vg::Pattern::Triangles);
    p.diameter_px = k < 3 ? 60.f : 1.3f * float(p.frame.height);
    p.center = {0.45f * float(p.frame.width), 0.55f * float(p.frame.height)};
    p.noise_sigma = 3.f;
    p.distractors = 6;
    p.background = vg::media::Background(k % 4);
    p.seed = uint32_t(k + 1);
    out.push_back({"rendered", ringtest::binarized(p).mask});
  }
  cv::Mat drawn = cv::Mat::zeros(203, 301, CV_8U);
  cv::line(drawn, {10, 10}, {150, 90}, cv::Scalar(255), 2);  // 8-connected across cells
  cv::circle(drawn, {250, 150}, 30, cv::Scalar(255), 3);
  cv::rectangle(drawn, {296, 0}, {300, 202}, cv::Scalar(255), cv::FILLED);  // along the edge, cut there
  out.push_back({"drawn", drawn});
  out.push_back({"empty", cv::Mat::zeros(97, 131, CV_8U)});
  return out;
}

}  // namespace extenttest
