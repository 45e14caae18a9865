// vglanefinder: the ego lane of a car's forward camera (vg::LaneFinder):
// paint masks, near-field Hough lines, bird's-eye sliding windows, fits in
// metres, colour and type, steering hint; one VgLanes entry on the analysis
// meta per frame with a lane (none without: never an invented lane).
#include "elements.h"
#include "gstvglanefinder.h"
#include "vgcommon.h"
#include "vglanecommon.h"

#include "vision/lane_finder.h"

#include <opencv2/imgproc.hpp>

#include <cstdio>
#include <memory>
#include <new>
#include <string>

GST_DEBUG_CATEGORY_STATIC (gst_vg_lane_finder_debug);
#define GST_CAT_DEFAULT gst_vg_lane_finder_debug


enum {
  PROP_0,
  PROP_QUAD,
  PROP_VANISHING_POINT,
  PROP_WARP_LENGTH,
  PROP_LANE_WIDTH,
  PROP_CAMERA_HEIGHT,
  PROP_CAMERA_PITCH,
  PROP_FOCAL_LENGTH,
  PROP_CAMERA_NEAR,
  PROP_LANE_MASK_FIRST,  /* white-s-max .. gradient-min: vglanecommon.h */
  PROP_LANE_MASK_LAST = PROP_LANE_MASK_FIRST + vgst::kLaneMaskPropertyCount - 1,
  PROP_RIDGE_MIN,
  PROP_SMOOTHING,
  PROP_MIN_LANE_WIDTH,
  PROP_MAX_LANE_WIDTH,
  PROP_MAX_WIDTH_CHANGE,
  PROP_WEAK_LINE_RATIO,
  PROP_HOLD_FRAMES,
  PROP_HINT_RADIUS,
  PROP_HINT_OFFSET,
  PROP_STRAIGHT_RADIUS,
};

void
gst_vg_lane_finder_set_masks_func (GstVgLaneFinder * self, GstVgLaneMasksFunc func)
{
  self->masks_func = func;
}

G_DEFINE_TYPE_WITH_CODE (GstVgLaneFinder, gst_vg_lane_finder, GST_TYPE_VG_ANALYZER,
    GST_DEBUG_CATEGORY_INIT (gst_vg_lane_finder_debug, "vglanefinder", 0,
        "vguide lane finder"));
GST_ELEMENT_REGISTER_DEFINE (vglanefinder, "vglanefinder", GST_RANK_NONE,
    GST_TYPE_VG_LANE_FINDER);

/* "x,y x,y x,y x,y" (commas or spaces) -> four points; false when malformed. */
static bool
parse_quad (const std::string & text, std::array < cv::Point2f, 4 > &quad)
{
  std::string spaced = text;
  for (char &c : spaced)
    if (c == ',' || c == ';')
      c = ' ';
  float v[8];
  int used = 0;
  if (std::sscanf (spaced.c_str (), "%f %f %f %f %f %f %f %f %n", &v[0], &v[1], &v[2], &v[3],
          &v[4], &v[5], &v[6], &v[7], &used) != 8 || used != int (spaced.size ()))
    return false;
  for (int i = 0; i < 4; ++i)
    quad[i] = {v[2 * i], v[2 * i + 1]};
  return true;
}

