// vgpatternmatcher: stage 5. The cross and triangles rules over the joined
// lines, each candidate checked against the frame's gray; each detection goes on the analysis meta and, for generic tools, as a
// GstVideoRegionOfInterestMeta.
#include "elements.h"
#include "gstvgpatternmatcher.h"
#include "vgcommon.h"
#include "vgdecision.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>

GST_DEBUG_CATEGORY_STATIC (gst_vg_pattern_matcher_debug);
#define GST_CAT_DEFAULT gst_vg_pattern_matcher_debug

static constexpr vg::MatchParams kDefaults{};
#define DEFAULT_PATTERNS \
  guint ((kDefaults.cross ? GST_VG_PATTERN_CROSS : 0) | \
      (kDefaults.triangles ? GST_VG_PATTERN_TRIANGLES : 0))
#define DEFAULT_CENTER_TOLERANCE kDefaults.center_tolerance
#define DEFAULT_MIN_SCORE kDefaults.min_score
#define DEFAULT_FRAME_MIN_SIZE kDefaults.frame_min_size
#define DEFAULT_MIN_CONTRAST kDefaults.min_contrast

enum {
  PROP_0,
  PROP_PATTERNS,
  PROP_CENTER_TOLERANCE,
  PROP_MIN_SCORE,
  PROP_FRAME_MIN_SIZE,
  PROP_MIN_CONTRAST,
  PROP_FAR_RING_RADIUS,
  PROP_MIN_CORRELATION,
  PROP_MIN_RELATIVE_CORRELATION,
  PROP_MIN_CORRELATION_MARGIN,
  PROP_MARGIN_MIN_CONTRAST,
  PROP_BLURRED_MIN_CORRELATION,
  PROP_FRAMES_TAKEN,
};

G_DEFINE_TYPE_WITH_CODE (GstVgPatternMatcher, gst_vg_pattern_matcher, GST_TYPE_VG_ANALYZER,
    GST_DEBUG_CATEGORY_INIT (gst_vg_pattern_matcher_debug, "vgpatternmatcher", 0,
        "vguide pattern stage"));
GST_ELEMENT_REGISTER_DEFINE (vgpatternmatcher, "vgpatternmatcher", GST_RANK_NONE,
    GST_TYPE_VG_PATTERN_MATCHER);

GType
gst_vg_pattern_flags_get_type (void)
{
  static GType type = 0;
  static const GFlagsValue values[] = {
    {GST_VG_PATTERN_CROSS, "The symmetric cross (position only)", "cross"},
    {GST_VG_PATTERN_TRIANGLES, "The triangles (position and heading)", "triangles"},
    {0, nullptr, nullptr},
  };
  if (g_once_init_enter (&type))
    g_once_init_leave (&type, g_flags_register_static ("GstVgPatternFlags", values));
  return type;
}

static void
gst_vg_pattern_matcher_set_property (GObject * object, guint prop_id,
    const GValue * value, GParamSpec * pspec)
{
  auto *self = GST_VG_PATTERN_MATCHER (object);
  GST_OBJECT_LOCK (self);
  switch (prop_id) {
    case PROP_PATTERNS:{
      const guint flags = g_value_get_flags (value);
      self->settings.cross = (flags & GST_VG_PATTERN_CROSS) != 0;
      self->settings.triangles = (flags & GST_VG_PATTERN_TRIANGLES) != 0;
      break;
    }
    case PROP_CENTER_TOLERANCE:
      self->settings.center_tolerance = g_value_get_float (value);
      break;
    case PROP_MIN_SCORE:
      self->settings.min_score = g_value_get_float (value);
      break;
    case PROP_FRAME_MIN_SIZE:
      self->settings.frame_min_size = g_value_get_float (value);
      break;
    case PROP_MIN_CONTRAST:
      self->settings.min_contrast = g_value_get_float (value);
      break;
    case PROP_FAR_RING_RADIUS:
      self->settings.far_ring_radius = g_value_get_float (value);
      break;
    case PROP_MIN_CORRELATION:
      self->settings.min_correlation = g_value_get_float (value);
      break;
    case PROP_MIN_RELATIVE_CORRELATION:
      self->settings.min_relative_correlation = g_value_get_float (value);
      break;
    case PROP_MIN_CORRELATION_MARGIN:
      self->settings.min_correlation_margin = g_value_get_float (value);
      break;
    case PROP_MARGIN_MIN_CONTRAST:
      self->settings.margin_min_contrast = g_value_get_float (value);
      break;
    case PROP_BLURRED_MIN_CORRELATION:
      self->settings.blurred_min_correlation = g_value_get_float (value);
      break;
    default:
      G_OBJECT_WARN_INVALID_PROPERTY_ID (object, prop_id, pspec);
      break;
  }
  GST_OBJECT_UNLOCK (self);
}

