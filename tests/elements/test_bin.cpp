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

namespace {

// The detection sink's lines for `frames` frames of a pad moving across the
// view (both patterns, rings near and far), through
// `appsrc ! vglandingdetector <props> ! vgdetectionsink`; `queues` is how
// many queues the bin held in PLAYING.
std::vector<std::string> detect_moving_pad(const std::string& props, int frames, int& queues) {
  const std::string path = std::string(g_get_tmp_dir()) + "/vguide-bin-moving-" + std::to_string(getpid()) + ".jsonl";
  GError* error = nullptr;
  const std::string description =
      "appsrc name=src format=time caps=video/x-raw,format=GRAY8,width=320,height=240,framerate=30/1 ! "
      "vglandingdetector name=det " + props + " ! vgdetectionsink location=" + path;
  GstElement* pipeline = gst_parse_launch(description.c_str(), &error);
  EXPECT_EQ(error, nullptr);
  if (error) {
    g_clear_error(&error);
    return {};
  }
  GstElement* src = gst_bin_get_by_name(GST_BIN(pipeline), "src");
  GstElement* det = gst_bin_get_by_name(GST_BIN(pipeline), "det");
  EXPECT_NE(gst_element_set_state(pipeline, GST_STATE_PLAYING), GST_STATE_CHANGE_FAILURE);
  queues = 0;
  GstIterator* it = gst_bin_iterate_elements(GST_BIN(det));
  GValue item = G_VALUE_INIT;
  while (gst_iterator_next(it, &item) == GST_ITERATOR_OK) {
    auto* e = GST_ELEMENT(g_value_get_object(&item));
    if (g_str_equal(GST_OBJECT_NAME(gst_element_get_factory(e)), "queue")) ++queues;
    g_value_reset(&item);
  }
  g_value_unset(&item);
  gst_iterator_free(it);
  for (int i = 0; i < frames; ++i) {
    const vg::Pattern pattern = i % 2 ? vg::Pattern::Triangles : vg::Pattern::Cross;
    const int side = 60 + 8 * (i % 8);
    const cv::Point2f center(100.f + 7.f * float(i), 100.f + 3.f * float(i % 7));  // all in view
    GstBuffer* b = make_buffer(scene(pattern, {320, 240}, side, center), GST_VIDEO_FORMAT_GRAY8,
                               GstClockTime(i) * GST_SECOND / 30);
    GstFlowReturn ret;
    g_signal_emit_by_name(src, "push-buffer", b, &ret);
    gst_buffer_unref(b);
  }
  GstFlowReturn ret;
  g_signal_emit_by_name(src, "end-of-stream", &ret);
  GstBus* bus = gst_element_get_bus(pipeline);
  GstMessage* m = gst_bus_timed_pop_filtered(bus, 30 * GST_SECOND, GstMessageType(GST_MESSAGE_EOS | GST_MESSAGE_ERROR));
  EXPECT_NE(m, nullptr);
  if (m) {
    EXPECT_EQ(GST_MESSAGE_TYPE(m), GST_MESSAGE_EOS) << first_error(bus);
    gst_message_unref(m);
  }
  gst_object_unref(bus);
  gst_element_set_state(pipeline, GST_STATE_NULL);
  gst_object_unref(det);
  gst_object_unref(src);
  gst_object_unref(pipeline);
  std::ifstream f(path);
  std::vector<std::string> lines;
  for (std::string line; std::getline(f, line);) lines.push_back(line);
  g_unlink(path.c_str());
  return lines;
}

}  // namespace

TEST(LandingDetector, PipelinedFindsTheSamePadsInEveryFrameInOrder) {
  constexpr int kFrames = 18;
  int direct_queues = -1, piped_queues = -1;
  const auto direct = detect_moving_pad("", kFrames, direct_queues);
  const auto piped = detect_moving_pad("pipelined=true", kFrames, piped_queues);
  EXPECT_EQ(direct_queues, 0);
  EXPECT_EQ(piped_queues, 4);  // one between every two of the five stages
  ASSERT_EQ(direct.size(), size_t(kFrames));
  ASSERT_EQ(piped.size(), size_t(kFrames));
  int found = 0;
  for (int i = 0; i < kFrames; ++i) {
    // The same frame, in order, with the same detections to the digit.
    EXPECT_NE(piped[size_t(i)].find("\"frame\": " + std::to_string(i) + ","), std::string::npos) << piped[size_t(i)];
    EXPECT_EQ(direct[size_t(i)], piped[size_t(i)]) << "frame " << i;
    found += direct[size_t(i)].find(i % 2 ? "\"triangles\"" : "\"cross\"") != std::string::npos;
  }
  EXPECT_EQ(found, kFrames);  // and the pad in every one
  // The property goes back off, and the queues with it, on the next start.
  int again = -1;
  EXPECT_EQ(detect_moving_pad("pipelined=false", 2, again).size(), 2u);
  EXPECT_EQ(again, 0);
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
