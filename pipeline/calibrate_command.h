// `vguide calibrate`: camera calibration from chessboard photos to an OpenCV
// FileStorage file that vgundistort reads.
#pragma once

#include <string>
#include <vector>

namespace vguide {

// The words after "calibrate"; returns the exit status (0, 1 failed, 2 usage).
int command_calibrate(const std::vector<std::string>& words);

extern const char* const kCalibrateUsage;

}  // namespace vguide
