#include "vgcommon.h"

#include "elements.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>

namespace vgst {
namespace {

// GLib keeps a pspec's blurb for the life of the process; intern it.
const char* blurb(const std::string& text) { return g_intern_string(text.c_str()); }

std::string number(double v) {
  char buf[G_ASCII_DTOSTR_BUF_SIZE];
  return g_ascii_formatd(buf, sizeof buf, "%g", v);
}

}  // namespace

GParamSpec* param_int(const char* name, const char* nick, const char* meaning, int min, int max,
                      int def) {
  const std::string b = std::string(meaning) + ". Range " + std::to_string(min) + " to " +
                        std::to_string(max) + ", default " + std::to_string(def) + ".";
  return g_param_spec_int(name, nick, blurb(b), min, max, def, VG_PARAM_FLAGS);
}

GParamSpec* param_double(const char* name, const char* nick, const char* meaning, double min,
                         double max, double def) {
  const std::string b = std::string(meaning) + ". Range " + number(min) + " to " + number(max) +
                        ", default " + number(def) + ".";
  return g_param_spec_double(name, nick, blurb(b), min, max, def, VG_PARAM_FLAGS);
}

GParamSpec* param_float(const char* name, const char* nick, const char* meaning, float min,
                        float max, float def) {
  const std::string b = std::string(meaning) + ". Range " + number(min) + " to " + number(max) +
                        ", default " + number(def) + ".";
  return g_param_spec_float(name, nick, blurb(b), min, max, def, VG_PARAM_FLAGS);
}

GParamSpec* param_boolean(const char* name, const char* nick, const char* meaning, bool def) {
  const std::string b = std::string(meaning) + ". Default " + (def ? "true" : "false") + ".";
  return g_param_spec_boolean(name, nick, blurb(b), def, VG_PARAM_FLAGS);
}

GParamSpec* param_enum(const char* name, const char* nick, const char* meaning, GType type,
                       int def) {
  auto* klass = static_cast<GEnumClass*>(g_type_class_ref(type));
  std::string b = std::string(meaning) + ". One of";
  for (guint i = 0; i < klass->n_values; ++i)
    b += std::string(i ? ", " : " ") + klass->values[i].value_nick;
  const GEnumValue* d = g_enum_get_value(klass, def);
  b += std::string("; default ") + (d ? d->value_nick : "?") + ".";
  g_type_class_unref(klass);
  return g_param_spec_enum(name, nick, blurb(b), type, def, VG_PARAM_FLAGS);
}

GParamSpec* param_flags(const char* name, const char* nick, const char* meaning, GType type,
                        guint def) {
  auto* klass = static_cast<GFlagsClass*>(g_type_class_ref(type));
  std::string b = std::string(meaning) + ". Any of";
  std::string d;
  for (guint i = 0; i < klass->n_values; ++i) {
    b += std::string(i ? ", " : " ") + klass->values[i].value_nick;
    if ((def & klass->values[i].value) == klass->values[i].value)
      d += (d.empty() ? "" : "+") + std::string(klass->values[i].value_nick);
  }
  b += "; default " + (d.empty() ? std::string("none") : d) + ".";
  g_type_class_unref(klass);
  return g_param_spec_flags(name, nick, blurb(b), type, def, VG_PARAM_FLAGS);
}

vg::FrameView frame_view(const GstVideoFrame* frame) {
  vg::FrameView v;
  switch (GST_VIDEO_FRAME_FORMAT(frame)) {
    case GST_VIDEO_FORMAT_GRAY8: v.layout = vg::PixelLayout::Gray8; break;
    case GST_VIDEO_FORMAT_I420: v.layout = vg::PixelLayout::I420; break;
    case GST_VIDEO_FORMAT_NV12: v.layout = vg::PixelLayout::NV12; break;
    case GST_VIDEO_FORMAT_RGB: v.layout = vg::PixelLayout::RGB; break;
    case GST_VIDEO_FORMAT_BGR: v.layout = vg::PixelLayout::BGR; break;
    case GST_VIDEO_FORMAT_RGBA: v.layout = vg::PixelLayout::RGBA; break;
    case GST_VIDEO_FORMAT_BGRA: v.layout = vg::PixelLayout::BGRA; break;
    case GST_VIDEO_FORMAT_RGBx: v.layout = vg::PixelLayout::RGBx; break;
    case GST_VIDEO_FORMAT_BGRx: v.layout = vg::PixelLayout::BGRx; break;
    default: g_assert_not_reached();  // the pad templates take no other format
  }
  v.width = GST_VIDEO_FRAME_WIDTH(frame);
  v.height = GST_VIDEO_FRAME_HEIGHT(frame);
  for (guint p = 0; p < GST_VIDEO_FRAME_N_PLANES(frame) && p < 3; ++p) {
    v.planes[p] = static_cast<const uint8_t*>(GST_VIDEO_FRAME_PLANE_DATA(frame, p));
    v.strides[p] = GST_VIDEO_FRAME_PLANE_STRIDE(frame, p);
  }
  return v;
}

bool MaskView::load(const VgAnalysisMeta* meta, cv::Size frame) {
  GstBuffer* mask = nullptr;
  gint w = 0, h = 0, stride = 0;
  if (!vg_analysis_meta_get_mask(meta, &mask, &w, &h, &stride, nullptr, nullptr)) return false;
  buffer_ = gst_buffer_ref(mask);
  mapped_ = gst_buffer_map(buffer_, &info_, GST_MAP_READ);
  if (!mapped_) return false;
  cv::Mat own(h, w, CV_8UC1, info_.data, size_t(stride));
  if (own.size() == frame)
    mat_ = own;
  else
    cv::resize(own, mat_, frame, 0, 0, cv::INTER_NEAREST);
  return true;
}

MaskView::~MaskView() {
  if (mapped_) gst_buffer_unmap(buffer_, &info_);
  if (buffer_) gst_buffer_unref(buffer_);
}

void install_binarize_properties(GObjectClass* klass, guint first_id, int max_blur, const char* method_note) {
  static constexpr vg::BinarizeParams d{};
  const std::string method_blurb = std::string("How the threshold is chosen") + (method_note ? method_note : "");
  GParamSpec* specs[kBinarizePropertyCount] = {
      param_int("blur-size", "Blur size",
                "Side in px of the Gaussian kernel applied before the threshold "
                "(an even size is rounded up to odd; 0 or 1 = no blur)",
                0, max_blur, d.blur_size),
      param_double("blur-sigma", "Blur sigma",
                   "Standard deviation in px of the blur (0 = derived from blur-size, as OpenCV does)", 0.0, 32.0,
                   d.blur_sigma),
      param_enum("method", "Method", method_blurb.c_str(), GST_TYPE_VG_THRESHOLD_METHOD, int(d.method)),
      param_int("threshold", "Threshold", "Gray level for method=fixed: darker pixels are ink", 0, 255,
                d.fixed_threshold),
      param_int("adaptive-block", "Adaptive block",
                "Side in px of the neighbourhood for method=adaptive (an even size is rounded up to odd)", 3, 255,
                d.adaptive_block),
      param_double("adaptive-c", "Adaptive C",
                   "For method=adaptive: a pixel is ink when darker than its neighbourhood's mean by at least "
                   "this many gray levels (at least 1; more on a textured frame, see adaptive-noise-factor)",
                   0.0, 255.0, d.adaptive_c),
      param_double("adaptive-noise-factor", "Adaptive noise factor",
                   "For method=adaptive: the offset below the mean grows to this many times the frame's median "
                   "|pixel - local mean| when that is more than adaptive-c, so a grainy ground (asphalt, grass) "
                   "stays out of the mask (0 = adaptive-c alone)",
                   0.0, 20.0, d.adaptive_noise_factor),
      param_double("adaptive-max-offset", "Adaptive maximum offset",
                   "For method=adaptive: the grain-scaled offset is at most this many gray levels (a frame or a "
                   "search region filled by the pad has large deviations from the mean that are no grain)",
                   1.0, 255.0, d.adaptive_max_offset),
      param_boolean("invert", "Invert", "Light ink on a dark pad: the light pixels are the pattern", d.invert),
  };
  for (guint k = 0; k < kBinarizePropertyCount; ++k) g_object_class_install_property(klass, first_id + k, specs[k]);
}

bool set_binarize_property(vg::BinarizeParams& p, guint first_id, guint id, const GValue* value) {
  if (id < first_id || id >= first_id + kBinarizePropertyCount) return false;
  switch (id - first_id) {
    case 0: p.blur_size = g_value_get_int(value); break;
    case 1: p.blur_sigma = g_value_get_double(value); break;
    case 2: p.method = vg::ThresholdMethod(g_value_get_enum(value)); break;
    case 3: p.fixed_threshold = g_value_get_int(value); break;
    case 4: p.adaptive_block = g_value_get_int(value); break;
    case 5: p.adaptive_c = g_value_get_double(value); break;
    case 6: p.adaptive_noise_factor = g_value_get_double(value); break;
    case 7: p.adaptive_max_offset = g_value_get_double(value); break;
    case 8: p.invert = g_value_get_boolean(value); break;
  }
  return true;
}

bool get_binarize_property(const vg::BinarizeParams& p, guint first_id, guint id, GValue* value) {
  if (id < first_id || id >= first_id + kBinarizePropertyCount) return false;
  switch (id - first_id) {
    case 0: g_value_set_int(value, p.blur_size); break;
    case 1: g_value_set_double(value, p.blur_sigma); break;
    case 2: g_value_set_enum(value, int(p.method)); break;
    case 3: g_value_set_int(value, p.fixed_threshold); break;
    case 4: g_value_set_int(value, p.adaptive_block); break;
    case 5: g_value_set_double(value, p.adaptive_c); break;
    case 6: g_value_set_double(value, p.adaptive_noise_factor); break;
    case 7: g_value_set_double(value, p.adaptive_max_offset); break;
    case 8: g_value_set_boolean(value, p.invert); break;
  }
  return true;
}

}  // namespace vgst
