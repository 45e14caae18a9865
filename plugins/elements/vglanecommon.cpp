#include "vglanecommon.h"

#include "vgcommon.h"

#include <opencv2/imgproc.hpp>

#include <string>

namespace vgst {

cv::Mat
frame_bgr (GstVideoFrame * frame, cv::Mat & storage)
{
  const vg::FrameView v = frame_view (frame);
  auto plane = [&](int p, int rows, int cols, int type) {
    return cv::Mat (rows, cols, type, const_cast < uint8_t * >(v.planes[p]), size_t (v.strides[p]));
  };
  switch (GST_VIDEO_FRAME_FORMAT (frame)) {
    case GST_VIDEO_FORMAT_BGR:
      /* Not through `storage`: it would keep pointing into this frame. */
      return plane (0, v.height, v.width, CV_8UC3);
    case GST_VIDEO_FORMAT_RGB:
      cv::cvtColor (plane (0, v.height, v.width, CV_8UC3), storage, cv::COLOR_RGB2BGR);
      break;
    case GST_VIDEO_FORMAT_BGRA:
    case GST_VIDEO_FORMAT_BGRx:
      cv::cvtColor (plane (0, v.height, v.width, CV_8UC4), storage, cv::COLOR_BGRA2BGR);
      break;
    case GST_VIDEO_FORMAT_RGBA:
    case GST_VIDEO_FORMAT_RGBx:
      cv::cvtColor (plane (0, v.height, v.width, CV_8UC4), storage, cv::COLOR_RGBA2BGR);
      break;
    case GST_VIDEO_FORMAT_I420: {
      /* Planes with their own strides: gathered into one I420 block. */
      cv::Mat yuv (v.height * 3 / 2, v.width, CV_8U);
      plane (0, v.height, v.width, CV_8U).copyTo (yuv.rowRange (0, v.height));
      const int cw = v.width / 2, ch = v.height / 2;
      cv::Mat u = plane (1, ch, cw, CV_8U), w = plane (2, ch, cw, CV_8U);
      cv::Mat chroma = yuv.rowRange (v.height, v.height + v.height / 2);
      u.clone ().reshape (1, 1).copyTo (chroma.reshape (1, 1).colRange (0, cw * ch));
      w.clone ().reshape (1, 1).copyTo (chroma.reshape (1, 1).colRange (cw * ch, 2 * cw * ch));
      cv::cvtColor (yuv, storage, cv::COLOR_YUV2BGR_I420);
      break;
    }
    case GST_VIDEO_FORMAT_NV12:
      cv::cvtColorTwoPlane (plane (0, v.height, v.width, CV_8U),
          plane (1, v.height / 2, v.width / 2, CV_8UC2), storage, cv::COLOR_YUV2BGR_NV12);
      break;
    default:                   /* GRAY8 */
      cv::cvtColor (plane (0, v.height, v.width, CV_8U), storage, cv::COLOR_GRAY2BGR);
      break;
  }
  return storage;
}

}  // namespace vgst

namespace vgst {

namespace {

struct LaneMaskProperty {
  const char* name;
  const char* nick;
  const char* meaning;
  int max;
  int vg::LaneMaskOptions::*field;
};

const LaneMaskProperty kLaneMaskProperties[kLaneMaskPropertyCount] = {
    {"white-s-max", "White S max", "White paint has HSV saturation at most this", 255,
     &vg::LaneMaskOptions::white_s_max},
    {"white-v-min", "White V min", "White paint has HSV value at least this", 255,
     &vg::LaneMaskOptions::white_v_min},
    {"yellow-h-min", "Yellow H min", "Yellow paint has HSV hue at least this (OpenCV's 0..180)", 180,
     &vg::LaneMaskOptions::yellow_h_min},
    {"yellow-h-max", "Yellow H max", "Yellow paint has HSV hue at most this (OpenCV's 0..180)", 180,
     &vg::LaneMaskOptions::yellow_h_max},
    {"yellow-s-min", "Yellow S min", "Yellow paint has HSV saturation at least this", 255,
     &vg::LaneMaskOptions::yellow_s_min},
    {"yellow-v-min", "Yellow V min", "Yellow paint has HSV value at least this", 255,
     &vg::LaneMaskOptions::yellow_v_min},
    {"gradient-min", "Gradient min",
     "Also paint: pixels whose horizontal gradient of V (Sobel 3x3) is at least this (faint, worn "
     "paint); 0 = colour only",
     2040, &vg::LaneMaskOptions::gradient_min},
};

}  // namespace

void install_lane_mask_properties(GObjectClass* klass, guint first_id, const char* condition) {
  static const vg::LaneMaskOptions defaults{};
  for (guint i = 0; i < kLaneMaskPropertyCount; ++i) {
    const LaneMaskProperty& p = kLaneMaskProperties[i];
    const std::string meaning = std::string(condition) + p.meaning;  // param_int interns it
    g_object_class_install_property(klass, first_id + i,
                                    param_int(p.name, p.nick, meaning.c_str(), 0, p.max, defaults.*p.field));
  }
}

bool set_lane_mask_property(vg::LaneMaskOptions& options, guint first_id, guint id, const GValue* value) {
  if (id < first_id || id >= first_id + kLaneMaskPropertyCount) return false;
  options.*kLaneMaskProperties[id - first_id].field = g_value_get_int(value);
  return true;
}

bool get_lane_mask_property(const vg::LaneMaskOptions& options, guint first_id, guint id, GValue* value) {
  if (id < first_id || id >= first_id + kLaneMaskPropertyCount) return false;
  g_value_set_int(value, options.*kLaneMaskProperties[id - first_id].field);
  return true;
}

}  // namespace vgst