/* The finder for frames of `size`, or an error naming the property. */
static std::unique_ptr < vg::LaneFinder >
make_finder (const LaneFinderSettings & s, cv::Size size, std::string & error)
{
  vg::BirdsEyeWarp warp;
  const double lane_width = s.options.lane_width_m;
  if (s.camera_height > 0) {
    vg::RoadCamera camera;
    camera.focal_px = s.focal_length;
    camera.height_m = s.camera_height;
    camera.pitch_deg = s.camera_pitch;
    warp = vg::warp_from_camera (size, camera, s.camera_near, s.camera_near + s.warp_length,
        lane_width, &error);
    if (!error.empty ())
      error = "camera-height, camera-pitch, focal-length, camera-near, warp-length: " + error;
  } else {
    std::array < cv::Point2f, 4 > quad;
    if (!parse_quad (s.quad, quad)) {
      error = "quad: '" + s.quad + "' is not four x,y pairs (fractions of the frame)";
      return nullptr;
    }
    float vx = 0, vy = 0;
    char extra = 0;
    if (!s.vanishing_point.empty ()) {
      if (std::sscanf (s.vanishing_point.c_str (), "%f,%f%c", &vx, &vy, &extra) != 2) {
        error = "vanishing-point: '" + s.vanishing_point + "' is not x,y (fractions of the frame)";
        return nullptr;
      }
      /* The top corners slide along the lines from the bottom ones to the
       * vanishing point, at the quad's top row. */
      const float bottom = 0.5f * (quad[0].y + quad[3].y), top = 0.5f * (quad[1].y + quad[2].y);
      if (vy >= top) {
        error = "vanishing-point: it must lie above the quad's top";
        return nullptr;
      }
      const float along = (bottom - top) / (bottom - vy);
      quad[1] = quad[0] + along * (cv::Point2f (vx, vy) - quad[0]);
      quad[2] = quad[3] + along * (cv::Point2f (vx, vy) - quad[3]);
    }
    warp = vg::warp_from_quad (size, quad, s.warp_length, lane_width, &error);
    if (!error.empty ())
      error = (s.vanishing_point.empty () ? "quad: " : "quad, vanishing-point: ") + error;
  }
  if (!error.empty ())
    return nullptr;
  return std::make_unique < vg::LaneFinder > (warp, s.options);
}

static void
gst_vg_lane_finder_set_property (GObject * object, guint prop_id, const GValue * value,
    GParamSpec * pspec)
{
  auto *self = GST_VG_LANE_FINDER (object);
  GST_OBJECT_LOCK (self);
  LaneFinderSettings & s = self->settings;
  vg::LaneMaskOptions & m = s.options.mask;
  switch (prop_id) {
    case PROP_QUAD:
      s.quad = g_value_get_string (value) ? g_value_get_string (value) : DEFAULT_QUAD;
      break;
    case PROP_VANISHING_POINT:
      s.vanishing_point = g_value_get_string (value) ? g_value_get_string (value) : "";
      break;
    case PROP_WARP_LENGTH: s.warp_length = g_value_get_double (value); break;
    case PROP_LANE_WIDTH: s.options.lane_width_m = g_value_get_double (value); break;
    case PROP_CAMERA_HEIGHT: s.camera_height = g_value_get_double (value); break;
    case PROP_CAMERA_PITCH: s.camera_pitch = g_value_get_double (value); break;
    case PROP_FOCAL_LENGTH: s.focal_length = g_value_get_double (value); break;
    case PROP_CAMERA_NEAR: s.camera_near = g_value_get_double (value); break;
    case PROP_RIDGE_MIN: s.options.ridge_min = g_value_get_int (value); break;
    case PROP_SMOOTHING: s.options.smoothing = g_value_get_double (value); break;
    case PROP_MIN_LANE_WIDTH: s.options.min_lane_width_m = g_value_get_double (value); break;
    case PROP_MAX_LANE_WIDTH: s.options.max_lane_width_m = g_value_get_double (value); break;
    case PROP_MAX_WIDTH_CHANGE: s.options.max_width_change_m = g_value_get_double (value); break;
    case PROP_WEAK_LINE_RATIO: s.options.weak_line_ratio = g_value_get_double (value); break;
    case PROP_HOLD_FRAMES: s.options.hold_frames = g_value_get_int (value); break;
    case PROP_HINT_RADIUS: s.options.hint_radius_m = g_value_get_double (value); break;
    case PROP_HINT_OFFSET: s.options.hint_offset_m = g_value_get_double (value); break;
    case PROP_STRAIGHT_RADIUS: s.options.straight_radius_m = g_value_get_double (value); break;
    default:
      if (vgst::set_lane_mask_property (m, PROP_LANE_MASK_FIRST, prop_id, value))
        break;
      G_OBJECT_WARN_INVALID_PROPERTY_ID (object, prop_id, pspec);
      GST_OBJECT_UNLOCK (self);
      return;
  }
  self->settings_version++;
  GST_OBJECT_UNLOCK (self);
}

