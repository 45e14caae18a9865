// Camera calibration from chessboard photos, and the result in OpenCV's
// FileStorage format. Plain C++ and OpenCV: no GStreamer.
#pragma once

#include <opencv2/core.hpp>

#include <string>
#include <vector>

namespace vg {

// What a calibration file holds (OpenCV FileStorage YAML):
//   camera_matrix: 3x3 CV_64F, distortion_coefficients: 1xN CV_64F,
//   image_width, image_height: the size the photos had.
struct CameraCalibration {
  cv::Mat camera_matrix;
  cv::Mat distortion_coefficients;
  cv::Size image_size;
  double rms_error_px = 0.0;  // reprojection error of the fit (0 when read from a file)

  bool valid() const { return !camera_matrix.empty() && image_size.area() > 0; }
};

struct CalibrationOptions {
  cv::Size board_inner_corners{9, 6};  // inner corners per row, per column
  float square_size = 1.f;             // any unit; only the intrinsics are kept
  int min_views = 3;                   // fewer photos with a board found: an error
};

struct CalibrationReport {
  CameraCalibration calibration;
  std::vector<std::string> used;     // photos the board was found in
  std::vector<std::string> skipped;  // photos without a (whole) board, or unreadable
  std::vector<std::string> warnings;  // one line per skipped photo, naming it
  std::string error;                 // empty on success
  bool ok() const { return error.empty(); }
};

// Finds the board in each photo (skipping, with a warning naming it, each one
// where it is not found whole), then calibrates. All photos must have one size.
CalibrationReport calibrate_camera(const std::vector<std::string>& image_paths,
                                   const CalibrationOptions& options = {});

// Writes or reads the FileStorage YAML above. Both return false and set
// `error` (naming the file and what is missing) on failure.
bool write_calibration(const std::string& path, const CameraCalibration& calibration,
                       std::string* error = nullptr);
bool read_calibration(const std::string& path, CameraCalibration& calibration,
                      std::string* error = nullptr);

// The camera matrix for frames of another size than the photos had
// (intrinsics scale with the frame; distortion coefficients do not change).
cv::Mat camera_matrix_for_size(const CameraCalibration& calibration, cv::Size frame_size);

}  // namespace vg
