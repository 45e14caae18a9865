// vglandingdetector end to end, and vgoverlay drawing in every format.
#include "element_test.h"

#include <glib/gstdio.h>

#include <fstream>
#include <sstream>

using namespace vgtest;

TEST(LandingDetector, FindsTheRenderedCrossThroughGstLaunchStyleDescription) {
  const std::string path = std::string(g_get_tmp_dir()) + "/vguide-bin-" +
                           std::to_string(getpid()) + ".jsonl";
  GError* error = nullptr;
  const std::string description =
      "appsrc name=src format=time caps=video/x-raw,format=GRAY8,width=320,height=240,"
      "framerate=30/1 ! vglandingdetector ! vgdetectionsink location=" + path;
  GstElement* pipeline = gst_parse_launch(description.c_str(), &error);
  ASSERT_EQ(error, nullptr);
  GstElement* src = gst_bin_get_by_name(GST_BIN(pipeline), "src");
  ASSERT_NE(gst_element_set_state(pipeline, GST_STATE_PLAYING), GST_STATE_CHANGE_FAILURE);
  g_signal_emit_by_name(src, "push-buffer",
                        make_buffer(default_scene(vg::Pattern::Cross), GST_VIDEO_FORMAT_GRAY8, 0),
                        nullptr);
  GstFlowReturn ret;
  GstBuffer* second = make_buffer(default_scene(vg::Pattern::Triangles), GST_VIDEO_FORMAT_GRAY8,
                                  GST_SECOND / 30);
  g_signal_emit_by_name(src, "push-buffer", second, &ret);
  gst_buffer_unref(second);
  g_signal_emit_by_name(src, "end-of-stream", &ret);
  GstBus* bus = gst_element_get_bus(pipeline);
  GstMessage* m = gst_bus_timed_pop_filtered(bus, 10 * GST_SECOND,
                                             GstMessageType(GST_MESSAGE_EOS | GST_MESSAGE_ERROR));
  ASSERT_NE(m, nullptr);
  EXPECT_EQ(GST_MESSAGE_TYPE(m), GST_MESSAGE_EOS);
  gst_message_unref(m);
  gst_object_unref(bus);
  gst_element_set_state(pipeline, GST_STATE_NULL);
  gst_object_unref(src);
  gst_object_unref(pipeline);

  std::ifstream f(path);
  std::string cross, triangles;
  std::getline(f, cross);
  std::getline(f, triangles);
  EXPECT_NE(cross.find("\"frame\": 0,"), std::string::npos);
  EXPECT_NE(cross.find("{\"pattern\": \"cross\", \"x\": 1"), std::string::npos) << cross;
  EXPECT_NE(triangles.find("{\"pattern\": \"triangles\""), std::string::npos) << triangles;
  g_unlink(path.c_str());
}

TEST(LandingDetector, ProxiesTheStagesProperties) {
  GstElement* bin = gst_element_factory_make("vglandingdetector", nullptr);
  ASSERT_NE(bin, nullptr);
  g_object_set(bin, "min-radius", 12.f, "min-score", 0.75f, "invert", TRUE, nullptr);
  gst_util_set_object_arg(G_OBJECT(bin), "scope", "frame");
  gst_util_set_object_arg(G_OBJECT(bin), "patterns", "triangles");
  gst_util_set_object_arg(G_OBJECT(bin), "method", "adaptive");

  auto child = [bin](const char* factory) {
    GstIterator* it = gst_bin_iterate_elements(GST_BIN(bin));
    GValue item = G_VALUE_INIT;
    GstElement* found = nullptr;
    while (!found && gst_iterator_next(it, &item) == GST_ITERATOR_OK) {
      auto* e = GST_ELEMENT(g_value_get_object(&item));
      if (g_str_equal(GST_OBJECT_NAME(gst_element_get_factory(e)), factory)) found = e;
      g_value_reset(&item);
    }
    g_value_unset(&item);
    gst_iterator_free(it);
    return found;
  };
  gfloat min_radius = 0, min_score = 0;
  gboolean invert = FALSE;
  g_object_get(child("vgellipsefinder"), "min-radius", &min_radius, nullptr);
  g_object_get(child("vgpatternmatcher"), "min-score", &min_score, nullptr);
  g_object_get(child("vgbinarize"), "invert", &invert, nullptr);
  EXPECT_EQ(min_radius, 12.f);
  EXPECT_EQ(min_score, 0.75f);
  EXPECT_TRUE(invert);
  guint patterns = 0;
  g_object_get(bin, "patterns", &patterns, nullptr);
  EXPECT_EQ(patterns, 2u);  // triangles
  // Same range and default as the stage's own.
  GParamSpec* p = g_object_class_find_property(G_OBJECT_GET_CLASS(bin), "min-score");
  ASSERT_NE(p, nullptr);
  EXPECT_FLOAT_EQ(G_PARAM_SPEC_FLOAT(p)->maximum, 1.f);
  gst_object_unref(bin);
}

TEST(LandingDetector, RunsOnVideotestsrcWithOneLineAFrame) {
  const std::string path = std::string(g_get_tmp_dir()) + "/vguide-bin-vts-" +
                           std::to_string(getpid()) + ".jsonl";
  GError* error = nullptr;
  GstElement* pipeline = gst_parse_launch(
      ("videotestsrc num-buffers=3 ! vglandingdetector ! vgdetectionsink location=" + path).c_str(),
      &error);
  ASSERT_EQ(error, nullptr);
  gst_element_set_state(pipeline, GST_STATE_PLAYING);
  GstBus* bus = gst_element_get_bus(pipeline);
  GstMessage* m = gst_bus_timed_pop_filtered(bus, 10 * GST_SECOND,
                                             GstMessageType(GST_MESSAGE_EOS | GST_MESSAGE_ERROR));
  ASSERT_NE(m, nullptr);
  EXPECT_EQ(GST_MESSAGE_TYPE(m), GST_MESSAGE_EOS);
  gst_message_unref(m);
  gst_object_unref(bus);
  gst_element_set_state(pipeline, GST_STATE_NULL);
  gst_object_unref(pipeline);
  std::ifstream f(path);
  int lines = 0;
  for (std::string line; std::getline(f, line);) ++lines;
  EXPECT_EQ(lines, 3);
  g_unlink(path.c_str());
}

TEST(Overlay, DrawsTheAnalysisInEveryFormatAndNothingWithoutLayers) {
  for (GstVideoFormat format : supported_formats()) {
    for (const char* layers : {"ellipses+lines+intersections+detections", ""}) {
      const std::string description =
          std::string("vglandingdetector ! vgoverlay layers=") + (*layers ? layers : "0");
      auto h = harness(description.c_str());
      const cv::Mat gray = default_scene(vg::Pattern::Triangles);
      GstVideoInfo info;
      gst_video_info_set_format(&info, format, guint(gray.cols), guint(gray.rows));
      BufferPtr in(make_buffer(gray, format));
      const std::vector<guint8> before = pixels(in.get(), info);
      gst_harness_set_src_caps_str(h.get(), caps_for(format, gray.cols, gray.rows).c_str());
      ASSERT_EQ(gst_harness_push(h.get(), gst_buffer_copy(in.get())), GST_FLOW_OK);
      BufferPtr out(gst_harness_pull(h.get()));
      const std::vector<guint8> after = pixels(out.get(), info);
      if (*layers)
        EXPECT_NE(after, before) << gst_video_format_to_string(format);
      else
        EXPECT_EQ(after, before) << gst_video_format_to_string(format);
    }
  }
}