static void
gst_vg_lane_finder_get_property (GObject * object, guint prop_id, GValue * value,
    GParamSpec * pspec)
{
  auto *self = GST_VG_LANE_FINDER (object);
  GST_OBJECT_LOCK (self);
  const LaneFinderSettings & s = self->settings;
  const vg::LaneMaskOptions & m = s.options.mask;
  switch (prop_id) {
    case PROP_QUAD: g_value_set_string (value, s.quad.c_str ()); break;
    case PROP_VANISHING_POINT: g_value_set_string (value, s.vanishing_point.c_str ()); break;
    case PROP_WARP_LENGTH: g_value_set_double (value, s.warp_length); break;
    case PROP_LANE_WIDTH: g_value_set_double (value, s.options.lane_width_m); break;
    case PROP_CAMERA_HEIGHT: g_value_set_double (value, s.camera_height); break;
    case PROP_CAMERA_PITCH: g_value_set_double (value, s.camera_pitch); break;
    case PROP_FOCAL_LENGTH: g_value_set_double (value, s.focal_length); break;
    case PROP_CAMERA_NEAR: g_value_set_double (value, s.camera_near); break;
    case PROP_RIDGE_MIN: g_value_set_int (value, s.options.ridge_min); break;
    case PROP_SMOOTHING: g_value_set_double (value, s.options.smoothing); break;
    case PROP_MIN_LANE_WIDTH: g_value_set_double (value, s.options.min_lane_width_m); break;
    case PROP_MAX_LANE_WIDTH: g_value_set_double (value, s.options.max_lane_width_m); break;
    case PROP_MAX_WIDTH_CHANGE: g_value_set_double (value, s.options.max_width_change_m); break;
    case PROP_WEAK_LINE_RATIO: g_value_set_double (value, s.options.weak_line_ratio); break;
    case PROP_HOLD_FRAMES: g_value_set_int (value, s.options.hold_frames); break;
    case PROP_HINT_RADIUS: g_value_set_double (value, s.options.hint_radius_m); break;
    case PROP_HINT_OFFSET: g_value_set_double (value, s.options.hint_offset_m); break;
    case PROP_STRAIGHT_RADIUS: g_value_set_double (value, s.options.straight_radius_m); break;
    default:
      if (!vgst::get_lane_mask_property (m, PROP_LANE_MASK_FIRST, prop_id, value))
        G_OBJECT_WARN_INVALID_PROPERTY_ID (object, prop_id, pspec);
      break;
  }
  GST_OBJECT_UNLOCK (self);
}

static void
gst_vg_lane_finder_finalize (GObject * object)
{
  auto *self = GST_VG_LANE_FINDER (object);
  self->settings.~LaneFinderSettings ();
  G_OBJECT_CLASS (gst_vg_lane_finder_parent_class)->finalize (object);
}

static gboolean
gst_vg_lane_finder_start (GstBaseTransform * trans)
{
  auto *self = GST_VG_LANE_FINDER (trans);
  self->state = new LaneFinderState ();
  return TRUE;
}

static gboolean
gst_vg_lane_finder_stop (GstBaseTransform * trans)
{
  auto *self = GST_VG_LANE_FINDER (trans);
  delete self->state;
  self->state = nullptr;
  return TRUE;
}

/* Builds the finder for the new size; a warp outside the frame is an error
 * here, naming the property, rather than on the first frame. */
