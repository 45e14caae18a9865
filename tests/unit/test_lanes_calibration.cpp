// Camera calibration from the Udacity chessboard photos (9x6 inner corners,
// ../shared/media/lanes/udacity-camera-cal; skipped when absent), and the
// FileStorage file a calibration is kept in.
#include "vision/calibration.h"

#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <unistd.h>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace {

fs::path camera_cal_folder() {
  const char* root = std::getenv("VGUIDE_SHARED_MEDIA");
  return fs::path(root ? root : "../shared/media") / "lanes" / "udacity-camera-cal";
}

std::vector<std::string> chessboard_photos() {
  std::vector<std::string> paths;
  const fs::path folder = camera_cal_folder();
  if (!fs::is_directory(folder)) return paths;
  for (const auto& entry : fs::directory_iterator(folder)) {
    if (entry.path().extension() == ".jpg") paths.push_back(entry.path().string());
  }
  std::sort(paths.begin(), paths.end());
  return paths;
}

fs::path temp_file(const std::string& name) {
  return fs::temp_directory_path() / ("vguide-" + std::to_string(::getpid()) + "-" + name);
}

}  // namespace

TEST(Calibration, CalibratesTheUdacityCameraAndSkipsPartialBoardsByName) {
  const auto photos = chessboard_photos();
  if (photos.empty()) GTEST_SKIP() << "no " << camera_cal_folder() << ": shared media absent";

  const vg::CalibrationReport report = vg::calibrate_camera(photos, {});
  ASSERT_TRUE(report.ok()) << report.error;
  // Some photos show only part of the board: those are skipped, each named.
  EXPECT_GE(report.used.size(), 15u);
  EXPECT_EQ(report.used.size() + report.skipped.size(), photos.size());
  ASSERT_EQ(report.warnings.size(), report.skipped.size());
  for (size_t i = 0; i < report.skipped.size(); ++i) {
    EXPECT_NE(report.warnings[i].find(report.skipped[i]), std::string::npos) << report.warnings[i];
  }
  const auto& k = report.calibration.camera_matrix;
  EXPECT_EQ(report.calibration.image_size, cv::Size(1280, 720));
  EXPECT_LT(report.calibration.rms_error_px, 1.5);
  // A ~1160 px focal length and the principal point near the centre: the
  // figures this camera is known for.
  EXPECT_NEAR(k.at<double>(0, 0), 1157, 60);
  EXPECT_NEAR(k.at<double>(1, 1), 1152, 60);
  EXPECT_NEAR(k.at<double>(0, 2), 667, 40);
  EXPECT_NEAR(k.at<double>(1, 2), 386, 40);
  // Strong barrel distortion (k1 < 0).
  EXPECT_LT(report.calibration.distortion_coefficients.at<double>(0), -0.1);
}

TEST(Calibration, FewerBoardsThanNeededIsAClearError) {
  const auto photos = chessboard_photos();
  if (photos.empty()) GTEST_SKIP() << "no " << camera_cal_folder() << ": shared media absent";
  vg::CalibrationOptions options;
  options.min_views = 3;
  const vg::CalibrationReport report =
      vg::calibrate_camera({photos.front(), "/nonexistent/photo.jpg"}, options);
  EXPECT_FALSE(report.ok());
  EXPECT_NE(report.error.find("at least 3"), std::string::npos) << report.error;
  ASSERT_FALSE(report.warnings.empty());
  EXPECT_NE(report.warnings.back().find("/nonexistent/photo.jpg"), std::string::npos);
}

TEST(Calibration, FileRoundTripKeepsMatrixDistortionAndSize) {
  vg::CameraCalibration calibration;
  calibration.camera_matrix = (cv::Mat_<double>(3, 3) << 1000, 0, 640, 0, 1001, 360, 0, 0, 1);
  calibration.distortion_coefficients = (cv::Mat_<double>(1, 5) << -0.24, -0.05, 0.001, 0, 0.02);
  calibration.image_size = {1280, 720};
  const fs::path path = temp_file("calibration.yaml");
  std::string error;
  ASSERT_TRUE(vg::write_calibration(path.string(), calibration, &error)) << error;

  vg::CameraCalibration read;
  ASSERT_TRUE(vg::read_calibration(path.string(), read, &error)) << error;
  EXPECT_EQ(read.image_size, calibration.image_size);
  EXPECT_LT(cv::norm(read.camera_matrix, calibration.camera_matrix), 1e-9);
  EXPECT_LT(cv::norm(read.distortion_coefficients, calibration.distortion_coefficients), 1e-9);

  // Plain OpenCV reads the same file under the same names.
  cv::FileStorage file(path.string(), cv::FileStorage::READ);
  cv::Mat k;
  file["camera_matrix"] >> k;
  EXPECT_EQ(k.at<double>(0, 0), 1000);
  EXPECT_EQ(static_cast<int>(file["image_width"]), 1280);
  fs::remove(path);

  // Frames at half the size: the intrinsics halve.
  const cv::Mat half = vg::camera_matrix_for_size(calibration, {640, 360});
  EXPECT_DOUBLE_EQ(half.at<double>(0, 0), 500);
  EXPECT_DOUBLE_EQ(half.at<double>(1, 2), 180);
}

TEST(Calibration, ReadingAFileWithoutCameraMatrixNamesWhatIsMissing) {
  const fs::path path = temp_file("not-calibration.yaml");
  {
    std::ofstream out(path);
    out << "%YAML:1.0\n---\nimage_width: 640\n";
  }
  vg::CameraCalibration read;
  std::string error;
  EXPECT_FALSE(vg::read_calibration(path.string(), read, &error));
  EXPECT_NE(error.find("camera_matrix"), std::string::npos) << error;
  fs::remove(path);
}
