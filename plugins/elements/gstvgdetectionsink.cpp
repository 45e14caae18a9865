// vgdetectionsink: writes each frame's detections as one JSON line (the
// format in shared/PATTERNS.md), flushed a line at a time, and posts them on
// the bus as an element message "vguide-detections".
#include "elements.h"
#include "vgcommon.h"

#include <vguide/vgposemeta.h>

#include <gst/base/gstbasesink.h>
#include <glib/gstdio.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>

GST_DEBUG_CATEGORY_STATIC (gst_vg_detection_sink_debug);
#define GST_CAT_DEFAULT gst_vg_detection_sink_debug

#define GST_TYPE_VG_DETECTION_SINK (gst_vg_detection_sink_get_type ())
G_DECLARE_FINAL_TYPE (GstVgDetectionSink, gst_vg_detection_sink, GST, VG_DETECTION_SINK,
    GstBaseSink)

typedef enum {
  GST_VG_SINK_LEVEL_DETECTIONS,
  GST_VG_SINK_LEVEL_ALL,
} GstVgSinkLevel;

#define GST_TYPE_VG_SINK_LEVEL (gst_vg_sink_level_get_type ())
static GType gst_vg_sink_level_get_type (void);

#define DEFAULT_LOCATION "-"
#define DEFAULT_LEVEL GST_VG_SINK_LEVEL_DETECTIONS

enum {
  PROP_0,
  PROP_LOCATION,
  PROP_LEVEL,
};

struct Settings {
  gchar *location;
  GstVgSinkLevel level;
};

/* From start() to stop(). */
struct SinkState {
  FILE *file = nullptr;
  bool owns_file = false;
  guint64 frame = 0;
  gint width = 0, height = 0;
  bool warned_no_matcher = false;
  std::string line;
};

struct _GstVgDetectionSink {
  GstBaseSink parent;

  Settings settings;  /* under the object lock */
  SinkState *state;
};

G_DEFINE_TYPE_WITH_CODE (GstVgDetectionSink, gst_vg_detection_sink, GST_TYPE_BASE_SINK,
    GST_DEBUG_CATEGORY_INIT (gst_vg_detection_sink_debug, "vgdetectionsink", 0,
        "vguide detection sink"));
GST_ELEMENT_REGISTER_DEFINE (vgdetectionsink, "vgdetectionsink", GST_RANK_NONE,
    GST_TYPE_VG_DETECTION_SINK);

static GstStaticPadTemplate sink_template = GST_STATIC_PAD_TEMPLATE ("sink",
    GST_PAD_SINK, GST_PAD_ALWAYS, GST_STATIC_CAPS ("video/x-raw(ANY)"));

static GType
gst_vg_sink_level_get_type (void)
{
  static GType type = 0;
  static const GEnumValue values[] = {
    {GST_VG_SINK_LEVEL_DETECTIONS, "Detections only", "detections"},
    {GST_VG_SINK_LEVEL_ALL,
        "Also the ellipses, segments, lines and intersections", "all"},
    {0, nullptr, nullptr},
  };
  if (g_once_init_enter (&type))
    g_once_init_leave (&type, g_enum_register_static ("GstVgSinkLevel", values));
  return type;
}

/* ---- JSON ---- */

/* Numbers in the C locale, fixed decimals; JSON has no NaN or infinity. */
static void
append_number (std::string & out, double v, int decimals)
{
  if (!std::isfinite (v)) {
    out += "null";
    return;
  }
  char format[8], buf[G_ASCII_DTOSTR_BUF_SIZE];
  g_snprintf (format, sizeof format, "%%.%df", decimals);
  g_ascii_formatd (buf, sizeof buf, format, v);
  out += buf;
}

static void
append_field (std::string & out, const char *name, double v, int decimals)
{
  out += ", \"";
  out += name;
  out += "\": ";
  append_number (out, v, decimals);
}

