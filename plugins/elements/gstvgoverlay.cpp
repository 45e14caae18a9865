// vgoverlay: draws what the analysis meta holds on the frame itself.
#include "elements.h"
#include "gstvganalyzer.h"
#include "vgcommon.h"

#include <opencv2/imgproc.hpp>

#include <cmath>
#include <string>
#include <vector>

GST_DEBUG_CATEGORY_STATIC (gst_vg_overlay_debug);
#define GST_CAT_DEFAULT gst_vg_overlay_debug

#define GST_TYPE_VG_OVERLAY (gst_vg_overlay_get_type ())
G_DECLARE_FINAL_TYPE (GstVgOverlay, gst_vg_overlay, GST, VG_OVERLAY, GstVgAnalyzer)

typedef enum {
  GST_VG_LAYER_ELLIPSES = 1 << 0,
  GST_VG_LAYER_SEGMENTS = 1 << 1,
  GST_VG_LAYER_LINES = 1 << 2,
  GST_VG_LAYER_INTERSECTIONS = 1 << 3,
  GST_VG_LAYER_DETECTIONS = 1 << 4,
  GST_VG_LAYER_LANES = 1 << 5,
  GST_VG_LAYER_SEARCH_REGION = 1 << 6,
} GstVgLayers;

#define GST_TYPE_VG_LAYERS (gst_vg_layers_get_type ())
static GType gst_vg_layers_get_type (void);

#define DEFAULT_LAYERS \
  guint (GST_VG_LAYER_ELLIPSES | GST_VG_LAYER_LINES | GST_VG_LAYER_INTERSECTIONS | \
      GST_VG_LAYER_DETECTIONS | GST_VG_LAYER_LANES | GST_VG_LAYER_SEARCH_REGION)
#define DEFAULT_THICKNESS 2

enum {
  PROP_0,
  PROP_LAYERS,
  PROP_THICKNESS,
};

struct Settings {
  guint layers;
  gint thickness;
};

struct _GstVgOverlay {
  GstVgAnalyzer parent;

  Settings settings;  /* under the object lock */
};

G_DEFINE_TYPE_WITH_CODE (GstVgOverlay, gst_vg_overlay, GST_TYPE_VG_ANALYZER,
    GST_DEBUG_CATEGORY_INIT (gst_vg_overlay_debug, "vgoverlay", 0, "vguide overlay"));
GST_ELEMENT_REGISTER_DEFINE (vgoverlay, "vgoverlay", GST_RANK_NONE, GST_TYPE_VG_OVERLAY);

static GType
gst_vg_layers_get_type (void)
{
  static GType type = 0;
  static const GFlagsValue values[] = {
    {GST_VG_LAYER_ELLIPSES, "The rings (yellow)", "ellipses"},
    {GST_VG_LAYER_SEGMENTS, "The edge segments (blue)", "segments"},
    {GST_VG_LAYER_LINES, "The joined lines (green)", "lines"},
    {GST_VG_LAYER_INTERSECTIONS, "The lines' intersections (magenta)", "intersections"},
    {GST_VG_LAYER_LANES, "The ego lane: its area filled (green), its lines, the curvature radius, "
        "the offset and the steering hint", "lanes"},
    {GST_VG_LAYER_DETECTIONS, "Each detection's centre, heading arrow and score (red)",
        "detections"},
    {GST_VG_LAYER_SEARCH_REGION, "The region a tracker had the stages search (cyan), when "
        "they did not search the whole frame", "search-region"},
    {0, nullptr, nullptr},
  };
  if (g_once_init_enter (&type))
    g_once_init_leave (&type, g_flags_register_static ("GstVgOverlayLayers", values));
  return type;
}

/* ---- drawing on any of the formats ---- */

/* One plane to draw on, at `scale` of the frame's size, and how a colour
 * given as RGB is written in it. */
