// What the vguide elements share: the formats they take, the frame as the
// vision code sees it, the analysis meta as vision types, RAII for GStreamer
// handles, and property specs whose blurbs state range and default.
#pragma once

#include <gst/gst.h>
#include <gst/video/video.h>
#include <vguide/vgmeta.h>

#include "vision/binarize.h"
#include "vision/line_joiner.h"
#include "vision/types.h"

#include <string>
#include <vector>

#define VG_VIDEO_FORMATS "{ GRAY8, I420, NV12, RGB, BGR, RGBA, BGRA, RGBx, BGRx }"
#define VG_VIDEO_FORMATS_TEXT "GRAY8, I420, NV12, RGB, BGR, RGBA, BGRA, RGBx, BGRx"
#define VG_VIDEO_CAPS GST_VIDEO_CAPS_MAKE (VG_VIDEO_FORMATS)

// Smaller frames hold no pattern the stages could find, and several OpenCV
// steps (blur, Hough) misbehave on them.
constexpr int kVgMinFrameSide = 16;

// Flags for the properties: settings are read under the object lock once per
// frame, so they may change while playing.
#define VG_PARAM_FLAGS                                                     \
  GParamFlags (G_PARAM_READWRITE | G_PARAM_STATIC_NAME | G_PARAM_STATIC_NICK | \
      GST_PARAM_MUTABLE_PLAYING)

namespace vgst {

// The binarize stage's parameters (vision/binarize.h) as properties, shared
// by vgbinarize and vgcudabinarize: blur-size, blur-sigma, method, threshold,
// adaptive-block, adaptive-c, adaptive-noise-factor, adaptive-max-offset,
// invert, with the ids first_id .. first_id + kBinarizePropertyCount - 1.
// `max_blur` is the widest blur the element takes; `method_note` (or null)
// is added to the method's blurb.
constexpr guint kBinarizePropertyCount = 9;
void install_binarize_properties(GObjectClass* klass, guint first_id, int max_blur, const char* method_note);
// False when `id` is not one of them.
bool set_binarize_property(vg::BinarizeParams& params, guint first_id, guint id, const GValue* value);
bool get_binarize_property(const vg::BinarizeParams& params, guint first_id, guint id, GValue* value);


// Property specs with the range and default appended to the meaning, so the
// blurb (what gst-inspect shows) cannot drift from the numbers.
GParamSpec* param_int(const char* name, const char* nick, const char* meaning, int min, int max,
                      int def);
GParamSpec* param_double(const char* name, const char* nick, const char* meaning, double min,
                         double max, double def);
GParamSpec* param_float(const char* name, const char* nick, const char* meaning, float min,
                        float max, float def);
GParamSpec* param_boolean(const char* name, const char* nick, const char* meaning, bool def);
GParamSpec* param_enum(const char* name, const char* nick, const char* meaning, GType type,
                       int def);
GParamSpec* param_flags(const char* name, const char* nick, const char* meaning, GType type,
                        guint def);

// The frame's planes as the vision code takes them.
vg::FrameView frame_view(const GstVideoFrame* frame);

// A mapped GstBuffer, unmapped when it goes out of scope.
class BufferMap {
 public:
  BufferMap(GstBuffer* buffer, GstMapFlags flags) : buffer_(buffer) {
    ok_ = gst_buffer_map(buffer, &info_, flags);
  }
  ~BufferMap() {
    if (ok_) gst_buffer_unmap(buffer_, &info_);
  }
  BufferMap(const BufferMap&) = delete;
  BufferMap& operator=(const BufferMap&) = delete;
  bool ok() const { return ok_; }
  guint8* data() const { return info_.data; }
  gsize size() const { return info_.size; }

 private:
  GstBuffer* buffer_;
  GstMapInfo info_{};
  bool ok_ = false;
};

// The meta's mask in the pixels of a frame of `frame` size: the mask's
// memory itself when it was made at that size (the usual case), a
// nearest-neighbour resize otherwise (the frame was rescaled after binarize).
class MaskView {
 public:
  MaskView() = default;
  MaskView(const MaskView&) = delete;
  MaskView& operator=(const MaskView&) = delete;
  ~MaskView();
  // False when the meta has no mask or it cannot be read.
  bool load(const VgAnalysisMeta* meta, cv::Size frame);
  const cv::Mat& mat() const { return mat_; }

 private:
  GstBuffer* buffer_ = nullptr;
  GstMapInfo info_{};
  bool mapped_ = false;
  cv::Mat mat_;
};

// The analysis as vision types. Region indices (Segment::region, ...) index
// `ellipses`; the *_ids vectors give each entry's id in the meta.
struct Analysis {
  std::vector<vg::Ellipse> ellipses;
  std::vector<gint> ellipse_ids;
  std::vector<vg::Segment> segments;
  std::vector<vg::JoinedLine> lines;
  std::vector<gint> line_ids;
  std::vector<vg::Intersection> intersections;
  std::vector<gint> intersection_ids;

  // The meta id of a region index (VG_ID_NONE for the frame), and back.
  gint region_id(int region) const;
  int region_index(gint id) const;
};

Analysis read_analysis(const VgAnalysisMeta* meta);
// The ellipses alone (and their ids), as read_analysis reads them; this
// leaves pending lines pending (vg_analysis_meta_set_pending).
void read_ellipses(const VgAnalysisMeta* meta, std::vector<vg::Ellipse>& ellipses, std::vector<gint>* ids = nullptr);

// Adds what a stage found, with parents as meta ids; returns the new ids.
std::vector<gint> add_ellipses(VgAnalysisMeta* meta, const std::vector<vg::Ellipse>& ellipses);
void add_segments(VgAnalysisMeta* meta, const Analysis& upstream,
                  const std::vector<vg::Segment>& segments);
void add_joined(VgAnalysisMeta* meta, const Analysis& upstream, const vg::JoinResult& joined);

}  // namespace vgst
