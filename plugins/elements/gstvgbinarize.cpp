// vgbinarize: stage 1. Grayscale (the luma plane itself for GRAY8, I420 and
// NV12), Gaussian blur, threshold; the mask goes on the analysis meta.
// mode=lanes instead masks lane paint (vision/lane_mask.h): HSV ranges for
// white and yellow, optionally a gradient mask.
#include "elements.h"
#include "gstvganalyzer.h"
#include "vgcommon.h"

#include "vglanecommon.h"

#include "vision/binarize.h"
#include "vision/lane_mask.h"

GST_DEBUG_CATEGORY_STATIC (gst_vg_binarize_debug);
#define GST_CAT_DEFAULT gst_vg_binarize_debug

#define GST_TYPE_VG_BINARIZE (gst_vg_binarize_get_type ())
G_DECLARE_FINAL_TYPE (GstVgBinarize, gst_vg_binarize, GST, VG_BINARIZE, GstVgAnalyzer)

static constexpr vg::BinarizeParams kDefaults{};
#define DEFAULT_MODE GST_VG_BINARIZE_MODE_LANDING
static const vg::LaneMaskOptions kLaneDefaults{};



enum {
  PROP_0,
  PROP_BINARIZE_FIRST,  /* blur-size .. invert: vgcommon.h */
  PROP_BINARIZE_LAST = PROP_BINARIZE_FIRST + vgst::kBinarizePropertyCount - 1,
  PROP_MODE,
  PROP_LANE_MASK_FIRST,  /* white-s-max .. gradient-min: vglanecommon.h */
  PROP_LANE_MASK_LAST = PROP_LANE_MASK_FIRST + vgst::kLaneMaskPropertyCount - 1,
};

/* Built in start(), freed in stop(): the buffers reused from frame to frame. */
struct BinarizeState {
  vg::BinarizeResult result;
  double full_frame_offset = -1;  /* adaptive: the last whole frame's offset */
  cv::Mat bgr, lane_mask;  /* mode=lanes */
};

struct _GstVgBinarize {
  GstVgAnalyzer parent;

  vg::BinarizeParams settings;  /* under the object lock */
  GstVgBinarizeMode mode;
  vg::LaneMaskOptions lane_mask;
  BinarizeState *state;
};

G_DEFINE_TYPE_WITH_CODE (GstVgBinarize, gst_vg_binarize, GST_TYPE_VG_ANALYZER,
    GST_DEBUG_CATEGORY_INIT (gst_vg_binarize_debug, "vgbinarize", 0,
        "vguide binarize stage"));
GST_ELEMENT_REGISTER_DEFINE (vgbinarize, "vgbinarize", GST_RANK_NONE,
    GST_TYPE_VG_BINARIZE);

GType
gst_vg_threshold_method_get_type (void)
{
  static GType type = 0;
  static const GEnumValue values[] = {
    {int (vg::ThresholdMethod::Otsu), "Otsu's global threshold", "otsu"},
    {int (vg::ThresholdMethod::Fixed), "The fixed 'threshold'", "fixed"},
    {int (vg::ThresholdMethod::Adaptive),
        "Local mean minus an offset (adaptive-c, more on a textured frame) over 'adaptive-block'", "adaptive"},
    {int (vg::ThresholdMethod::Otsu3),
        "Three-class Otsu, ink below the lower threshold (a dark ground or a shadow stays out)", "otsu3"},
    {0, nullptr, nullptr},
  };
  if (g_once_init_enter (&type))
    g_once_init_leave (&type, g_enum_register_static ("GstVgThresholdMethod", values));
  return type;
}