struct Plane {
  cv::Mat mat;
  double scale;
  enum Kind { Rgb, Bgr, Rgba, Bgra, Luma, ChromaU, ChromaV, ChromaUV } kind;

  cv::Scalar colour (cv::Scalar rgb) const {
    const double r = rgb[0], g = rgb[1], b = rgb[2];
    /* BT.601 limited range, as videotestsrc and most cameras. */
    const double y = 16 + 0.257 * r + 0.504 * g + 0.098 * b;
    const double u = 128 - 0.148 * r - 0.291 * g + 0.439 * b;
    const double v = 128 + 0.439 * r - 0.368 * g - 0.071 * b;
    switch (kind) {
      case Rgb: return {r, g, b};
      case Bgr: return {b, g, r};
      case Rgba: return {r, g, b, 255};
      case Bgra: return {b, g, r, 255};
      case Luma: return {y};
      case ChromaU: return {u};
      case ChromaV: return {v};
      case ChromaUV: return {u, v};
    }
    return {};
  }
};

static std::vector<Plane>
planes_of (GstVideoFrame * frame)
{
  const int w = GST_VIDEO_FRAME_WIDTH (frame), h = GST_VIDEO_FRAME_HEIGHT (frame);
  auto plane = [frame] (int p, int rows, int cols, int type) {
    return cv::Mat (rows, cols, type, GST_VIDEO_FRAME_PLANE_DATA (frame, p),
        size_t (GST_VIDEO_FRAME_PLANE_STRIDE (frame, p)));
  };
  const int cw = GST_VIDEO_FRAME_COMP_WIDTH (frame, 1);
  const int ch = GST_VIDEO_FRAME_COMP_HEIGHT (frame, 1);
  switch (GST_VIDEO_FRAME_FORMAT (frame)) {
    case GST_VIDEO_FORMAT_RGB:
      return {{plane (0, h, w, CV_8UC3), 1.0, Plane::Rgb}};
    case GST_VIDEO_FORMAT_BGR:
      return {{plane (0, h, w, CV_8UC3), 1.0, Plane::Bgr}};
    case GST_VIDEO_FORMAT_RGBA:
    case GST_VIDEO_FORMAT_RGBx:
      return {{plane (0, h, w, CV_8UC4), 1.0, Plane::Rgba}};
    case GST_VIDEO_FORMAT_BGRA:
    case GST_VIDEO_FORMAT_BGRx:
      return {{plane (0, h, w, CV_8UC4), 1.0, Plane::Bgra}};
    case GST_VIDEO_FORMAT_GRAY8:
      return {{plane (0, h, w, CV_8UC1), 1.0, Plane::Luma}};
    case GST_VIDEO_FORMAT_I420:
      return {{plane (0, h, w, CV_8UC1), 1.0, Plane::Luma},
          {plane (1, ch, cw, CV_8UC1), 0.5, Plane::ChromaU},
          {plane (2, ch, cw, CV_8UC1), 0.5, Plane::ChromaV}};
    case GST_VIDEO_FORMAT_NV12:
      return {{plane (0, h, w, CV_8UC1), 1.0, Plane::Luma},
          {plane (1, ch, cw, CV_8UC2), 0.5, Plane::ChromaUV}};
    default:
      return {};
  }
}

/* Sub-pixel drawing: OpenCV's fixed-point coordinates with 4 fractional bits. */
constexpr int kShift = 4;
static cv::Point
fixed (cv::Point2f p, double scale)
{
  return {int (std::lround (p.x * scale * (1 << kShift))),
      int (std::lround (p.y * scale * (1 << kShift)))};
}

struct Canvas {
  std::vector<Plane> planes;
  int thickness;