static void
gst_vg_pattern_matcher_get_property (GObject * object, guint prop_id, GValue * value,
    GParamSpec * pspec)
{
  auto *self = GST_VG_PATTERN_MATCHER (object);
  GST_OBJECT_LOCK (self);
  switch (prop_id) {
    case PROP_PATTERNS:
      g_value_set_flags (value, (self->settings.cross ? GST_VG_PATTERN_CROSS : 0) |
          (self->settings.triangles ? GST_VG_PATTERN_TRIANGLES : 0));
      break;
    case PROP_CENTER_TOLERANCE:
      g_value_set_float (value, self->settings.center_tolerance);
      break;
    case PROP_MIN_SCORE:
      g_value_set_float (value, self->settings.min_score);
      break;
    case PROP_FRAME_MIN_SIZE:
      g_value_set_float (value, self->settings.frame_min_size);
      break;
    case PROP_MIN_CONTRAST:
      g_value_set_float (value, self->settings.min_contrast);
      break;
    case PROP_FAR_RING_RADIUS:
      g_value_set_float (value, self->settings.far_ring_radius);
      break;
    case PROP_MIN_CORRELATION:
      g_value_set_float (value, self->settings.min_correlation);
      break;
    case PROP_MIN_RELATIVE_CORRELATION:
      g_value_set_float (value, self->settings.min_relative_correlation);
      break;
    case PROP_MIN_CORRELATION_MARGIN:
      g_value_set_float (value, self->settings.min_correlation_margin);
      break;
    case PROP_MARGIN_MIN_CONTRAST:
      g_value_set_float (value, self->settings.margin_min_contrast);
      break;
    case PROP_BLURRED_MIN_CORRELATION:
      g_value_set_float (value, self->settings.blurred_min_correlation);
      break;
    case PROP_FRAMES_TAKEN:
      g_value_set_uint64 (value, self->frames_taken);
      break;
    default:
      G_OBJECT_WARN_INVALID_PROPERTY_ID (object, prop_id, pspec);
      break;
  }
  GST_OBJECT_UNLOCK (self);
}

/* The detection's box for the ROI meta: its ring's bounding box, or (close
 * range) the box of the intersections it was matched from. */
static cv::Rect
detection_box (const vg::Detection & d, const vgst::Analysis & upstream, cv::Size frame)
{
  cv::Rect box;
  if (d.region >= 0 && size_t (d.region) < upstream.ellipses.size ()) {
    box = upstream.ellipses[size_t (d.region)].rect ().boundingRect ();
  } else {
    std::vector<cv::Point2f> points{d.center};
    for (int i : d.intersections)
      if (i >= 0 && size_t (i) < upstream.intersections.size ())
        points.push_back (upstream.intersections[size_t (i)].point);
    box = cv::boundingRect (points);
  }
  return box & cv::Rect (0, 0, frame.width, frame.height);
}

static void
add_detection (GstVgPatternMatcher * self, GstBuffer * buffer, VgAnalysisMeta * meta,
    const vgst::Analysis & upstream, const vg::Detection & d, cv::Size frame)
{
  VgDetection v{};
  v.parent = upstream.region_id (d.region);
  v.pattern = d.pattern == vg::Pattern::Triangles ? VG_PATTERN_TRIANGLES : VG_PATTERN_CROSS;
  v.x = d.center.x;
  v.y = d.center.y;
  v.has_heading = d.heading_deg.has_value ();
  v.heading_deg = d.heading_deg.value_or (0.f);
  v.has_radius = d.radius_px.has_value ();
  v.radius_px = d.radius_px.value_or (0.f);
  v.score = d.score;
  const gint id = vg_analysis_meta_add_detection (meta, &v);

  const cv::Rect box = detection_box (d, upstream, frame);
  GstVideoRegionOfInterestMeta *roi = gst_buffer_add_video_region_of_interest_meta (buffer,
      vg_pattern_to_string (v.pattern), guint (box.x), guint (box.y), guint (box.width),
      guint (box.height));
  roi->id = id;
  GstStructure *params = gst_structure_new ("vguide-detection",
      "x", G_TYPE_DOUBLE, double (v.x), "y", G_TYPE_DOUBLE, double (v.y),
      "score", G_TYPE_DOUBLE, double (v.score), nullptr);
  if (v.has_heading)
    gst_structure_set (params, "heading_deg", G_TYPE_DOUBLE, double (v.heading_deg), nullptr);
  if (v.has_radius)
    gst_structure_set (params, "radius_px", G_TYPE_DOUBLE, double (v.radius_px), nullptr);
  gst_video_region_of_interest_meta_add_param (roi, params);
  GST_LOG_OBJECT (self, "%s at (%.2f, %.2f) score %.3f", vg_pattern_to_string (v.pattern),
      v.x, v.y, v.score);
}

