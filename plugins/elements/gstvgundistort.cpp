// vgundistort: removes the lens distortion of a calibrated camera (a file
// written by `vguide calibrate`, OpenCV's FileStorage format) from each
// frame, in place, so that the straight lane lines of the road stay straight.
#include "elements.h"
#include "gstvganalyzer.h"
#include "vgcommon.h"

#include "vision/calibration.h"

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include <map>
#include <memory>
#include <new>
#include <string>
#include <utility>

GST_DEBUG_CATEGORY_STATIC (gst_vg_undistort_debug);
#define GST_CAT_DEFAULT gst_vg_undistort_debug

#define GST_TYPE_VG_UNDISTORT (gst_vg_undistort_get_type ())
G_DECLARE_FINAL_TYPE (GstVgUndistort, gst_vg_undistort, GST, VG_UNDISTORT, GstVgAnalyzer)

#define DEFAULT_CALIBRATION ""

enum {
  PROP_0,
  PROP_CALIBRATION,
};

/* The remap tables of one plane size, built in set_info. */
struct PlaneMaps {
  cv::Mat map1, map2;
};

struct UndistortState {
  vg::CameraCalibration calibration;
  std::map<std::pair<int, int>, PlaneMaps> maps;  /* by plane width, height */
  cv::Mat scratch;
};

struct _GstVgUndistort {
  GstVgAnalyzer parent;

  std::string calibration_path;  /* under the object lock */
  UndistortState *state;
};

G_DEFINE_TYPE_WITH_CODE (GstVgUndistort, gst_vg_undistort, GST_TYPE_VG_ANALYZER,
    GST_DEBUG_CATEGORY_INIT (gst_vg_undistort_debug, "vgundistort", 0,
        "vguide lens undistortion"));
GST_ELEMENT_REGISTER_DEFINE (vgundistort, "vgundistort", GST_RANK_NONE, GST_TYPE_VG_UNDISTORT);

static void
gst_vg_undistort_set_property (GObject * object, guint prop_id, const GValue * value,
    GParamSpec * pspec)
{
  auto *self = GST_VG_UNDISTORT (object);
  GST_OBJECT_LOCK (self);
  switch (prop_id) {
    case PROP_CALIBRATION:
      self->calibration_path = g_value_get_string (value) ? g_value_get_string (value) : "";
      break;
    default:
      G_OBJECT_WARN_INVALID_PROPERTY_ID (object, prop_id, pspec);
      break;
  }
  GST_OBJECT_UNLOCK (self);
}

static void
gst_vg_undistort_get_property (GObject * object, guint prop_id, GValue * value,
    GParamSpec * pspec)
{
  auto *self = GST_VG_UNDISTORT (object);
  GST_OBJECT_LOCK (self);
  switch (prop_id) {
    case PROP_CALIBRATION:
      g_value_set_string (value, self->calibration_path.c_str ());
      break;
    default:
      G_OBJECT_WARN_INVALID_PROPERTY_ID (object, prop_id, pspec);
      break;
  }
  GST_OBJECT_UNLOCK (self);
}

static void
gst_vg_undistort_finalize (GObject * object)
{
  auto *self = GST_VG_UNDISTORT (object);
  using std::string;
  self->calibration_path.~string ();
  G_OBJECT_CLASS (gst_vg_undistort_parent_class)->finalize (object);
}

static gboolean
gst_vg_undistort_start (GstBaseTransform * trans)
{
  auto *self = GST_VG_UNDISTORT (trans);
  GST_OBJECT_LOCK (self);
  const std::string path = self->calibration_path;
  GST_OBJECT_UNLOCK (self);
  if (path.empty ()) {
    GST_ELEMENT_ERROR (self, RESOURCE, NOT_FOUND,
        ("%s: set calibration to a camera file (write one with 'vguide calibrate')",
            GST_ELEMENT_NAME (self)), (nullptr));
    return FALSE;
  }
  auto state = std::make_unique<UndistortState> ();
  std::string error;
  if (!vg::read_calibration (path, state->calibration, &error)) {
    GST_ELEMENT_ERROR (self, RESOURCE, OPEN_READ, ("%s: calibration: %s",
            GST_ELEMENT_NAME (self), error.c_str ()), (nullptr));
    return FALSE;
  }
  self->state = state.release ();
  return TRUE;
}

static gboolean
gst_vg_undistort_stop (GstBaseTransform * trans)
{
  auto *self = GST_VG_UNDISTORT (trans);
  delete self->state;
  self->state = nullptr;
  return TRUE;
}

/* The tables for each plane of the new size; the intrinsics follow the
 * frame's size when it is not the calibration photos' size. */
