// vglanefinder as a user meets it: no lane on an empty road (never an
// invented one), a warp outside the frame refused when the caps are set with
// the property named, and the Udacity clip through decodebin (its audio pad
// left alone) to JSON Lines with a `lanes` field on every line.
#include "element_test.h"
#include "road/road.h"

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <unistd.h>

namespace fs = std::filesystem;

TEST(LaneFinderElement, EmptyRoadGivesNoLaneNeverAnInventedOne) {
  auto h = vgtest::harness("vglanefinder");
  gst_harness_set_src_caps_str(h.get(), vgtest::caps_for(GST_VIDEO_FORMAT_BGR, 960, 540).c_str());
  const cv::Mat road(540, 960, CV_8U, cv::Scalar(90));
  for (int i = 0; i < 3; ++i) {
    vgtest::BufferPtr out(gst_harness_push_and_pull(h.get(), vgtest::make_buffer(road, GST_VIDEO_FORMAT_BGR, i)));
    ASSERT_TRUE(out);
    const VgAnalysisMeta* meta = gst_buffer_get_vg_analysis_meta(out.get());
    ASSERT_NE(meta, nullptr);
    EXPECT_TRUE(vg_analysis_meta_has_stage(meta, VG_STAGE_LANES));
    EXPECT_EQ(vg_analysis_meta_n_lanes(meta), 0u);
  }
}

TEST(LaneFinderElement, QuadOutsideTheFrameIsAnErrorNamingTheProperty) {
  auto h = vgtest::harness("vglanefinder quad=\"-0.3,1 0.4,0.6 0.6,0.6 1.3,1\"");
  gst_harness_set_src_caps_str(h.get(), vgtest::caps_for(GST_VIDEO_FORMAT_BGR, 640, 360).c_str());
  const cv::Mat road(360, 640, CV_8U, cv::Scalar(90));
  gst_harness_push(h.get(), vgtest::make_buffer(road, GST_VIDEO_FORMAT_BGR, 0));
  const std::string error = vgtest::first_error(vgtest::bus_of(h.get()));
  EXPECT_NE(error.find("quad"), std::string::npos) << error;
  EXPECT_NE(error.find("outside"), std::string::npos) << error;
}

TEST(LaneFinderElement, UdacityClipGivesTheLanesFieldOnEveryLine) {
  const char* root = std::getenv("VGUIDE_SHARED_MEDIA");
  const fs::path clip = fs::path(root ? root : "../shared/media") / "lanes" / "udacity-lanelines-p1" /
                        "solidWhiteRight.mp4";
  if (!fs::exists(clip)) GTEST_SKIP() << clip << " is absent (set VGUIDE_SHARED_MEDIA)";
  const fs::path out = fs::temp_directory_path() / ("vguide-lanes-" + std::to_string(getpid()) + ".jsonl");
  const std::string launch = "filesrc location=\"" + clip.string() +
                             "\" ! decodebin ! videoconvert ! vglanefinder ! vgdetectionsink location=\"" +
                             out.string() + "\"";
  GError* error = nullptr;
  GstElement* pipeline = gst_parse_launch(launch.c_str(), &error);
  ASSERT_TRUE(pipeline) << (error ? error->message : "");
  gst_element_set_state(pipeline, GST_STATE_PLAYING);
  GstBus* bus = gst_element_get_bus(pipeline);
  GstMessage* message = gst_bus_timed_pop_filtered(bus, 60 * GST_SECOND,
                                                   GstMessageType(GST_MESSAGE_EOS | GST_MESSAGE_ERROR));
  ASSERT_TRUE(message);
  EXPECT_EQ(GST_MESSAGE_TYPE(message), GST_MESSAGE_EOS);
  gst_message_unref(message);
  gst_object_unref(bus);
  gst_element_set_state(pipeline, GST_STATE_NULL);
  gst_object_unref(pipeline);

  std::ifstream in(out);
  std::string line;
  int lines = 0, lanes = 0, as_on_the_road = 0;
  while (std::getline(in, line)) {
    ++lines;
    lanes += line.find("\"lanes\": {") != std::string::npos;
    as_on_the_road += line.find("\"left\": {\"color\": \"white\", \"type\": \"dashed\"") != std::string::npos &&
                      line.find("\"right\": {\"color\": \"white\", \"type\": \"solid\"") != std::string::npos;
  }
  fs::remove(out);
  EXPECT_EQ(lines, 221);
  EXPECT_GE(lanes, 0.98 * lines);
  EXPECT_GE(as_on_the_road, 0.95 * lines);
}

