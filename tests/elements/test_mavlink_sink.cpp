// vgmavlinksink decoded by node-mavlink (npm; a decoder no one here wrote) on
// loopback, every LANDING_TARGET and HEARTBEAT field checked; an unreachable
// destination; and vgposeestimator with and without a calibration. The
// node-mavlink tests skip, saying why, when node or npm (or the registry) is
// missing.
#include "element_test.h"

#include <vguide/vgposemeta.h>

#include "../bench/pose_truth.h"
#include "scene/scene.h"

#include <opencv2/imgproc.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

namespace {

const std::string kDecoderDir = std::string(VGUIDE_SOURCE_ROOT) + "/tests/mavlink";

// node-mavlink in tests/mavlink/node_modules (git-ignored), installed once.
std::string decoder_unavailable() {
  static std::string why = [] {
    gchar* node = g_find_program_in_path("node");
    gchar* npm = g_find_program_in_path("npm");
    const bool have = node && npm;
    g_free(node);
    g_free(npm);
    if (!have) return std::string("node and npm are needed for the node-mavlink decoder");
    if (g_file_test((kDecoderDir + "/node_modules/node-mavlink/package.json").c_str(), G_FILE_TEST_EXISTS))
      return std::string();
    const std::string cmd = "cd '" + kDecoderDir + "' && timeout 240 npm install --no-audit --no-fund "
                            "--no-save --loglevel=error node-mavlink@2 >/dev/null 2>&1";
    if (std::system(cmd.c_str()) != 0)
      return std::string("npm could not install node-mavlink (no registry?)");
    return std::string();
  }();
  return why;
}

// A running decoder: its port, and its output lines once it has exited.
struct Decoder {
  FILE* out = nullptr;
  int port = 0;
  explicit Decoder(int messages) {
    const std::string cmd = "cd '" + kDecoderDir + "' && exec node decode.js 0 " + std::to_string(messages) + " 15000";
    out = popen(cmd.c_str(), "r");
    char line[256];
    if (out && fgets(line, sizeof line, out)) std::sscanf(line, "listening %d", &port);
  }
  std::vector<std::string> lines() {
    std::vector<std::string> all;
    char line[4096];
    while (out && fgets(line, sizeof line, out)) all.emplace_back(line);
    if (out) pclose(out);
    out = nullptr;
    return all;
  }
  ~Decoder() {
    if (out) pclose(out);
  }
};

// The number after "key": in a flat JSON line (the decoder's own output).
double field(const std::string& json, const std::string& key) {
  const std::string tag = "\"" + key + "\":";
  const size_t at = json.find(tag);
  if (at == std::string::npos) return NAN;
  const char* p = json.c_str() + at + tag.size();
  if (*p == '"') ++p;
  return g_ascii_strtod(p, nullptr);
}

std::vector<double> array_field(const std::string& json, const std::string& key) {
  std::vector<double> v;
  const size_t at = json.find("\"" + key + "\":[");
  if (at == std::string::npos) return v;
  const char* p = json.c_str() + at + key.size() + 4;
  while (*p && *p != ']') {
    gchar* end = nullptr;
    v.push_back(g_ascii_strtod(p, &end));
    p = *end == ',' ? end + 1 : end;
  }
  return v;
}

// A frame whose metas say: one detection, its pose at (x, y, z) metres.
GstBuffer* frame_with_pose(GstClockTime pts, float x, float y, float z, float qz) {
  GstBuffer* b = vgtest::make_buffer(cv::Mat(240, 320, CV_8UC1, cv::Scalar(200)), GST_VIDEO_FORMAT_GRAY8, pts);
  VgAnalysisMeta* am = vg_analysis_meta_get_or_add(b);
  VgDetection d{};
  d.parent = VG_ID_NONE;
  d.pattern = VG_PATTERN_TRIANGLES;
  d.x = 100, d.y = 80, d.score = 0.9f;
  const gint id = vg_analysis_meta_add_detection(am, &d);
  vg_analysis_meta_mark_stage(am, VG_STAGE_PATTERNS);
  VgPoseMeta* pm = vg_pose_meta_get_or_add(b);
  VgPose p{};
  p.detection = id;
  p.x = x, p.y = y, p.z = z;
  p.qw = std::sqrt(1 - qz * qz), p.qz = qz;
  p.size_rad = 0.1f;
  vg_pose_meta_add_pose(pm, &p);
  return b;
}

TEST(MavlinkSink, NodeMavlinkDecodesEveryLandingTargetField) {
  if (const std::string why = decoder_unavailable(); !why.empty()) GTEST_SKIP() << why;
  Decoder decoder(4);  // a heartbeat and three targets
  ASSERT_GT(decoder.port, 0) << "the decoder did not start";
  const std::string desc = "vgmavlinksink host=127.0.0.1 port=" + std::to_string(decoder.port) +
                           " system-id=7 component-id=42 target-num=3";
  auto h = vgtest::harness(desc.c_str());
  gst_harness_set_src_caps_str(h.get(), vgtest::caps_for(GST_VIDEO_FORMAT_GRAY8, 320, 240).c_str());
  for (int i = 0; i < 3; ++i)
    ASSERT_EQ(gst_harness_push(h.get(), frame_with_pose(GST_SECOND + i * GST_SECOND / 30, 0.5f, -0.25f, 10.f + i, 0.f)),
              GST_FLOW_OK);
  const auto lines = decoder.lines();
  ASSERT_EQ(lines.size(), 4u) << "decoded " << lines.size() << " of 4 messages";
  for (const auto& l : lines) EXPECT_EQ(l.find("crc_error"), std::string::npos) << l;

  const std::string& hb = lines[0];
  EXPECT_NE(hb.find("\"name\":\"HEARTBEAT\""), std::string::npos) << hb;
  EXPECT_EQ(field(hb, "magic"), 0xFD);
  EXPECT_EQ(field(hb, "sysid"), 7);
  EXPECT_EQ(field(hb, "compid"), 42);
  EXPECT_EQ(field(hb, "type"), 18);       // MAV_TYPE_ONBOARD_CONTROLLER
  EXPECT_EQ(field(hb, "autopilot"), 8);   // MAV_AUTOPILOT_INVALID
  EXPECT_EQ(field(hb, "systemStatus"), 4);
  EXPECT_EQ(field(hb, "mavlinkVersion"), 3);

  // The default camera-to-body: forward = -y_cam, right = x_cam, down = z_cam.
  for (int i = 0; i < 3; ++i) {
    const std::string& t = lines[size_t(i + 1)];
    SCOPED_TRACE(t);
    const double z = 10.0 + i;
    EXPECT_NE(t.find("\"name\":\"LANDING_TARGET\""), std::string::npos);
    EXPECT_EQ(field(t, "msgid"), 149);
    EXPECT_EQ(field(t, "seq"), i + 1);
    EXPECT_EQ(field(t, "timeUsec"), double((GST_SECOND + i * GST_SECOND / 30) / 1000));
    EXPECT_EQ(field(t, "targetNum"), 3);
    EXPECT_EQ(field(t, "frame"), 12);  // MAV_FRAME_BODY_FRD
    EXPECT_NEAR(field(t, "angleX"), std::atan2(0.5, z), 1e-6);
    EXPECT_NEAR(field(t, "angleY"), std::atan2(-0.25, z), 1e-6);
    EXPECT_NEAR(field(t, "distance"), std::sqrt(0.25 + 0.0625 + z * z), 1e-5);
    EXPECT_NEAR(field(t, "sizeX"), 0.1, 1e-7);
    EXPECT_NEAR(field(t, "sizeY"), 0.1, 1e-7);
    EXPECT_NEAR(field(t, "x"), 0.25, 1e-6);
    EXPECT_NEAR(field(t, "y"), 0.5, 1e-6);
    EXPECT_NEAR(field(t, "z"), z, 1e-5);
    const auto q = array_field(t, "q");
    ASSERT_EQ(q.size(), 4u);
    // Body <- camera is 90 degrees about z: (cos 45, 0, 0, sin 45).
    EXPECT_NEAR(q[0], std::sqrt(0.5), 1e-6);
    EXPECT_NEAR(q[1], 0, 1e-6);
    EXPECT_NEAR(q[2], 0, 1e-6);
    EXPECT_NEAR(q[3], std::sqrt(0.5), 1e-6);
    EXPECT_EQ(field(t, "type"), 2);  // LANDING_TARGET_TYPE_VISION_FIDUCIAL
    EXPECT_EQ(field(t, "positionValid"), 1);
  }
}

TEST(MavlinkSink, CameraFrameSendsTheCameraAxesAndRateLimits) {
  if (const std::string why = decoder_unavailable(); !why.empty()) GTEST_SKIP() << why;
  Decoder decoder(2);  // the heartbeat, then one target: the rate lets one through
  ASSERT_GT(decoder.port, 0);
  const std::string desc = "vgmavlinksink port=" + std::to_string(decoder.port) + " frame=camera rate=1";
  auto h = vgtest::harness(desc.c_str());
  gst_harness_set_src_caps_str(h.get(), vgtest::caps_for(GST_VIDEO_FORMAT_GRAY8, 320, 240).c_str());
  for (int i = 0; i < 5; ++i)
    gst_harness_push(h.get(), frame_with_pose(i * GST_SECOND / 30, 0.5f + i, -0.25f, 10.f, 0.f));
  const auto lines = decoder.lines();
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_NEAR(field(lines[1], "x"), 0.5, 1e-6);
  EXPECT_NEAR(field(lines[1], "y"), -0.25, 1e-6);
  EXPECT_NEAR(field(lines[1], "z"), 10, 1e-6);
}

TEST(MavlinkSink, UnreachableDestinationWarnsAndKeepsRunning) {
  auto h = vgtest::harness("vgmavlinksink host=no-such-host.invalid port=14550");
  gst_harness_set_src_caps_str(h.get(), vgtest::caps_for(GST_VIDEO_FORMAT_GRAY8, 320, 240).c_str());
  for (int i = 0; i < 3; ++i)
    EXPECT_EQ(gst_harness_push(h.get(), frame_with_pose(i * GST_SECOND / 30, 0, 0, 5, 0)), GST_FLOW_OK);
  EXPECT_NE(vgtest::warnings(vgtest::bus_of(h.get())).find("no-such-host.invalid"), std::string::npos);
  EXPECT_TRUE(vgtest::first_error(vgtest::bus_of(h.get())).empty());
}

TEST(MavlinkSink, RefusesACameraToBodyThatIsNoRotation) {
  GstElement* e = gst_element_factory_make("vgmavlinksink", nullptr);
  ASSERT_TRUE(e);
  g_object_set(e, "camera-to-body", "1,2,3,4,5,6,7,8,9", nullptr);
  gchar* value = nullptr;
  g_object_get(e, "camera-to-body", &value, nullptr);
  EXPECT_STREQ(value, "0,-1,0, 1,0,0, 0,0,1");
  g_free(value);
  gst_object_unref(e);
}

// ---- vgposeestimator --------------------------------------------------------

GstBuffer* rendered(const vg::media::SceneParams& p, GstClockTime pts) {
  cv::Mat gray;
  cv::cvtColor(vg::media::render_scene(p).image, gray, cv::COLOR_BGR2GRAY);
  return vgtest::make_buffer(gray, GST_VIDEO_FORMAT_GRAY8, pts);
}

TEST(PoseEstimatorElement, WithoutCalibrationWarnsOnceAndDetectionsFlow) {
  auto h = vgtest::harness("vglandingdetector ! vgposeestimator");
  gst_harness_set_src_caps_str(h.get(), vgtest::caps_for(GST_VIDEO_FORMAT_GRAY8, 640, 480).c_str());
  vg::media::SceneParams p;
  for (int i = 0; i < 3; ++i) {
    gst_harness_push(h.get(), rendered(p, i * GST_SECOND / 30));
    vgtest::BufferPtr out(gst_harness_pull(h.get()));
    ASSERT_TRUE(out);
    VgAnalysisMeta* am = gst_buffer_get_vg_analysis_meta(out.get());
    ASSERT_TRUE(am);
    EXPECT_EQ(vg_analysis_meta_n_detections(am), 1u);
    const VgPoseMeta* pm = gst_buffer_get_vg_pose_meta(out.get());
    EXPECT_TRUE(!pm || vg_pose_meta_n_poses(pm) == 0);
  }
  const std::string w = vgtest::warnings(vgtest::bus_of(h.get()));
  EXPECT_NE(w.find("No camera calibration"), std::string::npos) << w;
  EXPECT_EQ(w.find("No camera calibration"), w.rfind("No camera calibration")) << "warned more than once";
}

TEST(PoseEstimatorElement, PoseAndTrackFromTheCalibrationFile) {
  const cv::Size frame(640, 480);
  const std::string path = testing::TempDir() + "vguide-element-camera.yaml";
  {
    // Calibrated at twice the resolution: the element scales it to the frame.
    const auto c = vgtruth::scene_camera({1280, 960});
    cv::FileStorage fs(path, cv::FileStorage::WRITE);
    fs << "image_width" << 1280 << "image_height" << 960 << "camera_matrix" << cv::Mat(c.matrix)
       << "distortion_coefficients" << cv::Mat::zeros(1, 5, CV_64F);
  }
  auto h = vgtest::harness(("vglandingdetector ! vgposeestimator diameter=1.2 calibration=" + path).c_str());
  gst_harness_set_src_caps_str(h.get(), vgtest::caps_for(GST_VIDEO_FORMAT_GRAY8, frame.width, frame.height).c_str());
  vg::media::SceneParams p;
  p.diameter_px = 150;
  p.tilt_deg = 20;
  p.rotation_deg = 30;
  const auto truth = vgtruth::true_pose(p, 1.2);
  for (int i = 0; i < 4; ++i) {
    gst_harness_push(h.get(), rendered(p, i * GST_SECOND / 30));
    vgtest::BufferPtr out(gst_harness_pull(h.get()));
    const VgPoseMeta* pm = gst_buffer_get_vg_pose_meta(out.get());
    ASSERT_TRUE(pm);
    ASSERT_EQ(vg_pose_meta_n_poses(pm), 1u);
    const VgPose* pose = vg_pose_meta_get_pose(pm, 0);
    EXPECT_NEAR(pose->z, truth.position[2], 0.01 * truth.distance());
    EXPECT_TRUE(pose->has_yaw);
    EXPECT_LT(vgtruth::angle_diff_deg(pose->yaw_deg, truth.yaw_deg), 1.5);
    const VgTarget* t = vg_pose_meta_get_target(pm);
    ASSERT_TRUE(t);
    EXPECT_FALSE(t->predicted);
    EXPECT_TRUE(t->has_position);
    EXPECT_GT(t->roi_width, 0);
  }
  // A frame without the pad: the target is predicted.
  vg::media::SceneParams empty = p;
  empty.pattern.reset();
  gst_harness_push(h.get(), rendered(empty, 4 * GST_SECOND / 30));
  vgtest::BufferPtr out(gst_harness_pull(h.get()));
  const VgTarget* t = vg_pose_meta_get_target(gst_buffer_get_vg_pose_meta(out.get()));
  ASSERT_TRUE(t);
  EXPECT_TRUE(t->predicted);
  std::remove(path.c_str());
}

TEST(PoseEstimatorElement, RefusesADiameterOfZero) {
  auto h = vgtest::harness("vgposeestimator");
  g_object_set(h->element, "diameter", 0.0, nullptr);
  double d = 0;
  g_object_get(h->element, "diameter", &d, nullptr);
  EXPECT_DOUBLE_EQ(d, 1.0);
  EXPECT_NE(vgtest::warnings(vgtest::bus_of(h.get())).find("diameter must be more than 0"), std::string::npos);
}

}  // namespace