static gboolean
gst_vg_undistort_set_info (GstVideoFilter * filter, GstCaps * in_caps, GstVideoInfo * in_info,
    GstCaps * out_caps, GstVideoInfo * out_info)
{
  auto *self = GST_VG_UNDISTORT (filter);
  auto *parent = GST_VIDEO_FILTER_CLASS (gst_vg_undistort_parent_class);
  if (parent->set_info && !parent->set_info (filter, in_caps, in_info, out_caps, out_info))
    return FALSE;
  if (!self->state)
    return FALSE;
  const vg::CameraCalibration & calibration = self->state->calibration;
  const cv::Size frame (GST_VIDEO_INFO_WIDTH (in_info), GST_VIDEO_INFO_HEIGHT (in_info));
  const double photo_aspect = double (calibration.image_size.width) / calibration.image_size.height;
  if (std::abs (double (frame.width) / frame.height - photo_aspect) > 0.01)
    GST_ELEMENT_WARNING (self, STREAM, FORMAT,
        ("%s: frames of %dx%d have another shape than the calibration photos (%dx%d): "
            "the correction is approximate", GST_ELEMENT_NAME (self), frame.width, frame.height,
            calibration.image_size.width, calibration.image_size.height), (nullptr));
  self->state->maps.clear ();
  for (guint p = 0; p < GST_VIDEO_INFO_N_PLANES (in_info); ++p) {
    const cv::Size plane (GST_VIDEO_INFO_COMP_WIDTH (in_info, p),
        GST_VIDEO_INFO_COMP_HEIGHT (in_info, p));
    const auto key = std::make_pair (plane.width, plane.height);
    if (self->state->maps.count (key))
      continue;
    const cv::Mat k = vg::camera_matrix_for_size (calibration, plane);
    PlaneMaps & maps = self->state->maps[key];
    cv::initUndistortRectifyMap (k, calibration.distortion_coefficients, cv::noArray (), k, plane,
        CV_16SC2, maps.map1, maps.map2);
  }
  return TRUE;
}

static GstFlowReturn
gst_vg_undistort_analyze (GstVgAnalyzer * analyzer, GstVideoFrame * frame, VgAnalysisMeta *)
{
  auto *self = GST_VG_UNDISTORT (analyzer);
  UndistortState & state = *self->state;
  for (guint p = 0; p < GST_VIDEO_FRAME_N_PLANES (frame); ++p) {
    const int w = GST_VIDEO_FRAME_COMP_WIDTH (frame, p), h = GST_VIDEO_FRAME_COMP_HEIGHT (frame, p);
    const int bytes = GST_VIDEO_FRAME_COMP_PSTRIDE (frame, p);
    const auto found = state.maps.find ({w, h});
    if (found == state.maps.end ())
      continue;
    cv::Mat plane (h, w, CV_MAKETYPE (CV_8U, bytes), GST_VIDEO_FRAME_PLANE_DATA (frame, p),
        size_t (GST_VIDEO_FRAME_PLANE_STRIDE (frame, p)));
    plane.copyTo (state.scratch);  /* remap cannot work in place */
    cv::remap (state.scratch, plane, found->second.map1, found->second.map2, cv::INTER_LINEAR,
        cv::BORDER_CONSTANT, p == 0 || GST_VIDEO_FRAME_N_PLANES (frame) == 1 ? cv::Scalar::all (0)
        : cv::Scalar::all (128));
  }
  return GST_FLOW_OK;
}

static void
gst_vg_undistort_class_init (GstVgUndistortClass * klass)
{
  auto *gobject_class = G_OBJECT_CLASS (klass);
  auto *element_class = GST_ELEMENT_CLASS (klass);
  auto *trans_class = GST_BASE_TRANSFORM_CLASS (klass);
  auto *filter_class = GST_VIDEO_FILTER_CLASS (klass);
  auto *analyzer_class = GST_VG_ANALYZER_CLASS (klass);

  gobject_class->set_property = gst_vg_undistort_set_property;
  gobject_class->get_property = gst_vg_undistort_get_property;
  gobject_class->finalize = gst_vg_undistort_finalize;

  g_object_class_install_property (gobject_class, PROP_CALIBRATION,
      g_param_spec_string ("calibration", "Calibration",
          "The camera file (OpenCV FileStorage YAML with camera_matrix, "
          "distortion_coefficients, image_width, image_height), as 'vguide calibrate' "
          "writes it. Required; default: none", DEFAULT_CALIBRATION,
          GParamFlags (G_PARAM_READWRITE | G_PARAM_STATIC_STRINGS | GST_PARAM_MUTABLE_READY)));

  gst_element_class_set_static_metadata (element_class, "vguide undistort",
      "Filter/Effect/Video",
      "Removes a calibrated camera's lens distortion from each frame (vguide calibrate)",
      "vguide");

  trans_class->start = GST_DEBUG_FUNCPTR (gst_vg_undistort_start);
  trans_class->stop = GST_DEBUG_FUNCPTR (gst_vg_undistort_stop);
  filter_class->set_info = GST_DEBUG_FUNCPTR (gst_vg_undistort_set_info);
  analyzer_class->writes_pixels = TRUE;
  analyzer_class->analyze = GST_DEBUG_FUNCPTR (gst_vg_undistort_analyze);
}

static void
gst_vg_undistort_init (GstVgUndistort * self)
{
  /* GObject runs no constructor: the path is built here, destroyed in finalize. */
  new (&self->calibration_path) std::string (DEFAULT_CALIBRATION);
  self->state = nullptr;
}
