// vglinejoiner: stage 4. Collinear segments become one line; the lines of
// each region are intersected pairwise.
#include "elements.h"
#include "gstvglinejoiner.h"
#include "vgcommon.h"
#include "vgdecision.h"

GST_DEBUG_CATEGORY_STATIC (gst_vg_line_joiner_debug);
#define GST_CAT_DEFAULT gst_vg_line_joiner_debug

static constexpr vg::JoinParams kDefaults{};
#define DEFAULT_ANGLE_TOLERANCE kDefaults.angle_tolerance_deg
#define DEFAULT_DISTANCE_TOLERANCE kDefaults.distance_tolerance
#define DEFAULT_MIN_INTERSECTION_ANGLE kDefaults.min_intersection_angle_deg
#define DEFAULT_EXTENSION kDefaults.extension

enum {
  PROP_0,
  PROP_ANGLE_TOLERANCE,
  PROP_DISTANCE_TOLERANCE,
  PROP_MIN_INTERSECTION_ANGLE,
  PROP_EXTENSION,
  PROP_MIN_DISTANCE_TOLERANCE,
  PROP_REFINE,
  PROP_FRAMES_TAKEN,
};

G_DEFINE_TYPE_WITH_CODE (GstVgLineJoiner, gst_vg_line_joiner, GST_TYPE_VG_ANALYZER,
    GST_DEBUG_CATEGORY_INIT (gst_vg_line_joiner_debug, "vglinejoiner", 0,
        "vguide line joining stage"));
GST_ELEMENT_REGISTER_DEFINE (vglinejoiner, "vglinejoiner", GST_RANK_NONE,
    GST_TYPE_VG_LINE_JOINER);

static void
gst_vg_line_joiner_set_property (GObject * object, guint prop_id, const GValue * value,
    GParamSpec * pspec)
{
  auto *self = GST_VG_LINE_JOINER (object);
  GST_OBJECT_LOCK (self);
  switch (prop_id) {
    case PROP_ANGLE_TOLERANCE:
      self->settings.angle_tolerance_deg = g_value_get_float (value);
      break;
    case PROP_DISTANCE_TOLERANCE:
      self->settings.distance_tolerance = g_value_get_float (value);
      break;
    case PROP_MIN_INTERSECTION_ANGLE:
      self->settings.min_intersection_angle_deg = g_value_get_float (value);
      break;
    case PROP_EXTENSION:
      self->settings.extension = g_value_get_float (value);
      break;
    case PROP_MIN_DISTANCE_TOLERANCE:
      self->settings.min_distance_tolerance = g_value_get_float (value);
      break;
    case PROP_REFINE:
      self->settings.refine = g_value_get_boolean (value);
      break;
    default:
      G_OBJECT_WARN_INVALID_PROPERTY_ID (object, prop_id, pspec);
      break;
  }
  GST_OBJECT_UNLOCK (self);
}

