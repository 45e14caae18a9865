// vgdetectionsink: the exact JSON Lines, the bus message, and a location
// that cannot be written.
#include "element_test.h"

#include <glib/gstdio.h>

#include <fstream>
#include <sstream>

using namespace vgtest;

namespace {

std::string temp_path(const char* name) {
  return std::string(g_get_tmp_dir()) + "/vguide-sink-" + std::to_string(getpid()) + "-" + name;
}

std::string read_file(const std::string& path) {
  std::ifstream f(path);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

// A sink writing to `path`, under a harness that feeds it 64x48 GRAY8.
Harness sink_harness(const std::string& path, const char* level = "detections") {
  GstElement* sink = gst_element_factory_make("vgdetectionsink", nullptr);
  g_object_set(sink, "location", path.c_str(), nullptr);
  gst_util_set_object_arg(G_OBJECT(sink), "level", level);
  GstHarness* h = gst_harness_new_with_element(sink, "sink", nullptr);
  gst_object_unref(sink);
  GstBus* bus = gst_bus_new();
  gst_element_set_bus(h->element, bus);
  gst_object_unref(bus);
  gst_harness_set_src_caps_str(h, caps_for(GST_VIDEO_FORMAT_GRAY8, 64, 48).c_str());
  return Harness(h);
}

GstBuffer* frame_with_detections(GstClockTime pts) {
  GstBuffer* b = make_buffer(cv::Mat(48, 64, CV_8UC1, cv::Scalar(255)), GST_VIDEO_FORMAT_GRAY8, pts);
  VgAnalysisMeta* meta = vg_analysis_meta_get_or_add(b);
  VgEllipse e{0, VG_ID_NONE, 32.f, 24.f, 40.f, 40.f, 0.f, 16.f};
  const gint ring = vg_analysis_meta_add_ellipse(meta, &e);
  VgDetection t{};
  t.parent = ring;
  t.pattern = VG_PATTERN_TRIANGLES;
  t.x = 321.4f;
  t.y = 240.2f;
  t.has_heading = TRUE;
  t.heading_deg = 87.5f;
  t.has_radius = TRUE;
  t.radius_px = 55.1f;
  t.score = 0.93f;
  vg_analysis_meta_add_detection(meta, &t);
  VgDetection c{};
  c.parent = VG_ID_NONE;
  c.pattern = VG_PATTERN_CROSS;
  c.x = 12.f;
  c.y = 8.5f;
  c.score = 0.5f;
  vg_analysis_meta_add_detection(meta, &c);
  vg_analysis_meta_mark_stage(meta, VG_STAGE_PATTERNS);
  return b;
}

}  // namespace

TEST(DetectionSink, WritesTheKnownFrameExactly) {
  const std::string path = temp_path("known.jsonl");
  {
    auto h = sink_harness(path);
    ASSERT_EQ(gst_harness_push(h.get(), frame_with_detections(1000)), GST_FLOW_OK);
    // A frame where the matcher found nothing still gets its line.
    GstBuffer* empty = make_buffer(cv::Mat(48, 64, CV_8UC1, cv::Scalar(255)),
                                   GST_VIDEO_FORMAT_GRAY8, 34000000);
    vg_analysis_meta_mark_stage(vg_analysis_meta_get_or_add(empty), VG_STAGE_PATTERNS);
    ASSERT_EQ(gst_harness_push(h.get(), empty), GST_FLOW_OK);
    // Flushed a line at a time: both lines are there before the sink stops.
    EXPECT_EQ(read_file(path),
              "{\"frame\": 0, \"pts_ns\": 1000, \"width\": 64, \"height\": 48, \"detections\": "
              "[{\"pattern\": \"triangles\", \"x\": 321.40, \"y\": 240.20, \"heading_deg\": 87.50, "
              "\"radius_px\": 55.10, \"score\": 0.930}, {\"pattern\": \"cross\", \"x\": 12.00, "
              "\"y\": 8.50, \"heading_deg\": null, \"radius_px\": null, \"score\": 0.500}]}\n"
              "{\"frame\": 1, \"pts_ns\": 34000000, \"width\": 64, \"height\": 48, "
              "\"detections\": []}\n");
    EXPECT_EQ(warnings(bus_of(h.get())), "");
  }
  g_unlink(path.c_str());
}

TEST(DetectionSink, AFrameWithoutAnalysisIsAnEmptyLineAndAWarning) {
  const std::string path = temp_path("empty.jsonl");
  {
    auto h = sink_harness(path);
    GstBuffer* b = make_buffer(cv::Mat(48, 64, CV_8UC1, cv::Scalar(255)), GST_VIDEO_FORMAT_GRAY8);
    GST_BUFFER_PTS(b) = GST_CLOCK_TIME_NONE;
    ASSERT_EQ(gst_harness_push(h.get(), b), GST_FLOW_OK);
    EXPECT_EQ(read_file(path),
              "{\"frame\": 0, \"pts_ns\": null, \"width\": 64, \"height\": 48, \"detections\": []}\n");
    EXPECT_NE(warnings(bus_of(h.get())).find("add vglandingdetector"), std::string::npos);
  }
  g_unlink(path.c_str());
}

TEST(DetectionSink, LevelAllAlsoWritesTheIntermediateResults) {
  const std::string path = temp_path("all.jsonl");
  {
    auto h = sink_harness(path, "all");
    ASSERT_EQ(gst_harness_push(h.get(), frame_with_detections(0)), GST_FLOW_OK);
    const std::string line = read_file(path);
    EXPECT_NE(line.find("\"ellipses\": [{\"id\": 0, \"parent\": null, \"cx\": 32.00, \"cy\": 24.00, "
                        "\"width\": 40.00, \"height\": 40.00, \"angle_deg\": 0.00, "
                        "\"inner_radius\": 16.00}]"),
              std::string::npos) << line;
    EXPECT_NE(line.find("\"segments\": [], \"lines\": [], \"intersections\": []}"),
              std::string::npos) << line;
  }
  g_unlink(path.c_str());
}

TEST(DetectionSink, PostsEachFramesDetectionsOnTheBus) {
  const std::string path = temp_path("bus.jsonl");
  {
    auto h = sink_harness(path);
    ASSERT_EQ(gst_harness_push(h.get(), frame_with_detections(1000)), GST_FLOW_OK);
    GstMessage* m = gst_bus_pop_filtered(bus_of(h.get()), GST_MESSAGE_ELEMENT);
    ASSERT_NE(m, nullptr);
    const GstStructure* s = gst_message_get_structure(m);
    EXPECT_TRUE(gst_structure_has_name(s, "vguide-detections"));
    guint64 frame = 99, pts = 0;
    gint count = 0;
    EXPECT_TRUE(gst_structure_get_uint64(s, "frame", &frame));
    EXPECT_TRUE(gst_structure_get_uint64(s, "pts", &pts));
    EXPECT_TRUE(gst_structure_get_int(s, "detections", &count));
    EXPECT_EQ(frame, 0u);
    EXPECT_EQ(pts, 1000u);
    EXPECT_EQ(count, 2);
    const GValue* list = gst_structure_get_value(s, "detection-list");
    ASSERT_NE(list, nullptr);
    ASSERT_EQ(gst_value_array_get_size(list), 2u);
    const GstStructure* d = gst_value_get_structure(gst_value_array_get_value(list, 0));
    EXPECT_STREQ(gst_structure_get_string(d, "pattern"), "triangles");
    double heading = 0;
    EXPECT_TRUE(gst_structure_get_double(d, "heading_deg", &heading));
    EXPECT_NEAR(heading, 87.5, 1e-4);
    const GstStructure* c = gst_value_get_structure(gst_value_array_get_value(list, 1));
    EXPECT_FALSE(gst_structure_has_field(c, "heading_deg"));
    gst_message_unref(m);
  }
  g_unlink(path.c_str());
}

TEST(DetectionSink, AnUnwritableLocationFailsWhenThePipelineStarts) {
  GError* error = nullptr;
  GstElement* pipeline = gst_parse_launch(
      "videotestsrc num-buffers=1 ! vgdetectionsink location=/nonexistent-dir/out.jsonl", &error);
  ASSERT_EQ(error, nullptr);
  EXPECT_EQ(gst_element_set_state(pipeline, GST_STATE_PAUSED), GST_STATE_CHANGE_FAILURE);
  GstBus* bus = gst_element_get_bus(pipeline);
  const std::string text = first_error(bus);
  EXPECT_NE(text.find("/nonexistent-dir/out.jsonl"), std::string::npos) << text;
  gst_object_unref(bus);
  gst_element_set_state(pipeline, GST_STATE_NULL);
  gst_object_unref(pipeline);
}