/* vgposeestimator's fields, only when it ran upstream (lines without it are
 * unchanged):
 *   detection "pose": {"source": "ring"|"figure", "x_m", "y_m", "z_m" (camera
 *     frame: x right, y down, z along the optical axis), "sigma_x_m",
 *     "sigma_y_m", "sigma_z_m" (standard deviations), "yaw_deg" (triangles:
 *     the pattern's up seen along the optical axis, clockwise from image up;
 *     null for the cross), "sigma_yaw_deg"}; absent without a calibration;
 *   frame "target": the track, or null: {"track" (id), "detection" (the
 *     detection's id, null when predicted), "predicted", "rejected" (a
 *     detection was refused as a jump), "x", "y" (filtered pixels), "x_m",
 *     "y_m", "z_m", "sigma_*_m" (filtered, null without a pose), "yaw_deg",
 *     "roi": [x, y, w, h] (where the next frame's target should be)};
 *   frame "search_region": [x, y, w, h], the part of the frame the stages
 *     searched when a tracker asked them to (absent: the whole frame). */
static void
append_pose (std::string & out, const VgPose * p)
{
  out += ", \"pose\": {\"source\": \"";
  out += vg_pose_source_to_string (p->source);
  out += "\"";
  append_field (out, "x_m", p->x, 4);
  append_field (out, "y_m", p->y, 4);
  append_field (out, "z_m", p->z, 4);
  append_field (out, "sigma_x_m", p->sigma_x, 4);
  append_field (out, "sigma_y_m", p->sigma_y, 4);
  append_field (out, "sigma_z_m", p->sigma_z, 4);
  append_field (out, "yaw_deg", p->has_yaw ? p->yaw_deg : NAN, 2);
  append_field (out, "sigma_yaw_deg", p->has_yaw ? p->sigma_yaw_deg : NAN, 2);
  out += "}";
}

static void
append_target (std::string & out, const VgPoseMeta * pm)
{
  const VgTarget *t = pm ? vg_pose_meta_get_target (pm) : nullptr;
  if (!pm)
    return;
  out += ", \"target\": ";
  if (!t) {
    out += "null";
    return;
  }
  out += "{\"track\": " + std::to_string (t->track_id);
  out += ", \"detection\": " + (t->detection == VG_ID_NONE ? std::string ("null") : std::to_string (t->detection));
  out += std::string (", \"predicted\": ") + (t->predicted ? "true" : "false");
  out += std::string (", \"rejected\": ") + (t->rejected ? "true" : "false");
  append_field (out, "x", t->x_px, 2);
  append_field (out, "y", t->y_px, 2);
  append_field (out, "x_m", t->has_position ? t->x : NAN, 4);
  append_field (out, "y_m", t->has_position ? t->y : NAN, 4);
  append_field (out, "z_m", t->has_position ? t->z : NAN, 4);
  append_field (out, "sigma_x_m", t->has_position ? t->sigma_x : NAN, 4);
  append_field (out, "sigma_y_m", t->has_position ? t->sigma_y : NAN, 4);
  append_field (out, "sigma_z_m", t->has_position ? t->sigma_z : NAN, 4);
  append_field (out, "yaw_deg", t->has_yaw ? t->yaw_deg : NAN, 2);
  out += ", \"roi\": [" + std::to_string (t->roi_x) + ", " + std::to_string (t->roi_y) + ", " +
      std::to_string (t->roi_width) + ", " + std::to_string (t->roi_height) + "]}";
}

static void
append_detections (std::string & out, const VgAnalysisMeta * meta, const VgPoseMeta * pm)
{
  out += ", \"detections\": [";
  for (guint i = 0; meta && i < vg_analysis_meta_n_detections (meta); ++i) {
    const VgDetection *d = vg_analysis_meta_get_detection (meta, i);
    out += i ? ", " : "";
    out += "{\"pattern\": \"";
    out += vg_pattern_to_string (d->pattern);
    out += "\"";
    append_field (out, "x", d->x, 2);
    append_field (out, "y", d->y, 2);
    append_field (out, "heading_deg", d->has_heading ? d->heading_deg : NAN, 2);
    append_field (out, "radius_px", d->has_radius ? d->radius_px : NAN, 2);
    append_field (out, "score", d->score, 3);
    if (const VgPose *p = pm ? vg_pose_meta_find_pose (pm, d->id) : nullptr)
      append_pose (out, p);
    out += "}";
  }
  out += "]";
}