static GstFlowReturn
gst_vg_pattern_matcher_analyze (GstVgAnalyzer * analyzer, GstVideoFrame * frame,
    VgAnalysisMeta * meta)
{
  auto *self = GST_VG_PATTERN_MATCHER (analyzer);
  const cv::Size size (GST_VIDEO_FRAME_WIDTH (frame), GST_VIDEO_FRAME_HEIGHT (frame));

  GST_OBJECT_LOCK (self);
  const vg::MatchParams params = self->settings;
  GST_OBJECT_UNLOCK (self);
  const vg::PatternMatcher matcher (params);

  if (!vg_analysis_meta_has_stage (meta, VG_STAGE_LINES)) {
    GST_ELEMENT_ERROR (self, CORE, FAILED,
        ("%s needs joined lines: add vglinejoiner upstream", GST_ELEMENT_NAME (self)),
        ("the frame's analysis meta has no line stage"));
    return GST_FLOW_ERROR;
  }
  /* The segment stage matched these lines with these settings already
   * (lines a stage left pending are none of its). The meta is read here
   * only when there is a decision to compare it with. */
  if (vgst::decision_on (frame->buffer) && !vg_analysis_meta_is_pending (meta)) {
    const vgst::Analysis upstream = vgst::read_analysis (meta);
    if (auto decided = vgst::detections_to_take (frame->buffer, upstream, params)) {
      for (const vg::Detection & d : decided->detections)
        add_detection (self, frame->buffer, meta, upstream, d, size);
      vg_analysis_meta_mark_stage (meta, VG_STAGE_PATTERNS);
      GST_OBJECT_LOCK (self);
      ++self->frames_taken;
      GST_OBJECT_UNLOCK (self);
      GST_LOG_OBJECT (self, "%zu detections: the segment stage's, taken", decided->detections.size ());
      return GST_FLOW_OK;
    }
  }
  const cv::Mat gray = gst_vg_analyzer_gray (analyzer, frame);
  std::string error;
  if (self->launch_func && !self->launch_func (self, params, gray, meta, error)) {
    GST_ELEMENT_ERROR (self, STREAM, FAILED, ("%s: %s", GST_ELEMENT_NAME (self), error.c_str ()),
        (nullptr));
    return GST_FLOW_ERROR;
  }
  const vgst::Analysis upstream = vgst::read_analysis (meta);
  vg::FigureFunc figure, blurred;
  vg::RulesFunc rules;
  if (self->figure_func && !self->figure_func (self, params, gray, upstream.ellipses, upstream.lines,
          upstream.intersections, figure, blurred, rules, error)) {
    GST_ELEMENT_ERROR (self, STREAM, FAILED, ("%s: %s", GST_ELEMENT_NAME (self), error.c_str ()),
        (nullptr));
    return GST_FLOW_ERROR;
  }
  const std::vector<vg::Detection> detections = matcher.run (upstream.lines,
      upstream.intersections, upstream.ellipses, gray, figure, blurred, rules);
  for (const vg::Detection & d : detections)
    add_detection (self, frame->buffer, meta, upstream, d, size);
  vg_analysis_meta_mark_stage (meta, VG_STAGE_PATTERNS);
  return GST_FLOW_OK;
}