GType
gst_vg_binarize_mode_get_type (void)
{
  static GType type = 0;
  static const GEnumValue values[] = {
    {GST_VG_BINARIZE_MODE_LANDING, "The landing pattern's ink: blur and threshold", "landing"},
    {GST_VG_BINARIZE_MODE_LANES,
        "Lane paint: the white and yellow HSV ranges (and gradient-min)", "lanes"},
    {0, nullptr, nullptr},
  };
  if (g_once_init_enter (&type))
    g_once_init_leave (&type, g_enum_register_static ("GstVgBinarizeMode", values));
  return type;
}

static void
gst_vg_binarize_set_property (GObject * object, guint prop_id, const GValue * value,
    GParamSpec * pspec)
{
  auto *self = GST_VG_BINARIZE (object);
  GST_OBJECT_LOCK (self);
  switch (prop_id) {
    case PROP_MODE: self->mode = GstVgBinarizeMode (g_value_get_enum (value)); break;
    default:
      if (!vgst::set_binarize_property (self->settings, PROP_BINARIZE_FIRST, prop_id, value)
          && !vgst::set_lane_mask_property (self->lane_mask, PROP_LANE_MASK_FIRST, prop_id, value))
        G_OBJECT_WARN_INVALID_PROPERTY_ID (object, prop_id, pspec);
      break;
  }
  GST_OBJECT_UNLOCK (self);
}

static void
gst_vg_binarize_get_property (GObject * object, guint prop_id, GValue * value,
    GParamSpec * pspec)
{
  auto *self = GST_VG_BINARIZE (object);
  GST_OBJECT_LOCK (self);
  switch (prop_id) {
    case PROP_MODE: g_value_set_enum (value, self->mode); break;
    default:
      if (!vgst::get_binarize_property (self->settings, PROP_BINARIZE_FIRST, prop_id, value)
          && !vgst::get_lane_mask_property (self->lane_mask, PROP_LANE_MASK_FIRST, prop_id, value))
        G_OBJECT_WARN_INVALID_PROPERTY_ID (object, prop_id, pspec);
      break;
  }
  GST_OBJECT_UNLOCK (self);
}

static gboolean
gst_vg_binarize_start (GstBaseTransform * trans)
{
  auto *self = GST_VG_BINARIZE (trans);
  self->state = new BinarizeState ();
  return TRUE;
}

static gboolean
gst_vg_binarize_stop (GstBaseTransform * trans)
{
  auto *self = GST_VG_BINARIZE (trans);
  delete self->state;
  self->state = nullptr;
  return TRUE;
}