/* The `lanes` field of ../shared/PATTERNS.md: the ego lane, or null. */
static void
append_lane_line (std::string & out, const char *name, const VgLaneLine & line)
{
  out += std::string (", \"") + name + "\": ";
  if (!line.present) {
    out += "null";
    return;
  }
  out += std::string ("{\"color\": \"") + vg_lane_color_to_string (line.color) +
      "\", \"type\": \"" + vg_lane_type_to_string (line.type) + "\", \"fit\": [";
  for (int k = 0; k < 3; ++k) {
    if (k)
      out += ", ";
    append_number (out, line.fit_m[k], 8);  /* a is ~1e-4 on gentle bends */
  }
  out += "], \"points\": [";
  for (guint p = 0; p < line.n_points; ++p) {
    out += p ? ", [" : "[";
    append_number (out, line.points[p][0], 1);
    out += ", ";
    append_number (out, line.points[p][1], 1);
    out += "]";
  }
  out += "]}";
}

static void
append_lanes (std::string & out, const VgAnalysisMeta * meta)
{
  const VgLanes *lanes = vg_analysis_meta_n_lanes (meta) ? vg_analysis_meta_get_lanes (meta, 0)
      : nullptr;
  out += ", \"lanes\": ";
  if (!lanes) {
    out += "null";
    return;
  }
  out += "{\"id\": " + std::to_string (lanes->id);
  append_lane_line (out, "left", lanes->left);
  append_lane_line (out, "right", lanes->right);
  append_field (out, "radius_m", lanes->has_radius ? lanes->radius_m : NAN, 1);
  append_field (out, "offset_m", lanes->has_offset ? lanes->offset_m : NAN, 3);
  out += std::string (", \"hint\": \"") + vg_steering_hint_to_string (lanes->hint) + "\"";
  out += std::string (", \"held\": ") + (lanes->held ? "true" : "false");
  append_field (out, "score", lanes->score, 3);
  out += "}";
}

static void
append_intermediates (std::string & out, const VgAnalysisMeta * meta)
{
  auto begin = [&out] (guint i, gint id, gint parent) {
    out += i ? ", " : "";
    out += "{\"id\": " + std::to_string (id) + ", \"parent\": ";
    out += parent == VG_ID_NONE ? std::string ("null") : std::to_string (parent);
  };
  out += ", \"ellipses\": [";
  for (guint i = 0; meta && i < vg_analysis_meta_n_ellipses (meta); ++i) {
    const VgEllipse *e = vg_analysis_meta_get_ellipse (meta, i);
    begin (i, e->id, e->parent);
    append_field (out, "cx", e->cx, 2);
    append_field (out, "cy", e->cy, 2);
    append_field (out, "width", e->width, 2);
    append_field (out, "height", e->height, 2);
    append_field (out, "angle_deg", e->angle_deg, 2);
    append_field (out, "inner_radius", e->inner_radius, 2);
    out += "}";
  }
  out += "], \"segments\": [";
  for (guint i = 0; meta && i < vg_analysis_meta_n_segments (meta); ++i) {
    const VgSegment *s = vg_analysis_meta_get_segment (meta, i);
    begin (i, s->id, s->parent);
    append_field (out, "x0", s->x0, 2);
    append_field (out, "y0", s->y0, 2);
    append_field (out, "x1", s->x1, 2);
    append_field (out, "y1", s->y1, 2);
    out += "}";
  }
  out += "], \"lines\": [";
  for (guint i = 0; meta && i < vg_analysis_meta_n_lines (meta); ++i) {
    const VgLine *l = vg_analysis_meta_get_line (meta, i);
    begin (i, l->id, l->parent);
    append_field (out, "x0", l->x0, 2);
    append_field (out, "y0", l->y0, 2);
    append_field (out, "x1", l->x1, 2);
    append_field (out, "y1", l->y1, 2);
    out += ", \"segments\": " + std::to_string (l->n_segments) + "}";
  }
  out += "], \"intersections\": [";
  for (guint i = 0; meta && i < vg_analysis_meta_n_intersections (meta); ++i) {
    const VgIntersection *x = vg_analysis_meta_get_intersection (meta, i);
    begin (i, x->id, x->parent);
    out += ", \"line_b\": " + std::to_string (x->line_b);
    append_field (out, "x", x->x, 2);
    append_field (out, "y", x->y, 2);
    append_field (out, "angle_deg", x->angle_deg, 2);
    out += "}";
  }
  out += "]";
}

