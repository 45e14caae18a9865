// Scores found lanes against road truth, TuSimple style: a line's points are
// right when within 20 px of the truth at the truth's rows; a line with under
// 85% of its points right is a false lane (found) and a missed one (truth).
#pragma once

#include "road.h"

#include <optional>
#include <string>
#include <vector>

namespace vgroad {

struct LaneScore {
  int frames = 0;
  int truth_points = 0, correct_points = 0;
  int truth_lines = 0, missed_lines = 0;
  int found_lines = 0, false_lines = 0;
  int classified = 0, colour_right = 0, type_right = 0;
  std::vector<double> offset_errors_m;        // frames with both lines
  std::vector<double> radius_errors;          // relative, where the true radius is under 1 km

  void add(const RoadTruth& truth, const std::optional<vg::Lanes>& lanes);
  double accuracy() const { return truth_points ? double(correct_points) / truth_points : 0; }
  std::string summary() const;  // the figures, one per line
};

double median(std::vector<double> values);

}  // namespace vgroad