  int width (const Plane & p) const {
    return std::max (1, int (std::lround (thickness * p.scale)));
  }
  void line (cv::Point2f a, cv::Point2f b, cv::Scalar rgb) {
    for (Plane & p : planes)
      cv::line (p.mat, fixed (a, p.scale), fixed (b, p.scale), p.colour (rgb), width (p),
          cv::LINE_AA, kShift);
  }
  void arrow (cv::Point2f a, cv::Point2f b, cv::Scalar rgb) {
    for (Plane & p : planes)
      cv::arrowedLine (p.mat, fixed (a, p.scale), fixed (b, p.scale), p.colour (rgb),
          width (p), cv::LINE_AA, kShift, 0.2);
  }
  void circle (cv::Point2f c, float r, cv::Scalar rgb, bool filled = false) {
    for (Plane & p : planes)
      cv::circle (p.mat, fixed (c, p.scale), int (std::lround (r * p.scale * (1 << kShift))),
          p.colour (rgb), filled ? cv::FILLED : width (p), cv::LINE_AA, kShift);
  }
  void ellipse (cv::Point2f c, cv::Size2f axes, float angle, cv::Scalar rgb) {
    for (Plane & p : planes)
      cv::ellipse (p.mat, fixed (c, p.scale),
          cv::Size (int (std::lround (0.5 * axes.width * p.scale * (1 << kShift))),
              int (std::lround (0.5 * axes.height * p.scale * (1 << kShift)))),
          angle, 0, 360, p.colour (rgb), width (p), cv::LINE_AA, kShift);
  }
  /* A polygon blended over the frame at `alpha`, so the road stays visible. */
  void fill (const std::vector<cv::Point2f> & polygon, cv::Scalar rgb, double alpha) {
    for (Plane & p : planes) {
      std::vector<cv::Point> scaled;
      for (const auto & q : polygon)
        scaled.emplace_back (int (std::lround (q.x * p.scale)), int (std::lround (q.y * p.scale)));
      const cv::Rect box = cv::boundingRect (scaled) & cv::Rect (0, 0, p.mat.cols, p.mat.rows);
      if (box.empty ())
        continue;
      cv::Mat area = p.mat (box), painted = area.clone ();
      for (auto & q : scaled)
        q -= box.tl ();
      cv::fillPoly (painted, std::vector<std::vector<cv::Point>> {scaled}, p.colour (rgb),
          cv::LINE_AA);
      cv::addWeighted (painted, alpha, area, 1.0 - alpha, 0.0, area);
    }
  }
  void text (const std::string & s, cv::Point2f at, cv::Scalar rgb) {
    for (Plane & p : planes)
      cv::putText (p.mat, s, cv::Point (int (at.x * p.scale), int (at.y * p.scale)),
          cv::FONT_HERSHEY_SIMPLEX, 0.5 * p.scale, p.colour (rgb), width (p), cv::LINE_AA);
  }
};

static const cv::Scalar kYellow (255, 220, 0), kBlue (40, 120, 255), kGreen (0, 220, 0),
    kMagenta (255, 0, 255), kRed (255, 30, 30);

/* The ego lane: the area between the lines, the lines in their paint's
 * colour, and the radius, offset and hint as text in the top-left corner. */