/* ---- the bus message ---- */

static GstMessage *
detections_message (GstVgDetectionSink * self, guint64 frame, GstClockTime pts,
    const VgAnalysisMeta * meta)
{
  const guint n = meta ? vg_analysis_meta_n_detections (meta) : 0;
  GValue list = G_VALUE_INIT;
  gst_value_array_init (&list, n);
  for (guint i = 0; i < n; ++i) {
    const VgDetection *d = vg_analysis_meta_get_detection (meta, i);
    GstStructure *s = gst_structure_new ("detection",
        "id", G_TYPE_INT, d->id, "parent", G_TYPE_INT, d->parent,
        "pattern", G_TYPE_STRING, vg_pattern_to_string (d->pattern),
        "x", G_TYPE_DOUBLE, double (d->x), "y", G_TYPE_DOUBLE, double (d->y),
        "score", G_TYPE_DOUBLE, double (d->score), nullptr);
    if (d->has_heading)
      gst_structure_set (s, "heading_deg", G_TYPE_DOUBLE, double (d->heading_deg), nullptr);
    if (d->has_radius)
      gst_structure_set (s, "radius_px", G_TYPE_DOUBLE, double (d->radius_px), nullptr);
    GValue item = G_VALUE_INIT;
    g_value_init (&item, GST_TYPE_STRUCTURE);
    g_value_take_boxed (&item, s);
    gst_value_array_append_and_take_value (&list, &item);
  }
  GstStructure *s = gst_structure_new ("vguide-detections",
      "frame", G_TYPE_UINT64, frame, "pts", G_TYPE_UINT64, pts,
      "width", G_TYPE_INT, self->state->width, "height", G_TYPE_INT, self->state->height,
      "detections", G_TYPE_INT, gint (n), nullptr);
  gst_structure_take_value (s, "detection-list", &list);
  return gst_message_new_element (GST_OBJECT (self), s);
}

/* ---- GstBaseSink ---- */

static gboolean
gst_vg_detection_sink_start (GstBaseSink * sink)
{
  auto *self = GST_VG_DETECTION_SINK (sink);
  GST_OBJECT_LOCK (self);
  gchar *location = g_strdup (self->settings.location);
  GST_OBJECT_UNLOCK (self);

  auto *state = new SinkState ();
  if (!location || !*location) {
    delete state;
    g_free (location);
    GST_ELEMENT_ERROR (self, RESOURCE, NOT_FOUND,
        ("No location set: set location to a file, or - for standard output"), (nullptr));
    return FALSE;
  }
  if (g_str_equal (location, "-")) {
    state->file = stdout;
  } else {
    state->file = g_fopen (location, "w");
    state->owns_file = true;
    if (!state->file) {
      const int err = errno;
      delete state;
      GST_ELEMENT_ERROR (self, RESOURCE, OPEN_WRITE,
          ("Could not open \"%s\" for writing: %s", location, g_strerror (err)),
          (nullptr));
      g_free (location);
      return FALSE;
    }
  }
  g_free (location);
  self->state = state;
  return TRUE;
}