static gboolean
gst_vg_lane_finder_set_info (GstVideoFilter * filter, GstCaps * in_caps, GstVideoInfo * in_info,
    GstCaps * out_caps, GstVideoInfo * out_info)
{
  auto *self = GST_VG_LANE_FINDER (filter);
  auto *parent = GST_VIDEO_FILTER_CLASS (gst_vg_lane_finder_parent_class);
  if (parent->set_info && !parent->set_info (filter, in_caps, in_info, out_caps, out_info))
    return FALSE;
  GST_OBJECT_LOCK (self);
  const LaneFinderSettings settings = self->settings;
  const guint version = self->settings_version;
  GST_OBJECT_UNLOCK (self);
  std::string error;
  auto finder = make_finder (settings,
      {GST_VIDEO_INFO_WIDTH (in_info), GST_VIDEO_INFO_HEIGHT (in_info)}, error);
  if (!finder) {
    GST_ELEMENT_ERROR (self, LIBRARY, SETTINGS, ("%s: %s", GST_ELEMENT_NAME (self),
            error.c_str ()), (nullptr));
    return FALSE;
  }
  if (self->state) {
    self->state->finder = std::move (finder);
    self->state->settings_version = version;
    ++self->state->generation;
  }
  return TRUE;
}

static void
to_meta_line (const vg::LaneLine & line, VgLaneLine & out)
{
  out.present = TRUE;
  out.color = line.color == vg::LaneColor::Yellow ? VG_LANE_COLOR_YELLOW : VG_LANE_COLOR_WHITE;
  out.type = line.type == vg::LaneType::Dashed ? VG_LANE_TYPE_DASHED : VG_LANE_TYPE_SOLID;
  out.fit_m[0] = line.fit_m.a, out.fit_m[1] = line.fit_m.b, out.fit_m[2] = line.fit_m.c;
  out.fit_px[0] = line.fit_image.a, out.fit_px[1] = line.fit_image.b, out.fit_px[2] = line.fit_image.c;
  out.n_points = std::min < guint > (VG_LANE_MAX_POINTS, line.points.size ());
  for (guint i = 0; i < out.n_points; ++i) {
    out.points[i][0] = line.points[i].x;
    out.points[i][1] = line.points[i].y;
  }
}

static GstFlowReturn
gst_vg_lane_finder_analyze (GstVgAnalyzer * analyzer, GstVideoFrame * frame,
    VgAnalysisMeta * meta)
{
  auto *self = GST_VG_LANE_FINDER (analyzer);
  LaneFinderState & state = *self->state;

  GST_OBJECT_LOCK (self);
  const bool changed = self->settings_version != state.settings_version || !state.finder;
  const LaneFinderSettings settings = changed ? self->settings : LaneFinderSettings ();
  const guint version = self->settings_version;
  GST_OBJECT_UNLOCK (self);
  if (changed) {
    std::string error;
    state.finder = make_finder (settings,
        {GST_VIDEO_FRAME_WIDTH (frame), GST_VIDEO_FRAME_HEIGHT (frame)}, error);
    state.settings_version = version;
    ++state.generation;
    if (!state.finder) {
      GST_ELEMENT_ERROR (self, LIBRARY, SETTINGS, ("%s: %s", GST_ELEMENT_NAME (self),
              error.c_str ()), (nullptr));
      return GST_FLOW_ERROR;
    }
  }

  std::optional < vg::Lanes > lanes;
  if (self->masks_func) {
    std::string error;
    if (!self->masks_func (self, frame, *state.finder, state.generation, state.view_mask,
            state.near_mask, error)) {
      GST_ELEMENT_ERROR (self, RESOURCE, FAILED, ("%s: %s", GST_ELEMENT_NAME (self),
              error.c_str ()), (nullptr));
      return GST_FLOW_ERROR;
    }
    lanes = state.finder->find_in_masks (state.view_mask, state.near_mask);
  } else {
    lanes = state.finder->find (vgst::frame_bgr (frame, state.bgr));
  }
  if (lanes) {
    VgLanes entry {};
    entry.parent = VG_ID_NONE;
    if (lanes->left)
      to_meta_line (*lanes->left, entry.left);
    if (lanes->right)
      to_meta_line (*lanes->right, entry.right);
    entry.has_radius = lanes->radius_m.has_value ();
    entry.radius_m = lanes->radius_m.value_or (0.0);
    entry.has_offset = lanes->offset_m.has_value ();
    entry.offset_m = lanes->offset_m.value_or (0.0);
    entry.hint = lanes->hint == vg::SteeringHint::Left ? VG_STEERING_LEFT
        : lanes->hint == vg::SteeringHint::Right ? VG_STEERING_RIGHT : VG_STEERING_STRAIGHT;
    entry.held = lanes->held;
    entry.score = lanes->score;
    vg_analysis_meta_add_lanes (meta, &entry);
  }
  vg_analysis_meta_mark_stage (meta, VG_STAGE_LANES);
  return GST_FLOW_OK;
}