TEST(LaneFinderElement, LanesFileConfigWritesJsonLinesAndAnAnnotatedVideo) {
  const char* root = std::getenv("VGUIDE_SHARED_MEDIA");
  const fs::path clip = fs::path(root ? root : "../shared/media") / "lanes" / "udacity-lanelines-p1" /
                        "solidWhiteRight.mp4";
  if (!fs::exists(clip)) GTEST_SKIP() << clip << " is absent (set VGUIDE_SHARED_MEDIA)";
  const fs::path base = fs::temp_directory_path() / ("vguide-lanes-config-" + std::to_string(getpid()));
  const std::string command = std::string(VGUIDE_BINARY) + " run " + VGUIDE_CONFIGS_DIR "/lanes-file.yaml --var input=" +
                              clip.string() + " --var output=" + base.string() + ".jsonl --var video=" +
                              base.string() + ".mkv 2>/dev/null";
  const int status = std::system(command.c_str());
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0) << command;
  std::ifstream in(base.string() + ".jsonl");
  std::string line;
  int lines = 0, lanes = 0;
  while (std::getline(in, line)) {
    ++lines;
    lanes += line.find("\"lanes\": {") != std::string::npos;
  }
  EXPECT_EQ(lines, 221);
  EXPECT_GE(lanes, 0.98 * lines);
  EXPECT_GT(fs::file_size(base.string() + ".mkv"), 100000u);
  fs::remove(base.string() + ".jsonl");
  fs::remove(base.string() + ".mkv");
}

TEST(BinarizeLaneMode, LandingStaysTheDefaultAndLanesMasksYellowAndWhitePaint) {
  // A fresh vgbinarize still thresholds landing ink.
  GstElement* fresh = gst_element_factory_make("vgbinarize", nullptr);
  ASSERT_TRUE(fresh);
  GParamSpec* spec = g_object_class_find_property(G_OBJECT_GET_CLASS(fresh), "mode");
  ASSERT_TRUE(spec);
  gint mode = -1;
  g_object_get(fresh, "mode", &mode, nullptr);
  EXPECT_STREQ(g_enum_get_value(G_PARAM_SPEC_ENUM(spec)->enum_class, mode)->value_nick, "landing");
  gst_object_unref(fresh);

  auto h = vgtest::harness("vgbinarize mode=lanes");
  gst_harness_set_src_caps_str(h.get(), "video/x-raw,format=BGR,width=64,height=32,framerate=30/1");
  cv::Mat road(32, 64, CV_8UC3, cv::Scalar(92, 94, 98));
  road.colRange(10, 14).setTo(cv::Scalar(40, 190, 225));  // yellow paint
  road.colRange(50, 54).setTo(cv::Scalar(225, 225, 225));  // white paint
  GstBuffer* in = gst_buffer_new_allocate(nullptr, road.total() * 3, nullptr);
  gst_buffer_fill(in, 0, road.data, road.total() * 3);
  vgtest::BufferPtr out(gst_harness_push_and_pull(h.get(), in));
  ASSERT_TRUE(out);
  const VgAnalysisMeta* meta = gst_buffer_get_vg_analysis_meta(out.get());
  ASSERT_TRUE(meta);
  GstBuffer* mask = nullptr;
  gint w = 0, h_px = 0, stride = 0;
  ASSERT_TRUE(vg_analysis_meta_get_mask(meta, &mask, &w, &h_px, &stride, nullptr, nullptr));
  GstMapInfo map;
  ASSERT_TRUE(gst_buffer_map(mask, &map, GST_MAP_READ));
  const cv::Mat m(h_px, w, CV_8U, map.data, size_t(stride));
  EXPECT_EQ(m.at<uint8_t>(16, 12), 255);
  EXPECT_EQ(m.at<uint8_t>(16, 52), 255);
  EXPECT_EQ(m.at<uint8_t>(16, 30), 0);
  gst_buffer_unmap(mask, &map);
}