static void
gst_vg_pattern_matcher_class_init (GstVgPatternMatcherClass * klass)
{
  auto *gobject_class = G_OBJECT_CLASS (klass);
  auto *element_class = GST_ELEMENT_CLASS (klass);
  auto *analyzer_class = GST_VG_ANALYZER_CLASS (klass);

  gobject_class->set_property = gst_vg_pattern_matcher_set_property;
  gobject_class->get_property = gst_vg_pattern_matcher_get_property;

  g_object_class_install_property (gobject_class, PROP_PATTERNS,
      vgst::param_flags ("patterns", "Patterns", "The patterns looked for",
          GST_TYPE_VG_PATTERN_FLAGS, DEFAULT_PATTERNS));
  g_object_class_install_property (gobject_class, PROP_CENTER_TOLERANCE,
      vgst::param_float ("center-tolerance", "Centre tolerance",
          "Largest distance between the figure's centre and its ring's, as a "
          "fraction of the ring's radius", 0.f, 1.f, DEFAULT_CENTER_TOLERANCE));
  g_object_class_install_property (gobject_class, PROP_MIN_SCORE,
      vgst::param_float ("min-score", "Minimum score",
          "Detections scoring below this are dropped", 0.f, 1.f, DEFAULT_MIN_SCORE));
  g_object_class_install_property (gobject_class, PROP_FRAME_MIN_SIZE,
      vgst::param_float ("frame-min-size", "Frame minimum size",
          "Without a ring (close range), the figure's smallest size as a fraction of "
          "the frame's smaller side", 0.f, 1.f, DEFAULT_FRAME_MIN_SIZE));
  g_object_class_install_property (gobject_class, PROP_MIN_CONTRAST,
      vgst::param_float ("min-contrast", "Minimum contrast",
          "Gray levels a figure's ink must lie below the paper around it", 0.f, 255.f,
          DEFAULT_MIN_CONTRAST));

  g_object_class_install_property (gobject_class, PROP_FAR_RING_RADIUS,
      vgst::param_float ("far-ring-radius", "Far ring radius",
          "Rings smaller than this (mean radius, px) also have their figure compared "
          "with the drawing at every rotation, their edges being too short for lines "
          "(0 = never)", 0.f, 1000.f, kDefaults.far_ring_radius));
  g_object_class_install_property (gobject_class, PROP_MIN_CORRELATION,
      vgst::param_float ("min-correlation", "Minimum correlation",
          "A far ring's figure must match the drawing with at least this normalised "
          "cross-correlation", -1.f, 1.f, kDefaults.min_correlation));
  g_object_class_install_property (gobject_class, PROP_MIN_RELATIVE_CORRELATION,
      vgst::param_float ("min-relative-correlation", "Minimum relative correlation",
          "...or at least this, when both patterns are searched and the other figure "
          "correlates worse by min-correlation-margin (blur, noise and JPEG lower both "
          "scores; the right figure stays ahead); also the least correlation at which "
          "the drawing overrules a far ring's heading from lines; 0 = min-correlation "
          "alone", 0.f, 1.f,
          kDefaults.min_relative_correlation));
  g_object_class_install_property (gobject_class, PROP_MIN_CORRELATION_MARGIN,
      vgst::param_float ("min-correlation-margin", "Minimum correlation margin",
          "How much better than the other figure a far ring's figure must correlate to "
          "be accepted under min-correlation", 0.f, 2.f, kDefaults.min_correlation_margin));
  g_object_class_install_property (gobject_class, PROP_MARGIN_MIN_CONTRAST,
      vgst::param_float ("margin-min-contrast", "Margin minimum contrast",
          "A far figure accepted by its margin must be there: the disc's middle this "
          "many grey levels darker than the paper inside the ring (an empty ring on a "
          "textured ground can correlate by a margin); 0 = off", 0.f, 255.f,
          kDefaults.margin_min_contrast));
  g_object_class_install_property (gobject_class, PROP_BLURRED_MIN_CORRELATION,
      vgst::param_float ("blurred-min-correlation", "Blurred minimum correlation",
          "A far ring whose figure no other rule accepts is compared with the drawing "
          "seen through blur (0.12-0.28 ring radii; only what is not radially symmetric, "
          "so no ring or round blob counts) and accepted at this correlation or more; "
          "grain matches smooth drawings at up to 0.89; 0 = off", 0.f, 1.f, kDefaults.blurred_min_correlation));
  g_object_class_install_property (gobject_class, PROP_FRAMES_TAKEN,
      g_param_spec_uint64 ("frames-taken", "Frames taken",
          "Frames whose detections the segment stage had found already, on these lines with this "
          "element's settings (vgsegmentfinder share-decision), taken instead of matched again, since "
          "the element was made (read-only, default 0)", 0, G_MAXUINT64, 0, GParamFlags (G_PARAM_READABLE | G_PARAM_STATIC_STRINGS)));
  gst_element_class_set_static_metadata (element_class, "vguide pattern matcher",
      "Filter/Analyzer/Video",
      "Landing stage 5: finds the cross and triangles patterns and their heading",
      "vguide");

  analyzer_class->analyze = GST_DEBUG_FUNCPTR (gst_vg_pattern_matcher_analyze);

  gst_type_mark_as_plugin_api (GST_TYPE_VG_PATTERN_FLAGS, GstPluginAPIFlags (0));
}

static void
gst_vg_pattern_matcher_init (GstVgPatternMatcher * self)
{
  self->settings = kDefaults;
  self->figure_func = nullptr;
  self->launch_func = nullptr;
  self->frames_taken = 0;
}

void
gst_vg_pattern_matcher_set_launch_func (GstVgPatternMatcher * self, GstVgMatchLaunchFunc func)
{
  self->launch_func = func;
}

void
gst_vg_pattern_matcher_set_figure_func (GstVgPatternMatcher * self, GstVgFigureFunc func)
{
  self->figure_func = func;
}
