#include "calibrate_command.h"

#include "vision/calibration.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>

namespace vguide {

const char* const kCalibrateUsage =
    "  vguide calibrate --out CAMERA.yaml [--board 9x6] [--square SIZE] [--min-views N] PHOTO|DIR ...\n"
    "      calibrate a camera from chessboard photos (inner corners per row x column);\n"
    "      photos without the whole board are skipped with a warning; writes OpenCV\n"
    "      FileStorage YAML for vgundistort calibration=CAMERA.yaml\n";

namespace {

constexpr int kOk = 0, kFailed = 1, kUsage = 2;

int usage_error(const std::string& message) {
  std::fprintf(stderr, "vguide calibrate: %s\nusage:\n%s", message.c_str(), kCalibrateUsage);
  return kUsage;
}

}  // namespace

int command_calibrate(const std::vector<std::string>& words) {
  namespace fs = std::filesystem;
  vg::CalibrationOptions options;
  std::string out;
  std::vector<std::string> photos;
  for (size_t i = 0; i < words.size(); ++i) {
    const std::string& word = words[i];
    auto value = [&]() -> const std::string* { return i + 1 < words.size() ? &words[++i] : nullptr; };
    if (word == "--out" || word == "--board" || word == "--square" || word == "--min-views") {
      const std::string* v = value();
      if (!v) return usage_error(word + " needs a value");
      if (word == "--out") {
        out = *v;
      } else if (word == "--board") {
        int columns = 0, rows = 0;
        char extra = 0;
        if (std::sscanf(v->c_str(), "%dx%d%c", &columns, &rows, &extra) != 2 || columns < 2 || rows < 2)
          return usage_error("--board expects COLUMNSxROWS of inner corners, like 9x6, not '" + *v + "'");
        options.board_inner_corners = {columns, rows};
      } else if (word == "--square") {
        options.square_size = std::strtof(v->c_str(), nullptr);
        if (options.square_size <= 0) return usage_error("--square expects a positive size");
      } else {
        options.min_views = std::atoi(v->c_str());
        if (options.min_views < 1) return usage_error("--min-views expects a positive count");
      }
    } else if (word.rfind("--", 0) == 0) {
      return usage_error("unknown option " + word);
    } else if (fs::is_directory(word)) {
      std::vector<std::string> found;
      for (const auto& entry : fs::directory_iterator(word)) {
        std::string extension = entry.path().extension().string();
        std::transform(extension.begin(), extension.end(), extension.begin(), ::tolower);
        if (extension == ".jpg" || extension == ".jpeg" || extension == ".png") found.push_back(entry.path().string());
      }
      std::sort(found.begin(), found.end());
      photos.insert(photos.end(), found.begin(), found.end());
    } else {
      photos.push_back(word);
    }
  }
  if (out.empty()) return usage_error("where to? (--out CAMERA.yaml)");
  if (photos.empty()) return usage_error("which photos? (files or folders of .jpg/.png)");

  const vg::CalibrationReport report = vg::calibrate_camera(photos, options);
  for (const auto& warning : report.warnings) std::fprintf(stderr, "vguide calibrate: warning: %s\n", warning.c_str());
  if (!report.ok()) {
    std::fprintf(stderr, "vguide calibrate: %s\n", report.error.c_str());
    return kFailed;
  }
  std::string error;
  if (!vg::write_calibration(out, report.calibration, &error)) {
    std::fprintf(stderr, "vguide calibrate: %s\n", error.c_str());
    return kFailed;
  }
  const cv::Mat& k = report.calibration.camera_matrix;
  std::fprintf(stderr,
               "vguide calibrate: %zu of %zu photos used, reprojection error %.3f px, fx %.1f fy %.1f "
               "cx %.1f cy %.1f; wrote %s\n",
               report.used.size(), photos.size(), report.calibration.rms_error_px, k.at<double>(0, 0),
               k.at<double>(1, 1), k.at<double>(0, 2), k.at<double>(1, 2), out.c_str());
  return kOk;
}

}  // namespace vguide
