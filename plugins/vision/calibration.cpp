#include "calibration.h"

#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace vg {

namespace {

std::vector<cv::Point3f> board_points(const CalibrationOptions& options) {
  std::vector<cv::Point3f> points;
  for (int row = 0; row < options.board_inner_corners.height; ++row) {
    for (int col = 0; col < options.board_inner_corners.width; ++col) {
      points.emplace_back(col * options.square_size, row * options.square_size, 0.f);
    }
  }
  return points;
}

}  // namespace

CalibrationReport calibrate_camera(const std::vector<std::string>& image_paths,
                                   const CalibrationOptions& options) {
  CalibrationReport report;
  if (options.board_inner_corners.width < 2 || options.board_inner_corners.height < 2) {
    report.error = "board size must be at least 2x2 inner corners";
    return report;
  }
  const std::vector<cv::Point3f> board = board_points(options);
  std::vector<std::vector<cv::Point3f>> object_points;
  std::vector<std::vector<cv::Point2f>> image_points;
  cv::Size size;

  for (const std::string& path : image_paths) {
    const cv::Mat gray = cv::imread(path, cv::IMREAD_GRAYSCALE);
    if (gray.empty()) {
      report.skipped.push_back(path);
      report.warnings.push_back(path + ": cannot be read as an image, skipped");
      continue;
    }
    if (size.area() == 0) size = gray.size();
    if (gray.size() != size) {
      report.skipped.push_back(path);
      report.warnings.push_back(path + ": " + std::to_string(gray.cols) + "x" +
                                std::to_string(gray.rows) + " differs from the first photo's " +
                                std::to_string(size.width) + "x" + std::to_string(size.height) +
                                ", skipped");
      continue;
    }
    std::vector<cv::Point2f> corners;
    const bool found = cv::findChessboardCorners(
        gray, options.board_inner_corners, corners,
        cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE | cv::CALIB_CB_FAST_CHECK);
    if (!found) {
      report.skipped.push_back(path);
      report.warnings.push_back(path + ": no whole " +
                                std::to_string(options.board_inner_corners.width) + "x" +
                                std::to_string(options.board_inner_corners.height) +
                                " chessboard found, skipped");
      continue;
    }
    cv::cornerSubPix(gray, corners, {11, 11}, {-1, -1},
                     {cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 30, 0.01});
    image_points.push_back(std::move(corners));
    object_points.push_back(board);
    report.used.push_back(path);
  }

  if (static_cast<int>(image_points.size()) < options.min_views) {
    report.error = "the chessboard was found in " + std::to_string(image_points.size()) + " of " +
                   std::to_string(image_paths.size()) + " photos; calibration needs at least " +
                   std::to_string(options.min_views);
    return report;
  }
  CameraCalibration& result = report.calibration;
  std::vector<cv::Mat> rotations, translations;
  result.rms_error_px = cv::calibrateCamera(object_points, image_points, size, result.camera_matrix,
                                            result.distortion_coefficients, rotations, translations);
  result.image_size = size;
  return report;
}

bool write_calibration(const std::string& path, const CameraCalibration& calibration,
                       std::string* error) {
  if (!calibration.valid()) {
    if (error) *error = path + ": nothing to write (the calibration is empty)";
    return false;
  }
  cv::FileStorage file(path, cv::FileStorage::WRITE | cv::FileStorage::FORMAT_YAML);
  if (!file.isOpened()) {
    if (error) *error = path + ": cannot be opened for writing";
    return false;
  }
  file << "image_width" << calibration.image_size.width;
  file << "image_height" << calibration.image_size.height;
  file << "camera_matrix" << calibration.camera_matrix;
  file << "distortion_coefficients" << calibration.distortion_coefficients;
  if (calibration.rms_error_px > 0) file << "rms_error_px" << calibration.rms_error_px;
  return true;
}

bool read_calibration(const std::string& path, CameraCalibration& calibration,
                      std::string* error) {
  cv::FileStorage file;
  try {
    file.open(path, cv::FileStorage::READ);
  } catch (const cv::Exception& e) {
    if (error) *error = path + ": not an OpenCV FileStorage file (" + e.msg + ")";
    return false;
  }
  if (!file.isOpened()) {
    if (error) *error = path + ": cannot be opened";
    return false;
  }
  CameraCalibration read;
  file["camera_matrix"] >> read.camera_matrix;
  file["distortion_coefficients"] >> read.distortion_coefficients;
  read.image_size.width = static_cast<int>(file["image_width"].real());
  read.image_size.height = static_cast<int>(file["image_height"].real());
  if (!file["rms_error_px"].empty()) read.rms_error_px = file["rms_error_px"].real();
  std::string missing;
  if (read.camera_matrix.rows != 3 || read.camera_matrix.cols != 3) missing += " camera_matrix (3x3)";
  if (read.distortion_coefficients.empty()) missing += " distortion_coefficients";
  if (read.image_size.area() <= 0) missing += " image_width/image_height";
  if (!missing.empty()) {
    if (error) *error = path + ": missing or invalid:" + missing;
    return false;
  }
  read.camera_matrix.convertTo(read.camera_matrix, CV_64F);
  read.distortion_coefficients.convertTo(read.distortion_coefficients, CV_64F);
  calibration = read;
  return true;
}

cv::Mat camera_matrix_for_size(const CameraCalibration& calibration, cv::Size frame_size) {
  cv::Mat matrix = calibration.camera_matrix.clone();
  if (frame_size == calibration.image_size || calibration.image_size.area() == 0) return matrix;
  const double sx = static_cast<double>(frame_size.width) / calibration.image_size.width;
  const double sy = static_cast<double>(frame_size.height) / calibration.image_size.height;
  matrix.row(0) *= sx;
  matrix.row(1) *= sy;
  return matrix;
}

}  // namespace vg