TEST(LaneFinderElement, StringPropertiesRoundTripAndSurviveManyInstances) {
  for (int i = 0; i < 20; ++i) {
    GstElement* lanes = gst_element_factory_make("vglanefinder", nullptr);
    GstElement* undistort = gst_element_factory_make("vgundistort", nullptr);
    ASSERT_TRUE(lanes && undistort);
    g_object_set(lanes, "quad", "0.1,1 0.4,0.6 0.6,0.6 0.9,1", "vanishing-point", "0.5,0.5", nullptr);
    g_object_set(undistort, "calibration", "/some/camera.yaml", nullptr);
    gchar *quad = nullptr, *point = nullptr, *calibration = nullptr;
    g_object_get(lanes, "quad", &quad, "vanishing-point", &point, nullptr);
    g_object_get(undistort, "calibration", &calibration, nullptr);
    EXPECT_STREQ(quad, "0.1,1 0.4,0.6 0.6,0.6 0.9,1");
    EXPECT_STREQ(point, "0.5,0.5");
    EXPECT_STREQ(calibration, "/some/camera.yaml");
    g_free(quad), g_free(point), g_free(calibration);
    gst_object_unref(lanes);
    gst_object_unref(undistort);
  }
}

// The plausibility rules are properties: a lane width outside the bounds is
// no lane (a road of 3.7 m with min-lane-width=4.5 gives none), and the
// defaults find it.
TEST(LaneFinderElement, LaneWidthBoundsAreProperties) {
  vgroad::RoadScene scene;
  scene.left_type = vg::LaneType::Solid;
  const cv::Mat road = vgroad::render_road(scene, 5, 30);
  auto lanes_in = [&](const char* description) {
    auto h = vgtest::harness(description);
    gst_harness_set_src_caps_str(h.get(), vgtest::caps_for(GST_VIDEO_FORMAT_BGR, road.cols, road.rows).c_str());
    // 960 x 3 bytes: rows already 4-byte aligned, as BGR caps expect.
    GstBuffer* in = gst_buffer_new_allocate(nullptr, road.total() * road.elemSize(), nullptr);
    gst_buffer_fill(in, 0, road.data, road.total() * road.elemSize());
    GST_BUFFER_PTS(in) = 0;
    vgtest::BufferPtr out(gst_harness_push_and_pull(h.get(), in));
    const VgAnalysisMeta* meta = out ? gst_buffer_get_vg_analysis_meta(out.get()) : nullptr;
    return meta ? vg_analysis_meta_n_lanes(meta) : size_t(99);
  };
  EXPECT_EQ(lanes_in("vglanefinder camera-height=1.3 camera-pitch=2 focal-length=900"), 1u);
  EXPECT_EQ(lanes_in("vglanefinder camera-height=1.3 camera-pitch=2 focal-length=900 min-lane-width=4.5"), 0u);
  EXPECT_EQ(lanes_in("vglanefinder camera-height=1.3 camera-pitch=2 focal-length=900 max-lane-width=3.0"), 0u);
  EXPECT_EQ(lanes_in("vglanefinder camera-height=1.3 camera-pitch=2 focal-length=900 weak-line-ratio=0"), 1u);
}
