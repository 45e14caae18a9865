// vgundistort and `vguide calibrate` on the Udacity chessboard photos
// (../shared/media/lanes/udacity-camera-cal, 9x6 inner corners; skipped when
// absent): the command writes a camera file, the element reads it and makes
// the board's rows of corners straight.
#include "element_test.h"

#include "vision/calibration.h"

#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cstdlib>
#include <filesystem>
#include <string>
#include <unistd.h>

namespace fs = std::filesystem;

namespace {

fs::path camera_cal_folder() {
  const char* root = std::getenv("VGUIDE_SHARED_MEDIA");
  return fs::path(root ? root : "../shared/media") / "lanes" / "udacity-camera-cal";
}

fs::path temp_file(const std::string& name) {
  return fs::temp_directory_path() / ("vguide-" + std::to_string(getpid()) + "-" + name);
}

// The largest distance of a corner from the straight line through its row.
double worst_row_bend_px(const cv::Mat& bgr) {
  cv::Mat gray;
  cv::cvtColor(bgr, gray, cv::COLOR_BGR2GRAY);
  std::vector<cv::Point2f> corners;
  if (!cv::findChessboardCorners(gray, {9, 6}, corners)) return -1;
  cv::cornerSubPix(gray, corners, {11, 11}, {-1, -1},
                   {cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 30, 0.01});
  double worst = 0;
  for (int row = 0; row < 6; ++row) {
    const std::vector<cv::Point2f> points(corners.begin() + row * 9, corners.begin() + row * 9 + 9);
    cv::Vec4f line;
    cv::fitLine(points, line, cv::DIST_L2, 0, 0.01, 0.01);
    for (const auto& p : points) {
      const double d = std::abs((p.x - line[2]) * line[1] - (p.y - line[3]) * line[0]);
      worst = std::max(worst, d);
    }
  }
  return worst;
}

int run_vguide(const std::string& arguments) {
  const std::string command = std::string(VGUIDE_BINARY) + " " + arguments + " 2>/dev/null";
  const int status = std::system(command.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

}  // namespace

TEST(Undistort, CalibrateCommandThenElementStraightenTheBoard) {
  const fs::path folder = camera_cal_folder();
  if (!fs::is_directory(folder)) GTEST_SKIP() << folder << " is absent (set VGUIDE_SHARED_MEDIA)";
  const fs::path camera = temp_file("camera.yaml");
  ASSERT_EQ(run_vguide("calibrate --board 9x6 --out " + camera.string() + " " + folder.string()), 0);
  vg::CameraCalibration calibration;
  std::string error;
  ASSERT_TRUE(vg::read_calibration(camera.string(), calibration, &error)) << error;

  auto h = vgtest::harness(("vgundistort calibration=" + camera.string()).c_str());
  gst_harness_set_src_caps_str(h.get(), vgtest::caps_for(GST_VIDEO_FORMAT_BGR, 1280, 720).c_str());
  // Photos whose whole board stays in view once undistorted (in some it
  // fills the frame and its corners leave it).
  int compared = 0;
  double bent_before = 0, bent_after = 0;
  for (int n = 1; n <= 20; ++n) {
    const cv::Mat photo = cv::imread((folder / ("calibration" + std::to_string(n) + ".jpg")).string());
    if (photo.size() != cv::Size(1280, 720)) continue;
    const double before = worst_row_bend_px(photo);
    if (before < 0) continue;
    GstBuffer* in = gst_buffer_new_allocate(nullptr, photo.total() * 3, nullptr);
    gst_buffer_fill(in, 0, photo.data, photo.total() * 3);
    vgtest::BufferPtr out(gst_harness_push_and_pull(h.get(), in));
    ASSERT_TRUE(out);
    GstMapInfo map;
    ASSERT_TRUE(gst_buffer_map(out.get(), &map, GST_MAP_READ));
    const cv::Mat undistorted = cv::Mat(720, 1280, CV_8UC3, map.data).clone();
    gst_buffer_unmap(out.get(), &map);
    const double after = worst_row_bend_px(undistorted);
    if (after < 0) continue;
    ++compared;
    bent_before += before;
    bent_after += after;
    // What is left is the paper's own waviness and the corners' noise.
    EXPECT_LT(after, 3.0) << "calibration" << n << ".jpg: rows bent " << before << " px before, " << after
                          << " px after";
  }
  EXPECT_GE(compared, 5);
  EXPECT_LT(bent_after, 0.7 * bent_before) << compared << " photos: rows bent " << bent_before / compared
                                           << " px before, " << bent_after / compared << " px after";
  fs::remove(camera);
}

TEST(Undistort, CalibrateWithTooFewBoardsFailsClearly) {
  const fs::path folder = camera_cal_folder();
  if (!fs::is_directory(folder)) GTEST_SKIP() << folder << " is absent (set VGUIDE_SHARED_MEDIA)";
  const fs::path camera = temp_file("few.yaml");
  EXPECT_EQ(run_vguide("calibrate --out " + camera.string() + " " + (folder / "calibration2.jpg").string()), 1);
  EXPECT_FALSE(fs::exists(camera));
  EXPECT_EQ(run_vguide("calibrate " + folder.string()), 2);  // no --out
}

TEST(Undistort, MissingCalibrationIsAnErrorNamingTheProperty) {
  GstElement* pipeline = gst_parse_launch("videotestsrc num-buffers=1 ! vgundistort ! fakesink", nullptr);
  ASSERT_TRUE(pipeline);
  gst_element_set_state(pipeline, GST_STATE_PLAYING);
  GstBus* bus = gst_element_get_bus(pipeline);
  GstMessage* message = gst_bus_timed_pop_filtered(bus, 10 * GST_SECOND,
                                                   GstMessageType(GST_MESSAGE_EOS | GST_MESSAGE_ERROR));
  ASSERT_TRUE(message);
  ASSERT_EQ(GST_MESSAGE_TYPE(message), GST_MESSAGE_ERROR);
  GError* error = nullptr;
  gst_message_parse_error(message, &error, nullptr);
  EXPECT_NE(std::string(error->message).find("calibration"), std::string::npos) << error->message;
  g_error_free(error);
  gst_message_unref(message);
  gst_object_unref(bus);
  gst_element_set_state(pipeline, GST_STATE_NULL);
  gst_object_unref(pipeline);
}