static GstFlowReturn
gst_vg_binarize_analyze (GstVgAnalyzer * analyzer, GstVideoFrame * frame,
    VgAnalysisMeta * meta)
{
  auto *self = GST_VG_BINARIZE (analyzer);
  BinarizeState & state = *self->state;

  GST_OBJECT_LOCK (self);
  vg::BinarizeParams params = self->settings;
  const GstVgBinarizeMode mode = self->mode;
  const vg::LaneMaskOptions lane_mask = self->lane_mask;
  GST_OBJECT_UNLOCK (self);

  const vg::FrameView view = vgst::frame_view (frame);
  const cv::Mat gray = gst_vg_analyzer_gray (analyzer, frame);

  /* The mask is written straight into the buffer that travels on the meta
   * (OpenCV keeps a destination of the right size and type; if it did not,
   * it is copied there). */
  const gsize size = gsize (view.width) * gsize (view.height);
  GstBuffer *mask = gst_buffer_new_allocate (nullptr, size, nullptr);
  {
    vgst::BufferMap map (mask, GST_MAP_WRITE);
    if (!map.ok ()) {
      gst_buffer_unref (mask);
      GST_ELEMENT_ERROR (self, RESOURCE, FAILED, ("could not map the mask"), (nullptr));
      return GST_FLOW_ERROR;
    }
    cv::Mat mask_mat (view.height, view.width, CV_8UC1, map.data ());
    if (mode == GST_VG_BINARIZE_MODE_LANES) {
      vg::make_lane_mask (vgst::frame_bgr (frame, state.bgr), lane_mask, state.lane_mask);
      cv::compare (state.lane_mask, 0, mask_mat, cv::CMP_NE);  /* any paint: 255 */
    } else {
      /* A tracker's search region: only there (the rest of the mask is empty). */
      const cv::Rect region = gst_vg_analyzer_search_region (meta, gray.size ());
      if (region.area () < gray.size ().area ())
        mask_mat.setTo (0);
      const cv::Mat target = mask_mat (region);
      const bool whole = region.area () == gray.size ().area ();
      if (!whole && params.method == vg::ThresholdMethod::Adaptive && state.full_frame_offset > 0) {
        /* The ground's grain is the whole frame's: a region around the pad is
         * mostly the pad, whose deviations from the mean are no grain. */
        params.adaptive_c = std::max (params.adaptive_c, state.full_frame_offset);
        params.adaptive_noise_factor = 0;
      }
      state.result.mask = target;
      vg::Binarizer (params).run (gray (region), state.result);
      if (whole && params.method == vg::ThresholdMethod::Adaptive)
        state.full_frame_offset = state.result.offset;
      if (state.result.mask.data != target.data)
        state.result.mask.copyTo (target);
      state.result.mask.release ();
    }
  }
  if (!vg_analysis_meta_set_mask (meta, mask, view.width, view.height, view.width))
    GST_WARNING_OBJECT (self, "the frame has a mask already (two vgbinarize?): kept it");
  gst_buffer_unref (mask);
  vg_analysis_meta_mark_stage (meta, VG_STAGE_BINARIZE);
  if (mode == GST_VG_BINARIZE_MODE_LANDING)
    GST_LOG_OBJECT (self, "threshold %.1f", state.result.threshold);
  return GST_FLOW_OK;
}

static void
gst_vg_binarize_class_init (GstVgBinarizeClass * klass)
{
  auto *gobject_class = G_OBJECT_CLASS (klass);
  auto *element_class = GST_ELEMENT_CLASS (klass);
  auto *trans_class = GST_BASE_TRANSFORM_CLASS (klass);
  auto *analyzer_class = GST_VG_ANALYZER_CLASS (klass);

  gobject_class->set_property = gst_vg_binarize_set_property;
  gobject_class->get_property = gst_vg_binarize_get_property;

  vgst::install_binarize_properties (gobject_class, PROP_BINARIZE_FIRST, 63, nullptr);
  g_object_class_install_property (gobject_class, PROP_MODE,
      vgst::param_enum ("mode", "Mode",
          "What the mask is of: landing-pattern ink (blur and threshold) or lane paint "
          "(the HSV ranges below; the blur and threshold properties are unused then)",
          GST_TYPE_VG_BINARIZE_MODE, DEFAULT_MODE));
  vgst::install_lane_mask_properties (gobject_class, PROP_LANE_MASK_FIRST, "mode=lanes: ");

  gst_element_class_set_static_metadata (element_class, "vguide binarize",
      "Filter/Analyzer/Video",
      "Landing stage 1: thresholds the frame into an ink mask on the analysis meta",
      "vguide");

  trans_class->start = GST_DEBUG_FUNCPTR (gst_vg_binarize_start);
  trans_class->stop = GST_DEBUG_FUNCPTR (gst_vg_binarize_stop);
  analyzer_class->analyze = GST_DEBUG_FUNCPTR (gst_vg_binarize_analyze);

  gst_type_mark_as_plugin_api (GST_TYPE_VG_THRESHOLD_METHOD, GstPluginAPIFlags (0));
  gst_type_mark_as_plugin_api (GST_TYPE_VG_BINARIZE_MODE, GstPluginAPIFlags (0));
}

static void
gst_vg_binarize_init (GstVgBinarize * self)
{
  self->settings = kDefaults;
  self->mode = DEFAULT_MODE;
  self->lane_mask = kLaneDefaults;
  self->state = nullptr;
}