static void
gst_vg_line_joiner_get_property (GObject * object, guint prop_id, GValue * value,
    GParamSpec * pspec)
{
  auto *self = GST_VG_LINE_JOINER (object);
  GST_OBJECT_LOCK (self);
  switch (prop_id) {
    case PROP_ANGLE_TOLERANCE:
      g_value_set_float (value, self->settings.angle_tolerance_deg);
      break;
    case PROP_DISTANCE_TOLERANCE:
      g_value_set_float (value, self->settings.distance_tolerance);
      break;
    case PROP_MIN_INTERSECTION_ANGLE:
      g_value_set_float (value, self->settings.min_intersection_angle_deg);
      break;
    case PROP_EXTENSION:
      g_value_set_float (value, self->settings.extension);
      break;
    case PROP_MIN_DISTANCE_TOLERANCE:
      g_value_set_float (value, self->settings.min_distance_tolerance);
      break;
    case PROP_REFINE:
      g_value_set_boolean (value, self->settings.refine);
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

static GstFlowReturn
gst_vg_line_joiner_analyze (GstVgAnalyzer * analyzer, GstVideoFrame * frame,
    VgAnalysisMeta * meta)
{
  auto *self = GST_VG_LINE_JOINER (analyzer);

  GST_OBJECT_LOCK (self);
  const vg::JoinParams settings = self->settings;
  GST_OBJECT_UNLOCK (self);

  if (!vg_analysis_meta_has_stage (meta, VG_STAGE_SEGMENTS)) {
    GST_ELEMENT_ERROR (self, CORE, FAILED,
        ("%s needs segments: add vgsegmentfinder upstream", GST_ELEMENT_NAME (self)),
        ("the frame's analysis meta has no segment stage"));
    return GST_FLOW_ERROR;
  }
  const vgst::Analysis upstream = vgst::read_analysis (meta);
  /* The segment stage joined these segments with these settings already. */
  if (auto decided = vgst::join_to_take (frame->buffer, upstream, settings)) {
    vgst::add_joined (meta, upstream, decided->joined);
    vg_analysis_meta_mark_stage (meta, VG_STAGE_LINES);
    GST_OBJECT_LOCK (self);
    ++self->frames_taken;
    GST_OBJECT_UNLOCK (self);
    GST_LOG_OBJECT (self, "%zu lines, %zu intersections: the segment stage's join, taken",
        decided->joined.lines.size (), decided->joined.intersections.size ());
    return GST_FLOW_OK;
  }
  const cv::Mat gray = gst_vg_analyzer_gray (analyzer, frame);
  std::string error;
  vg::JoinResult joined;
  bool pending = false;
  if (!self->join_func) {
    joined = vg::LineJoiner (settings).run (upstream.segments, upstream.ellipses, gray);
  } else if (!self->join_func (self, settings, upstream, gray, meta, joined, pending, error)) {
    GST_ELEMENT_ERROR (self, STREAM, FAILED, ("%s: %s", GST_ELEMENT_NAME (self), error.c_str ()),
        (nullptr));
    return GST_FLOW_ERROR;
  }
  vg_analysis_meta_mark_stage (meta, VG_STAGE_LINES);
  if (pending) {
    GST_LOG_OBJECT (self, "the lines of %zu segments pending on the meta", upstream.segments.size ());
    return GST_FLOW_OK;
  }
  vgst::add_joined (meta, upstream, joined);
  GST_LOG_OBJECT (self, "%zu lines, %zu intersections", joined.lines.size (),
      joined.intersections.size ());
  return GST_FLOW_OK;
}

static void
gst_vg_line_joiner_class_init (GstVgLineJoinerClass * klass)
{
  auto *gobject_class = G_OBJECT_CLASS (klass);
  auto *element_class = GST_ELEMENT_CLASS (klass);
  auto *analyzer_class = GST_VG_ANALYZER_CLASS (klass);

  gobject_class->set_property = gst_vg_line_joiner_set_property;
  gobject_class->get_property = gst_vg_line_joiner_get_property;

  g_object_class_install_property (gobject_class, PROP_ANGLE_TOLERANCE,
      vgst::param_float ("angle-tolerance", "Angle tolerance",
          "Segments whose directions differ by at most this many degrees may join", 0.f,
          45.f, DEFAULT_ANGLE_TOLERANCE));
  g_object_class_install_property (gobject_class, PROP_DISTANCE_TOLERANCE,
      vgst::param_float ("distance-tolerance", "Distance tolerance",
          "Segments may join when their perpendicular distance is at most this "
          "fraction of the region's radius", 0.f, 1.f, DEFAULT_DISTANCE_TOLERANCE));
  g_object_class_install_property (gobject_class, PROP_MIN_INTERSECTION_ANGLE,
      vgst::param_float ("min-intersection-angle", "Minimum intersection angle",
          "Lines closer to parallel than this many degrees are not intersected", 0.f,
          90.f, DEFAULT_MIN_INTERSECTION_ANGLE));
  g_object_class_install_property (gobject_class, PROP_EXTENSION,
      vgst::param_float ("extension", "Extension",
          "An intersection may lie this fraction of a line's length beyond its ends",
          0.f, 4.f, DEFAULT_EXTENSION));

  g_object_class_install_property (gobject_class, PROP_MIN_DISTANCE_TOLERANCE,
      vgst::param_float ("min-distance-tolerance", "Minimum distance tolerance",
          "Segments may always join within this many px, however small the region "
          "(a far ring's edges are a few pixels long)", 0.f, 20.f, kDefaults.min_distance_tolerance));
  g_object_class_install_property (gobject_class, PROP_REFINE,
      vgst::param_boolean ("refine", "Refine",
          "Fit each joined line to the image's edge to a fraction of a pixel "
          "(Hough alone is quantised to a pixel and a degree)", kDefaults.refine));
  g_object_class_install_property (gobject_class, PROP_FRAMES_TAKEN,
      g_param_spec_uint64 ("frames-taken", "Frames taken",
          "Frames whose join the segment stage had made already with this element's settings "
          "(vgsegmentfinder share-decision), taken instead of joined again, since the element was made (read-only, default 0)",
          0, G_MAXUINT64, 0, GParamFlags (G_PARAM_READABLE | G_PARAM_STATIC_STRINGS)));
  gst_element_class_set_static_metadata (element_class, "vguide line joiner",
      "Filter/Analyzer/Video",
      "Landing stage 4: joins collinear segments into lines and intersects them",
      "vguide");

  analyzer_class->analyze = GST_DEBUG_FUNCPTR (gst_vg_line_joiner_analyze);
}

static void
gst_vg_line_joiner_init (GstVgLineJoiner * self)
{
  self->settings = kDefaults;
  self->join_func = nullptr;
  self->frames_taken = 0;
}

void
gst_vg_line_joiner_set_join_func (GstVgLineJoiner * self, GstVgJoinFunc func)
{
  self->join_func = func;
}