static void
draw_lanes (Canvas & canvas, const VgAnalysisMeta * meta)
{
  static const cv::Scalar kLaneArea (0, 200, 80), kWhitePaint (240, 240, 240),
      kYellowPaint (255, 200, 0), kText (255, 255, 255);
  for (guint i = 0; i < vg_analysis_meta_n_lanes (meta); ++i) {
    const VgLanes *lanes = vg_analysis_meta_get_lanes (meta, i);
    auto points = [] (const VgLaneLine & line) {
      std::vector<cv::Point2f> out;
      for (guint p = 0; p < line.n_points; ++p)
        out.emplace_back (line.points[p][0], line.points[p][1]);
      return out;
    };
    const auto left = points (lanes->left), right = points (lanes->right);
    if (!left.empty () && !right.empty ()) {
      std::vector<cv::Point2f> area (left);
      area.insert (area.end (), right.rbegin (), right.rend ());
      canvas.fill (area, kLaneArea, 0.3);
    }
    for (const VgLaneLine *line : {&lanes->left, &lanes->right}) {
      const auto pts = points (*line);
      const cv::Scalar paint = line->color == VG_LANE_COLOR_YELLOW ? kYellowPaint : kWhitePaint;
      for (size_t p = 1; p < pts.size (); ++p)
        if (line->type == VG_LANE_TYPE_SOLID || p % 2)
          canvas.line (pts[p - 1], pts[p], paint);
    }
    char text[96];
    if (lanes->has_radius)
      g_snprintf (text, sizeof text, "Radius of curvature = %.0f m", lanes->radius_m);
    else
      g_snprintf (text, sizeof text, "Radius of curvature = straight");
    canvas.text (text, {12.f, 24.f}, kText);
    if (lanes->has_offset) {
      g_snprintf (text, sizeof text, "Vehicle is %.2f m %s of centre", std::abs (lanes->offset_m),
          lanes->offset_m >= 0 ? "right" : "left");
      canvas.text (text, {12.f, 46.f}, kText);
    }
    g_snprintf (text, sizeof text, "Steer %s%s", vg_steering_hint_to_string (lanes->hint),
        lanes->held ? " (held)" : "");
    canvas.text (text, {12.f, 68.f}, kText);
  }
}

static void
draw (Canvas & canvas, const VgAnalysisMeta * meta, guint layers)
{
  gint rx, ry, rw, rh;
  if ((layers & GST_VG_LAYER_SEARCH_REGION) && vg_analysis_meta_get_search_region (meta, &rx, &ry, &rw, &rh)) {
    const cv::Scalar cyan (0, 220, 255);
    const cv::Point2f a {float (rx), float (ry)}, b {float (rx + rw - 1), float (ry + rh - 1)};
    canvas.line (a, {b.x, a.y}, cyan);
    canvas.line ({b.x, a.y}, b, cyan);
    canvas.line (b, {a.x, b.y}, cyan);
    canvas.line ({a.x, b.y}, a, cyan);
  }
  if (layers & GST_VG_LAYER_LANES)
    draw_lanes (canvas, meta);
  if (layers & GST_VG_LAYER_ELLIPSES)
    for (guint i = 0; i < vg_analysis_meta_n_ellipses (meta); ++i) {
      const VgEllipse *e = vg_analysis_meta_get_ellipse (meta, i);
      canvas.ellipse ({e->cx, e->cy}, {e->width, e->height}, e->angle_deg, kYellow);
    }
  if (layers & GST_VG_LAYER_SEGMENTS)
    for (guint i = 0; i < vg_analysis_meta_n_segments (meta); ++i) {
      const VgSegment *s = vg_analysis_meta_get_segment (meta, i);
      canvas.line ({s->x0, s->y0}, {s->x1, s->y1}, kBlue);
    }
  if (layers & GST_VG_LAYER_LINES)
    for (guint i = 0; i < vg_analysis_meta_n_lines (meta); ++i) {
      const VgLine *l = vg_analysis_meta_get_line (meta, i);
      canvas.line ({l->x0, l->y0}, {l->x1, l->y1}, kGreen);
    }
  if (layers & GST_VG_LAYER_INTERSECTIONS)
    for (guint i = 0; i < vg_analysis_meta_n_intersections (meta); ++i) {
      const VgIntersection *x = vg_analysis_meta_get_intersection (meta, i);
      canvas.circle ({x->x, x->y}, 3.f, kMagenta, true);
    }
  if (layers & GST_VG_LAYER_DETECTIONS)
    for (guint i = 0; i < vg_analysis_meta_n_detections (meta); ++i) {
      const VgDetection *d = vg_analysis_meta_get_detection (meta, i);
      const cv::Point2f c (d->x, d->y);
      const float r = d->has_radius ? d->radius_px : 40.f;
      canvas.circle (c, 4.f, kRed, true);
      if (d->has_heading) {
        const float h = d->heading_deg * float (CV_PI) / 180.f;
        canvas.arrow (c, c + r * cv::Point2f (std::sin (h), -std::cos (h)), kRed);
      }
      char label[64];
      g_snprintf (label, sizeof label, "%s %.2f", vg_pattern_to_string (d->pattern),
          double (d->score));
      canvas.text (label, c + cv::Point2f (8.f, -8.f), kRed);
    }
}