static gboolean
gst_vg_detection_sink_stop (GstBaseSink * sink)
{
  auto *self = GST_VG_DETECTION_SINK (sink);
  if (self->state && self->state->owns_file && self->state->file)
    fclose (self->state->file);
  delete self->state;
  self->state = nullptr;
  return TRUE;
}

static gboolean
gst_vg_detection_sink_set_caps (GstBaseSink * sink, GstCaps * caps)
{
  auto *self = GST_VG_DETECTION_SINK (sink);
  const GstStructure *s = gst_caps_get_structure (caps, 0);
  if (!gst_structure_get_int (s, "width", &self->state->width)
      || !gst_structure_get_int (s, "height", &self->state->height)) {
    GST_ELEMENT_ERROR (self, CORE, NEGOTIATION, ("caps without width and height"),
        ("%" GST_PTR_FORMAT, caps));
    return FALSE;
  }
  return TRUE;
}

static GstFlowReturn
gst_vg_detection_sink_render (GstBaseSink * sink, GstBuffer * buffer)
{
  auto *self = GST_VG_DETECTION_SINK (sink);
  SinkState & state = *self->state;

  GST_OBJECT_LOCK (self);
  const GstVgSinkLevel level = self->settings.level;
  GST_OBJECT_UNLOCK (self);

  const VgAnalysisMeta *meta = gst_buffer_get_vg_analysis_meta (buffer);
  const bool has_lanes = meta && vg_analysis_meta_has_stage (meta, VG_STAGE_LANES);
  if ((!meta || !vg_analysis_meta_has_stage (meta, VG_STAGE_PATTERNS)) && !has_lanes
      && !state.warned_no_matcher) {
    state.warned_no_matcher = true;
    GST_ELEMENT_WARNING (self, STREAM, FORMAT,
        ("No detections on the frames: add vglandingdetector (or vgpatternmatcher) "
            "upstream"), (nullptr));
  }

  const GstClockTime pts = GST_BUFFER_PTS (buffer);
  std::string &out = state.line;
  out = "{\"frame\": " + std::to_string (state.frame) + ", \"pts_ns\": ";
  out += GST_CLOCK_TIME_IS_VALID (pts) ? std::to_string (pts) : std::string ("null");
  out += ", \"width\": " + std::to_string (state.width) +
      ", \"height\": " + std::to_string (state.height);
  const VgPoseMeta *pose_meta = gst_buffer_get_vg_pose_meta (buffer);
  append_detections (out, meta, pose_meta);
  append_target (out, pose_meta);
  gint rx, ry, rw, rh;
  if (vg_analysis_meta_get_search_region (meta, &rx, &ry, &rw, &rh))
    out += ", \"search_region\": [" + std::to_string (rx) + ", " + std::to_string (ry) + ", " +
        std::to_string (rw) + ", " + std::to_string (rh) + "]";
  if (has_lanes)
    append_lanes (out, meta);
  if (level == GST_VG_SINK_LEVEL_ALL)
    append_intermediates (out, meta);
  out += "}\n";

  if (fwrite (out.data (), 1, out.size (), state.file) != out.size ()
      || fflush (state.file) != 0) {
    GST_ELEMENT_ERROR (self, RESOURCE, WRITE, ("Could not write the detections: %s",
            g_strerror (errno)), (nullptr));
    return GST_FLOW_ERROR;
  }
  gst_element_post_message (GST_ELEMENT (self),
      detections_message (self, state.frame, pts, meta));
  state.frame++;
  return GST_FLOW_OK;
}

/* ---- GObject ---- */

