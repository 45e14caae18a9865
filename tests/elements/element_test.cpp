#include "element_test.h"

#include "render/pattern_render.h"

#include <opencv2/imgproc.hpp>

namespace vgtest {
namespace {

class GstEnvironment : public ::testing::Environment {
 public:
  void SetUp() override { gst_init(nullptr, nullptr); }
};
const auto* const kEnvironment = ::testing::AddGlobalTestEnvironment(new GstEnvironment);

}  // namespace

cv::Mat scene(vg::Pattern pattern, cv::Size frame, int side, cv::Point2f center) {
  cv::Mat out(frame, CV_8UC1, cv::Scalar(255));
  const cv::Mat field = vg::media::render_pattern(pattern, side);
  // The field's centre is at (side/2, side/2) of its own pixels.
  const cv::Point origin(int(std::lround(center.x - side / 2.0)),
                         int(std::lround(center.y - side / 2.0)));
  const cv::Rect dst = cv::Rect(origin, field.size()) & cv::Rect(cv::Point(), frame);
  field(cv::Rect(dst.tl() - origin, dst.size())).copyTo(out(dst));
  return out;
}

cv::Mat default_scene(vg::Pattern pattern) {
  return scene(pattern, {320, 240}, 200, {160, 120});
}

const std::vector<GstVideoFormat>& supported_formats() {
  static const std::vector<GstVideoFormat> formats = {
      GST_VIDEO_FORMAT_GRAY8, GST_VIDEO_FORMAT_I420, GST_VIDEO_FORMAT_NV12,
      GST_VIDEO_FORMAT_RGB,   GST_VIDEO_FORMAT_BGR,  GST_VIDEO_FORMAT_RGBA,
      GST_VIDEO_FORMAT_BGRA,  GST_VIDEO_FORMAT_RGBx, GST_VIDEO_FORMAT_BGRx};
  return formats;
}

std::string caps_for(GstVideoFormat format, int width, int height) {
  return std::string("video/x-raw,format=") + gst_video_format_to_string(format) +
         ",width=" + std::to_string(width) + ",height=" + std::to_string(height) +
         ",framerate=30/1";
}

GstBuffer* make_buffer(const cv::Mat& gray, GstVideoFormat format, GstClockTime pts) {
  GstVideoInfo info;
  gst_video_info_set_format(&info, format, guint(gray.cols), guint(gray.rows));
  GstBuffer* buffer = gst_buffer_new_allocate(nullptr, info.size, nullptr);
  GstVideoFrame frame;
  EXPECT_TRUE(gst_video_frame_map(&frame, &info, buffer, GST_MAP_WRITE));
  const int n_planes = int(GST_VIDEO_FRAME_N_PLANES(&frame));
  auto plane = [&](int p, int type) {
    return cv::Mat(GST_VIDEO_FRAME_COMP_HEIGHT(&frame, p == 0 ? 0 : 1),
                   GST_VIDEO_FRAME_COMP_WIDTH(&frame, p == 0 ? 0 : 1), type,
                   GST_VIDEO_FRAME_PLANE_DATA(&frame, p),
                   size_t(GST_VIDEO_FRAME_PLANE_STRIDE(&frame, p)));
  };
  if (GST_VIDEO_INFO_IS_YUV(&info) || GST_VIDEO_INFO_IS_GRAY(&info)) {
    gray.copyTo(plane(0, CV_8UC1));
    for (int p = 1; p < n_planes; ++p) plane(p, CV_8UC1).setTo(128);
    if (format == GST_VIDEO_FORMAT_NV12) plane(1, CV_8UC2).setTo(cv::Scalar(128, 128));
  } else {
    const int channels = int(GST_VIDEO_INFO_COMP_PSTRIDE(&info, 0));
    cv::Mat packed;
    cv::cvtColor(gray, packed, channels == 3 ? cv::COLOR_GRAY2BGR : cv::COLOR_GRAY2BGRA);
    packed.copyTo(cv::Mat(gray.rows, gray.cols, channels == 3 ? CV_8UC3 : CV_8UC4,
                          GST_VIDEO_FRAME_PLANE_DATA(&frame, 0),
                          size_t(GST_VIDEO_FRAME_PLANE_STRIDE(&frame, 0))));
  }
  gst_video_frame_unmap(&frame);
  GST_BUFFER_PTS(buffer) = pts;
  GST_BUFFER_DURATION(buffer) = GST_SECOND / 30;
  return buffer;
}

Harness harness(const char* description) {
  GstHarness* h = std::string(description).find(' ') == std::string::npos
                      ? gst_harness_new(description)
                      : gst_harness_new_parse(description);
  GstBus* bus = gst_bus_new();
  gst_element_set_bus(h->element, bus);
  gst_object_unref(bus);
  return Harness(h);
}

GstBus* bus_of(GstHarness* h) {
  GstBus* bus = gst_element_get_bus(h->element);
  gst_object_unref(bus);  // the element keeps it
  return bus;
}

std::string first_error(GstBus* bus) {
  std::string text;
  while (GstMessage* m = gst_bus_pop_filtered(bus, GST_MESSAGE_ERROR)) {
    if (text.empty()) {
      GError* err = nullptr;
      gchar* debug = nullptr;
      gst_message_parse_error(m, &err, &debug);
      text = std::string(GST_OBJECT_NAME(GST_MESSAGE_SRC(m))) + ": " + err->message + " (" +
             (debug ? debug : "") + ")";
      g_clear_error(&err);
      g_free(debug);
    }
    gst_message_unref(m);
  }
  return text;
}

std::string warnings(GstBus* bus) {
  std::string text;
  while (GstMessage* m = gst_bus_pop_filtered(bus, GST_MESSAGE_WARNING)) {
    GError* err = nullptr;
    gst_message_parse_warning(m, &err, nullptr);
    text += std::string(err->message) + "\n";
    g_clear_error(&err);
    gst_message_unref(m);
  }
  return text;
}

std::vector<guint8> pixels(GstBuffer* buffer, const GstVideoInfo& info) {
  std::vector<guint8> out;
  GstVideoFrame frame;
  GstVideoInfo copy = info;
  if (!gst_video_frame_map(&frame, &copy, buffer, GST_MAP_READ)) return out;
  for (guint p = 0; p < GST_VIDEO_FRAME_N_PLANES(&frame); ++p) {
    const guint8* data = static_cast<const guint8*>(GST_VIDEO_FRAME_PLANE_DATA(&frame, p));
    const int stride = GST_VIDEO_FRAME_PLANE_STRIDE(&frame, p);
    const guint comp = p == 0 ? 0 : 1;
    const int rows = GST_VIDEO_FRAME_COMP_HEIGHT(&frame, comp);
    const int row_bytes = GST_VIDEO_FRAME_COMP_WIDTH(&frame, comp) *
                          GST_VIDEO_FRAME_COMP_PSTRIDE(&frame, comp);
    for (int y = 0; y < rows; ++y) out.insert(out.end(), data + y * stride, data + y * stride + row_bytes);
  }
  gst_video_frame_unmap(&frame);
  return out;
}

}  // namespace vgtest