static void
gst_vg_lane_finder_class_init (GstVgLaneFinderClass * klass)
{
  auto *gobject_class = G_OBJECT_CLASS (klass);
  auto *element_class = GST_ELEMENT_CLASS (klass);
  auto *trans_class = GST_BASE_TRANSFORM_CLASS (klass);
  auto *filter_class = GST_VIDEO_FILTER_CLASS (klass);
  auto *analyzer_class = GST_VG_ANALYZER_CLASS (klass);

  gobject_class->set_property = gst_vg_lane_finder_set_property;
  gobject_class->get_property = gst_vg_lane_finder_get_property;
  gobject_class->finalize = gst_vg_lane_finder_finalize;

  auto install = [&](guint id, GParamSpec * spec) {
    g_object_class_install_property (gobject_class, id, spec);
  };
  install (PROP_QUAD, g_param_spec_string ("quad", "Quad",
          "The bird's-eye warp's source: a rectangle on the road one lane wide, as "
          "'x,y x,y x,y x,y' fractions of the frame (0..1): bottom-left, top-left, top-right, "
          "bottom-right; its bottom corners on the lane's lines near the car. Used when "
          "camera-height is 0. Default: '" DEFAULT_QUAD "' (a centred dash camera)",
          DEFAULT_QUAD, VG_PARAM_FLAGS));
  install (PROP_VANISHING_POINT, g_param_spec_string ("vanishing-point", "Vanishing point",
          "Where the lane's lines meet, 'x,y' fractions of the frame: the quad's top corners "
          "are then put on the lines from its bottom corners to it (the region of interest "
          "becomes the trapezoid up to the quad's top row). Default: '' (the quad as given)",
          DEFAULT_VANISHING_POINT, VG_PARAM_FLAGS));
  install (PROP_WARP_LENGTH, vgst::param_double ("warp-length", "Warp length",
          "Metres of road from the bottom to the top of the quad (or from camera-near on): "
          "sets the metres per bird's-eye pixel along the road", 1.0, 200.0, DEFAULT_WARP_LENGTH));
  install (PROP_LANE_WIDTH, vgst::param_double ("lane-width", "Lane width",
          "Width in metres of the lane the quad spans: sets the metres per bird's-eye pixel "
          "across the road", 2.0, 6.0, DEFAULT_LANE_WIDTH));
  install (PROP_CAMERA_HEIGHT, vgst::param_double ("camera-height", "Camera height",
          "Metres above the road; > 0: the warp comes from camera-height, camera-pitch, "
          "focal-length and camera-near instead of quad", 0.0, 10.0, DEFAULT_CAMERA_HEIGHT));
  install (PROP_CAMERA_PITCH, vgst::param_double ("camera-pitch", "Camera pitch",
          "Degrees the camera looks down from horizontal", -30.0, 60.0, DEFAULT_CAMERA_PITCH));
  install (PROP_FOCAL_LENGTH, vgst::param_double ("focal-length", "Focal length",
          "Focal length in pixels of the frame", 50.0, 20000.0, DEFAULT_FOCAL_LENGTH));
  install (PROP_CAMERA_NEAR, vgst::param_double ("camera-near", "Camera near",
          "Metres ahead of the camera where the camera warp begins", 0.5, 100.0,
          DEFAULT_CAMERA_NEAR));
  vgst::install_lane_mask_properties (gobject_class, PROP_LANE_MASK_FIRST, "");
  install (PROP_RIDGE_MIN, vgst::param_int ("ridge-min", "Ridge min",
          "In the bird's-eye view, also count as paint pixels brighter by at least this (HSV V) "
          "than the road 0.3 m to their left and right alike: paint in shadow, on pale concrete; "
          "0 = colour masks only", 0, 255, kDefaults.ridge_min));
  install (PROP_SMOOTHING, vgst::param_double ("smoothing", "Smoothing",
          "Weight of the new frame's fit in the exponential average over frames (1 = no "
          "smoothing)", 0.01, 1.0, kDefaults.smoothing));
  install (PROP_MIN_LANE_WIDTH, vgst::param_double ("min-lane-width", "Minimum lane width",
          "A pair of lines is a lane when they are at least this far apart (metres) at the near "
          "edge, the middle and the far edge of the bird's-eye view", 0.5, 20.0,
          kDefaults.min_lane_width_m));
  install (PROP_MAX_LANE_WIDTH, vgst::param_double ("max-lane-width", "Maximum lane width",
          "...and at most this far (metres)", 0.5, 20.0, kDefaults.max_lane_width_m));
  install (PROP_MAX_WIDTH_CHANGE, vgst::param_double ("max-width-change", "Maximum width change",
          "Parallelism: the lane's width may change by at most this (metres) between the near "
          "and the far edge of the view", 0.0, 20.0, kDefaults.max_width_change_m));
  install (PROP_WEAK_LINE_RATIO, vgst::param_double ("weak-line-ratio", "Weak line ratio",
          "A line with under this share of the other line's paint pixels, or of its stretch of "
          "rows, takes the other's shape (lines are parallel), placed on its own paint; 0 = "
          "each line its own fit", 0.0, 1.0, kDefaults.weak_line_ratio));
  install (PROP_HOLD_FRAMES, vgst::param_int ("hold-frames", "Hold frames",
          "Frames the last good lane is reported (held: true) when none is found", 0, 1000,
          kDefaults.hold_frames));
  install (PROP_HINT_RADIUS, vgst::param_double ("hint-radius", "Hint radius",
          "Bends tighter than this many metres give the hint left or right", 10.0, 100000.0,
          kDefaults.hint_radius_m));
  install (PROP_HINT_OFFSET, vgst::param_double ("hint-offset", "Hint offset",
          "Offsets from the lane centre larger than this many metres give the hint back "
          "towards it", 0.05, 5.0, kDefaults.hint_offset_m));
  install (PROP_STRAIGHT_RADIUS, vgst::param_double ("straight-radius", "Straight radius",
          "Radii above this many metres are reported as straight (radius_m null)", 100.0,
          1000000.0, kDefaults.straight_radius_m));

  gst_element_class_set_static_metadata (element_class, "vguide lane finder",
      "Filter/Analyzer/Video",
      "Finds the ego lane's lines of a forward road camera: fits in metres, curvature radius, "
      "offset, colour, type and a steering hint on the analysis meta", "vguide");

  trans_class->start = GST_DEBUG_FUNCPTR (gst_vg_lane_finder_start);
  trans_class->stop = GST_DEBUG_FUNCPTR (gst_vg_lane_finder_stop);
  filter_class->set_info = GST_DEBUG_FUNCPTR (gst_vg_lane_finder_set_info);
  analyzer_class->analyze = GST_DEBUG_FUNCPTR (gst_vg_lane_finder_analyze);
}

static void
gst_vg_lane_finder_init (GstVgLaneFinder * self)
{
  /* GObject zeroes the instance but runs no constructor: the settings hold
   * std::strings, so they are built here and destroyed in finalize. */
  new (&self->settings) LaneFinderSettings ();
  self->settings_version = 0;
  self->state = nullptr;
  self->masks_func = nullptr;
}