static void
gst_vg_detection_sink_set_property (GObject * object, guint prop_id,
    const GValue * value, GParamSpec * pspec)
{
  auto *self = GST_VG_DETECTION_SINK (object);
  GST_OBJECT_LOCK (self);
  switch (prop_id) {
    case PROP_LOCATION:
      /* The file is opened in start(): a change while running would be lost. */
      if (GST_STATE (self) > GST_STATE_READY) {
        GST_WARNING_OBJECT (self, "location can only change in NULL or READY");
        break;
      }
      g_free (self->settings.location);
      self->settings.location = g_value_dup_string (value);
      break;
    case PROP_LEVEL:
      self->settings.level = GstVgSinkLevel (g_value_get_enum (value));
      break;
    default:
      G_OBJECT_WARN_INVALID_PROPERTY_ID (object, prop_id, pspec);
      break;
  }
  GST_OBJECT_UNLOCK (self);
}

static void
gst_vg_detection_sink_get_property (GObject * object, guint prop_id, GValue * value,
    GParamSpec * pspec)
{
  auto *self = GST_VG_DETECTION_SINK (object);
  GST_OBJECT_LOCK (self);
  switch (prop_id) {
    case PROP_LOCATION:
      g_value_set_string (value, self->settings.location);
      break;
    case PROP_LEVEL:
      g_value_set_enum (value, self->settings.level);
      break;
    default:
      G_OBJECT_WARN_INVALID_PROPERTY_ID (object, prop_id, pspec);
      break;
  }
  GST_OBJECT_UNLOCK (self);
}

static void
gst_vg_detection_sink_finalize (GObject * object)
{
  auto *self = GST_VG_DETECTION_SINK (object);
  g_free (self->settings.location);
  G_OBJECT_CLASS (gst_vg_detection_sink_parent_class)->finalize (object);
}

static void
gst_vg_detection_sink_class_init (GstVgDetectionSinkClass * klass)
{
  auto *gobject_class = G_OBJECT_CLASS (klass);
  auto *element_class = GST_ELEMENT_CLASS (klass);
  auto *sink_class = GST_BASE_SINK_CLASS (klass);

  gobject_class->set_property = gst_vg_detection_sink_set_property;
  gobject_class->get_property = gst_vg_detection_sink_get_property;
  gobject_class->finalize = gst_vg_detection_sink_finalize;

  g_object_class_install_property (gobject_class, PROP_LOCATION,
      g_param_spec_string ("location", "Location",
          "File the JSON Lines are written to, one line a frame (- = standard output); "
          "opened when the pipeline starts. Default \"-\".", DEFAULT_LOCATION,
          GParamFlags (G_PARAM_READWRITE | G_PARAM_STATIC_STRINGS |
              GST_PARAM_MUTABLE_READY)));
  g_object_class_install_property (gobject_class, PROP_LEVEL,
      vgst::param_enum ("level", "Level", "What each line holds",
          GST_TYPE_VG_SINK_LEVEL, DEFAULT_LEVEL));

  gst_element_class_add_static_pad_template (element_class, &sink_template);
  gst_element_class_set_static_metadata (element_class, "vguide detection sink",
      "Sink/Analyzer/Video",
      "Writes each frame's landing-pattern detections as a JSON line and posts them "
      "on the bus (element message vguide-detections)", "vguide");

  sink_class->start = GST_DEBUG_FUNCPTR (gst_vg_detection_sink_start);
  sink_class->stop = GST_DEBUG_FUNCPTR (gst_vg_detection_sink_stop);
  sink_class->set_caps = GST_DEBUG_FUNCPTR (gst_vg_detection_sink_set_caps);
  sink_class->render = GST_DEBUG_FUNCPTR (gst_vg_detection_sink_render);

  gst_type_mark_as_plugin_api (GST_TYPE_VG_SINK_LEVEL, GstPluginAPIFlags (0));
}

static void
gst_vg_detection_sink_init (GstVgDetectionSink * self)
{
  self->settings.location = g_strdup (DEFAULT_LOCATION);
  self->settings.level = DEFAULT_LEVEL;
  self->state = nullptr;
  /* A file writer: as fast as the frames come, like filesink. */
  gst_base_sink_set_sync (GST_BASE_SINK (self), FALSE);
}
