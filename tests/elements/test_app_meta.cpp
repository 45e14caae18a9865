// What an application does: run the plugin's pipeline and read the
// detections from an appsink with nothing but the vguide-meta-1.0 API (this
// test links libvguide-meta, GStreamer and gstapp; not the plugin).
#include <gst/app/gstappsink.h>
#include <gst/app/gstappsrc.h>
#include <gst/gst.h>
#include <gtest/gtest.h>
#include <vguide/vgmeta.h>

#include "render/pattern_render.h"

#include <opencv2/core.hpp>

TEST(AppReadsDetections, FromAnAppsinkWithTheMetaLibraryOnly) {
  gst_init(nullptr, nullptr);
  // The pattern on a white 320x240 frame, the field 200 px wide in the middle.
  cv::Mat frame(240, 320, CV_8UC1, cv::Scalar(255));
  vg::media::render_pattern(vg::Pattern::Triangles, 200).copyTo(frame(cv::Rect(60, 20, 200, 200)));

  GError* error = nullptr;
  GstElement* pipeline = gst_parse_launch(
      "appsrc name=src format=time caps=video/x-raw,format=GRAY8,width=320,height=240,"
      "framerate=30/1 ! vglandingdetector ! videoconvert ! video/x-raw,format=RGB ! "
      "appsink name=out sync=false",
      &error);
  ASSERT_EQ(error, nullptr) << error->message;
  GstElement* src = gst_bin_get_by_name(GST_BIN(pipeline), "src");
  GstElement* sink = gst_bin_get_by_name(GST_BIN(pipeline), "out");
  ASSERT_NE(gst_element_set_state(pipeline, GST_STATE_PLAYING), GST_STATE_CHANGE_FAILURE);

  GstBuffer* buffer = gst_buffer_new_memdup(frame.data, frame.total());
  GST_BUFFER_PTS(buffer) = 0;
  ASSERT_EQ(gst_app_src_push_buffer(GST_APP_SRC(src), buffer), GST_FLOW_OK);
  gst_app_src_end_of_stream(GST_APP_SRC(src));

  GstSample* sample = gst_app_sink_try_pull_sample(GST_APP_SINK(sink), 10 * GST_SECOND);
  ASSERT_NE(sample, nullptr);
  const VgAnalysisMeta* meta = gst_buffer_get_vg_analysis_meta(gst_sample_get_buffer(sample));
  ASSERT_NE(meta, nullptr);
  guint n = 0;
  const VgDetection* detections = vg_analysis_meta_get_detections(meta, &n);
  ASSERT_EQ(n, 1u);
  EXPECT_STREQ(vg_pattern_to_string(detections[0].pattern), "triangles");
  EXPECT_NEAR(detections[0].x, 160.0, 1.5);
  EXPECT_NEAR(detections[0].y, 120.0, 1.5);
  ASSERT_TRUE(detections[0].has_heading);
  const VgEllipse* ring = vg_analysis_meta_find_ellipse(meta, detections[0].parent);
  ASSERT_NE(ring, nullptr);
  EXPECT_NEAR(ring->cx, detections[0].x, 2.0);

  gst_sample_unref(sample);
  gst_element_set_state(pipeline, GST_STATE_NULL);
  gst_object_unref(src);
  gst_object_unref(sink);
  gst_object_unref(pipeline);
}