static GstFlowReturn
gst_vg_overlay_analyze (GstVgAnalyzer * analyzer, GstVideoFrame * frame,
    VgAnalysisMeta * meta)
{
  auto *self = GST_VG_OVERLAY (analyzer);
  GST_OBJECT_LOCK (self);
  const Settings settings = self->settings;
  GST_OBJECT_UNLOCK (self);

  Canvas canvas{planes_of (frame), settings.thickness};
  draw (canvas, meta, settings.layers);
  return GST_FLOW_OK;
}

/* ---- GObject ---- */

static void
gst_vg_overlay_set_property (GObject * object, guint prop_id, const GValue * value,
    GParamSpec * pspec)
{
  auto *self = GST_VG_OVERLAY (object);
  GST_OBJECT_LOCK (self);
  switch (prop_id) {
    case PROP_LAYERS:
      self->settings.layers = g_value_get_flags (value);
      break;
    case PROP_THICKNESS:
      self->settings.thickness = g_value_get_int (value);
      break;
    default:
      G_OBJECT_WARN_INVALID_PROPERTY_ID (object, prop_id, pspec);
      break;
  }
  GST_OBJECT_UNLOCK (self);
}

static void
gst_vg_overlay_get_property (GObject * object, guint prop_id, GValue * value,
    GParamSpec * pspec)
{
  auto *self = GST_VG_OVERLAY (object);
  GST_OBJECT_LOCK (self);
  switch (prop_id) {
    case PROP_LAYERS:
      g_value_set_flags (value, self->settings.layers);
      break;
    case PROP_THICKNESS:
      g_value_set_int (value, self->settings.thickness);
      break;
    default:
      G_OBJECT_WARN_INVALID_PROPERTY_ID (object, prop_id, pspec);
      break;
  }
  GST_OBJECT_UNLOCK (self);
}

static void
gst_vg_overlay_class_init (GstVgOverlayClass * klass)
{
  auto *gobject_class = G_OBJECT_CLASS (klass);
  auto *element_class = GST_ELEMENT_CLASS (klass);
  auto *analyzer_class = GST_VG_ANALYZER_CLASS (klass);

  gobject_class->set_property = gst_vg_overlay_set_property;
  gobject_class->get_property = gst_vg_overlay_get_property;

  g_object_class_install_property (gobject_class, PROP_LAYERS,
      vgst::param_flags ("layers", "Layers", "What is drawn", GST_TYPE_VG_LAYERS,
          DEFAULT_LAYERS));
  g_object_class_install_property (gobject_class, PROP_THICKNESS,
      vgst::param_int ("thickness", "Thickness", "Width in px of the lines drawn", 1, 16,
          DEFAULT_THICKNESS));

  gst_element_class_set_static_metadata (element_class, "vguide overlay",
      "Filter/Effect/Video",
      "Draws the landing analysis (rings, segments, lines, intersections, detections) "
      "on the frame", "vguide");

  analyzer_class->writes_pixels = TRUE;
  analyzer_class->analyze = GST_DEBUG_FUNCPTR (gst_vg_overlay_analyze);

  gst_type_mark_as_plugin_api (GST_TYPE_VG_LAYERS, GstPluginAPIFlags (0));
}

static void
gst_vg_overlay_init (GstVgOverlay * self)
{
  self->settings.layers = DEFAULT_LAYERS;
  self->settings.thickness = DEFAULT_THICKNESS;
}
