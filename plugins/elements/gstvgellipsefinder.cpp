// vgellipsefinder: stage 2. Rings in the mask vgbinarize put on the meta
// (and far, thin rings in a fine mask of the frame: small-ring-radius).
#include "elements.h"
#include "gstvgellipsefinder.h"
#include "vgcommon.h"

#include "vision/ellipse_finder.h"

GST_DEBUG_CATEGORY_STATIC (gst_vg_ellipse_finder_debug);
#define GST_CAT_DEFAULT gst_vg_ellipse_finder_debug

static constexpr vg::EllipseParams kDefaults{};
#define DEFAULT_MIN_RADIUS kDefaults.min_radius
#define DEFAULT_MAX_RADIUS kDefaults.max_radius
#define DEFAULT_AREA_TOLERANCE kDefaults.area_tolerance
#define DEFAULT_MAX_AXIS_RATIO kDefaults.max_axis_ratio
#define DEFAULT_MAX_ELLIPSES kDefaults.max_ellipses
#define DEFAULT_SMALL_RING_RADIUS kDefaults.small_ring_radius
#define DEFAULT_SMALL_RING_BLOCK kDefaults.small_ring_block
#define DEFAULT_SMALL_RING_NOISE_FACTOR kDefaults.small_ring_noise_factor
#define DEFAULT_SMALL_RING_MIN_OFFSET kDefaults.small_ring_min_offset
#define DEFAULT_SMALL_RING_SEEDS kDefaults.small_ring_seeds
#define DEFAULT_SMALL_RING_PAPERS kDefaults.small_ring_papers

enum {
  PROP_0,
  PROP_MIN_RADIUS,
  PROP_MAX_RADIUS,
  PROP_AREA_TOLERANCE,
  PROP_MAX_AXIS_RATIO,
  PROP_MAX_ELLIPSES,
  PROP_SMALL_RING_RADIUS,
  PROP_SMALL_RING_BLOCK,
  PROP_SMALL_RING_NOISE_FACTOR,
  PROP_SMALL_RING_MIN_OFFSET,
  PROP_SMALL_RING_SEEDS,
  PROP_SMALL_RING_PAPERS,
};

void
gst_vg_ellipse_finder_set_pockets_func (GstVgEllipseFinder * self, GstVgPocketsFunc func)
{
  self->pockets_func = func;
}

void
gst_vg_ellipse_finder_set_rings_func (GstVgEllipseFinder * self, GstVgRingsFunc func)
{
  self->rings_func = func;
}

void
gst_vg_ellipse_finder_set_refit_func (GstVgEllipseFinder * self, GstVgRefitFunc func)
{
  self->refit_func = func;
}

void
gst_vg_ellipse_finder_set_pockets_launch_func (GstVgEllipseFinder * self, GstVgPocketsLaunchFunc func)
{
  self->pockets_launch_func = func;
}

G_DEFINE_TYPE_WITH_CODE (GstVgEllipseFinder, gst_vg_ellipse_finder, GST_TYPE_VG_ANALYZER,
    GST_DEBUG_CATEGORY_INIT (gst_vg_ellipse_finder_debug, "vgellipsefinder", 0,
        "vguide ellipse stage"));
GST_ELEMENT_REGISTER_DEFINE (vgellipsefinder, "vgellipsefinder", GST_RANK_NONE,
    GST_TYPE_VG_ELLIPSE_FINDER);

static void
gst_vg_ellipse_finder_set_property (GObject * object, guint prop_id,
    const GValue * value, GParamSpec * pspec)
{
  auto *self = GST_VG_ELLIPSE_FINDER (object);
  GST_OBJECT_LOCK (self);
  switch (prop_id) {
    case PROP_MIN_RADIUS:
      self->settings.min_radius = g_value_get_float (value);
      break;
    case PROP_MAX_RADIUS:
      self->settings.max_radius = g_value_get_float (value);
      break;
    case PROP_AREA_TOLERANCE:
      self->settings.area_tolerance = g_value_get_float (value);
      break;
    case PROP_MAX_AXIS_RATIO:
      self->settings.max_axis_ratio = g_value_get_float (value);
      break;
    case PROP_MAX_ELLIPSES:
      self->settings.max_ellipses = g_value_get_int (value);
      break;
    case PROP_SMALL_RING_RADIUS:
      self->settings.small_ring_radius = g_value_get_float (value);
      break;
    case PROP_SMALL_RING_BLOCK:
      self->settings.small_ring_block = g_value_get_int (value) | 1;
      break;
    case PROP_SMALL_RING_NOISE_FACTOR:
      self->settings.small_ring_noise_factor = g_value_get_float (value);
      break;
    case PROP_SMALL_RING_MIN_OFFSET:
      self->settings.small_ring_min_offset = g_value_get_float (value);
      break;
    case PROP_SMALL_RING_SEEDS:
      self->settings.small_ring_seeds = g_value_get_int (value);
      break;
    case PROP_SMALL_RING_PAPERS:
      self->settings.small_ring_papers = g_value_get_int (value);
      break;
    default:
      G_OBJECT_WARN_INVALID_PROPERTY_ID (object, prop_id, pspec);
      break;
  }
  GST_OBJECT_UNLOCK (self);
}

static void
gst_vg_ellipse_finder_get_property (GObject * object, guint prop_id, GValue * value,
    GParamSpec * pspec)
{
  auto *self = GST_VG_ELLIPSE_FINDER (object);
  GST_OBJECT_LOCK (self);
  switch (prop_id) {
    case PROP_MIN_RADIUS:
      g_value_set_float (value, self->settings.min_radius);
      break;
    case PROP_MAX_RADIUS:
      g_value_set_float (value, self->settings.max_radius);
      break;
    case PROP_AREA_TOLERANCE:
      g_value_set_float (value, self->settings.area_tolerance);
      break;
    case PROP_MAX_AXIS_RATIO:
      g_value_set_float (value, self->settings.max_axis_ratio);
      break;
    case PROP_MAX_ELLIPSES:
      g_value_set_int (value, self->settings.max_ellipses);
      break;
    case PROP_SMALL_RING_RADIUS:
      g_value_set_float (value, self->settings.small_ring_radius);
      break;
    case PROP_SMALL_RING_BLOCK:
      g_value_set_int (value, self->settings.small_ring_block);
      break;
    case PROP_SMALL_RING_NOISE_FACTOR:
      g_value_set_float (value, self->settings.small_ring_noise_factor);
      break;
    case PROP_SMALL_RING_MIN_OFFSET:
      g_value_set_float (value, self->settings.small_ring_min_offset);
      break;
    case PROP_SMALL_RING_SEEDS:
      g_value_set_int (value, self->settings.small_ring_seeds);
      break;
    case PROP_SMALL_RING_PAPERS:
      g_value_set_int (value, self->settings.small_ring_papers);
      break;
    default:
      G_OBJECT_WARN_INVALID_PROPERTY_ID (object, prop_id, pspec);
      break;
  }
  GST_OBJECT_UNLOCK (self);
}

static GstFlowReturn
gst_vg_ellipse_finder_analyze (GstVgAnalyzer * analyzer, GstVideoFrame * frame,
    VgAnalysisMeta * meta)
{
  auto *self = GST_VG_ELLIPSE_FINDER (analyzer);

  GST_OBJECT_LOCK (self);
  const vg::EllipseFinder finder (self->settings);
  GST_OBJECT_UNLOCK (self);

  const cv::Size size (GST_VIDEO_FRAME_WIDTH (frame), GST_VIDEO_FRAME_HEIGHT (frame));
  if (!vg_analysis_meta_get_mask (meta, nullptr, nullptr, nullptr, nullptr, nullptr, nullptr)) {
    GST_ELEMENT_ERROR (self, CORE, FAILED,
        ("%s needs the binary mask: add vgbinarize upstream", GST_ELEMENT_NAME (self)),
        ("the frame's analysis meta has no mask"));
    return GST_FLOW_ERROR;
  }
  /* The mask's host copy, made when a step needs it (a CUDA twin's rings
   * read it where it lies). */
  vgst::MaskView mask;
  auto host_mask = [&] () -> bool {
    if (!mask.mat ().empty () || mask.load (meta, size))
      return true;
    GST_ELEMENT_ERROR (self, RESOURCE, READ, ("%s: the mask could not be read", GST_ELEMENT_NAME (self)),
        (nullptr));
    return false;
  };
  auto fail = [&] (const std::string & error) {
    GST_ELEMENT_ERROR (self, RESOURCE, FAILED, ("%s: %s", GST_ELEMENT_NAME (self), error.c_str ()), (nullptr));
    return GST_FLOW_ERROR;
  };
  /* A tracked frame: the ring refitted where the tracker expects it; else
   * (or when that fails) the rings in the tracker's search region, or in the
   * whole frame. */
  std::vector<vg::Ellipse> ellipses;
  VgEllipse predicted;
  if (vg_analysis_meta_get_predicted_ring (meta, &predicted)) {
    vg::Ellipse p;
    p.center = {predicted.cx, predicted.cy};
    p.axes = {predicted.width, predicted.height};
    p.angle_deg = predicted.angle_deg;
    p.inner_radius = predicted.inner_radius;
    /* On another device from the mask where it lies, when there is a hook
     * and the mask is there; else the host's copy. */
    std::optional<vg::Ellipse> e;
    bool done = false, deferred = false;
    std::string error;
    if (self->refit_func && !self->refit_func (self, finder, meta, size, p, e, done, deferred, error))
      return fail (error);
    if (deferred) {
      /* Made when first read (the hook's pending): nothing to add here. */
      vg_analysis_meta_mark_stage (meta, VG_STAGE_ELLIPSES);
      GST_LOG_OBJECT (self, "the tracked ring left pending");
      return GST_FLOW_OK;
    }
    if (!done) {
      if (!host_mask ())
        return GST_FLOW_ERROR;
      e = finder.refit (mask.mat (), p);
    }
    if (e)
      ellipses.push_back (*e);
  }
  if (ellipses.empty ()) {
    const cv::Rect region = gst_vg_analyzer_search_region (meta, size);
    /* The frame's grey image feeds the small-ring search (it reads the
     * unblurred frame, not the mask). */
    const cv::Mat gray = finder.params ().small_ring_radius > 0.f
        ? gst_vg_analyzer_gray (analyzer, frame) : cv::Mat ();
    const cv::Mat g = gray.empty () ? gray : gray (region);
    std::string error;
    /* The small-ring search's first half, on another device when there is a hook. */
    auto pockets_of = [&] (vg::SmallRingPockets & pockets) -> bool {
      if (!self->pockets_func)
        pockets = finder.small_ring_pockets (g);
      else if (!self->pockets_func (self, finder, g, pockets, error))
        return false;
      return true;
    };
    if (self->rings_func) {
      /* The mask's rings on another device (the whole frame's or the search
       * region's), then the small rings; the pockets, when the device can,
       * started first and made meanwhile. */
      const bool launched = !g.empty () && self->pockets_launch_func;
      if (launched && !self->pockets_launch_func (self, finder, g, error))
        return fail (error);
      std::vector<vg::Ellipse> rings;
      if (!self->rings_func (self, finder, meta, size, region, mask, rings, error)) {
        /* Nothing left reading the frame on the device when it moves on:
         * the launched search is collected (and dropped). */
        if (launched) {
          const std::string why = error;
          vg::SmallRingPockets dropped;
          (void) pockets_of (dropped);
          error = why;
        }
        return fail (error);
      }
      const bool wanted = int (rings.size ()) < finder.params ().max_ellipses;
      vg::SmallRingPockets pockets;
      /* A launched search is collected even when not wanted. */
      if (!g.empty () && (wanted || launched) && !pockets_of (pockets))
        return fail (error);
      if (!wanted)
        pockets = {};
      ellipses = finder.run_with_rings (std::move (rings), g, pockets);
    } else {
      if (!host_mask ())
        return GST_FLOW_ERROR;
      if (self->pockets_func && !g.empty ()) {
        vg::SmallRingPockets pockets;
        if (!pockets_of (pockets))
          return fail (error);
        ellipses = finder.run_with_pockets (mask.mat ()(region), g, pockets);
      } else {
        ellipses = finder.run (mask.mat ()(region), g);
      }
    }
    for (vg::Ellipse & e : ellipses)
      e.center += cv::Point2f (float (region.x), float (region.y));
  }
  vgst::add_ellipses (meta, ellipses);
  vg_analysis_meta_mark_stage (meta, VG_STAGE_ELLIPSES);
  GST_LOG_OBJECT (self, "%zu ellipses", ellipses.size ());
  return GST_FLOW_OK;
}

static void
gst_vg_ellipse_finder_class_init (GstVgEllipseFinderClass * klass)
{
  auto *gobject_class = G_OBJECT_CLASS (klass);
  auto *element_class = GST_ELEMENT_CLASS (klass);
  auto *analyzer_class = GST_VG_ANALYZER_CLASS (klass);

  gobject_class->set_property = gst_vg_ellipse_finder_set_property;
  gobject_class->get_property = gst_vg_ellipse_finder_get_property;

  g_object_class_install_property (gobject_class, PROP_MIN_RADIUS,
      vgst::param_float ("min-radius", "Minimum radius",
          "Smallest ring kept, as the mean radius in px of its outer edge", 1.f,
          100000.f, DEFAULT_MIN_RADIUS));
  g_object_class_install_property (gobject_class, PROP_MAX_RADIUS,
      vgst::param_float ("max-radius", "Maximum radius",
          "Largest ring kept, mean outer radius in px (0 = no limit)", 0.f, 100000.f,
          DEFAULT_MAX_RADIUS));
  g_object_class_install_property (gobject_class, PROP_AREA_TOLERANCE,
      vgst::param_float ("area-tolerance", "Area tolerance",
          "A contour is a ring when its area differs from its fitted ellipse's by at "
          "most this fraction of the ellipse's", 0.f, 1.f, DEFAULT_AREA_TOLERANCE));
  g_object_class_install_property (gobject_class, PROP_MAX_AXIS_RATIO,
      vgst::param_float ("max-axis-ratio", "Maximum axis ratio",
          "Largest major/minor axis ratio kept (4 = seen up to about 75 degrees "
          "from straight above)", 1.f, 20.f, DEFAULT_MAX_AXIS_RATIO));
  g_object_class_install_property (gobject_class, PROP_MAX_ELLIPSES,
      vgst::param_int ("max-ellipses", "Maximum ellipses",
          "At most this many rings a frame, those whose area agrees best", 1, 1024,
          DEFAULT_MAX_ELLIPSES));
  g_object_class_install_property (gobject_class, PROP_SMALL_RING_RADIUS,
      vgst::param_float ("small-ring-radius", "Small-ring radius",
          "Far rings up to this mean outer radius in px are also searched for in a "
          "fine mask of the unblurred frame (a ring a pixel or two wide, which the "
          "blurred mask loses on a grainy ground, or a wider one whose stroke blur "
          "or motion broke there), its one-pixel gaps bridged where the frame is "
          "darkish: the paper pockets that ink encloses there, a ring's inside or "
          "part of it, are traced, or where the stroke is broken the ring is found "
          "from the frame's valleys around them. Costs about 0.6 ms a 640x480 "
          "frame on one core; 0 = off", 0.f, 64.f,
          DEFAULT_SMALL_RING_RADIUS));
  g_object_class_install_property (gobject_class, PROP_SMALL_RING_BLOCK,
      vgst::param_int ("small-ring-block", "Small-ring block",
          "Side in px of the fine mask's local mean (an even size is rounded up to odd)",
          3, 31, DEFAULT_SMALL_RING_BLOCK));
  g_object_class_install_property (gobject_class, PROP_SMALL_RING_NOISE_FACTOR,
      vgst::param_float ("small-ring-noise-factor", "Small-ring noise factor",
          "The fine mask's offset below the local mean: this many times the frame's "
          "median |pixel - local mean| (its grain)...", 0.f, 20.f,
          DEFAULT_SMALL_RING_NOISE_FACTOR));
  g_object_class_install_property (gobject_class, PROP_SMALL_RING_MIN_OFFSET,
      vgst::param_float ("small-ring-min-offset", "Small-ring minimum offset",
          "...and at least this many grey levels", 0.f, 255.f,
          DEFAULT_SMALL_RING_MIN_OFFSET));
  g_object_class_install_property (gobject_class, PROP_SMALL_RING_SEEDS,
      vgst::param_int ("small-ring-seeds", "Small-ring seeds",
          "Motion blur can smear a far ring's strokes into its paper so that no "
          "pocket is left: the deepest this many dark spots of the local mean (a "
          "far figure's middle) also seed the search for a ring's stroke around "
          "them, held to more rays and a darker figure than a pocket's. About "
          "0.1 ms a 640x480 frame on one core; 0 = off", 0, 64, DEFAULT_SMALL_RING_SEEDS));
  g_object_class_install_property (gobject_class, PROP_SMALL_RING_PAPERS,
      vgst::param_int ("small-ring-papers", "Small-ring papers",
          "A far pad's white paper square is brighter than the ground about it: the "
          "brightest this many such blobs are looked at, and their papers (the size of "
          "a small ring's, convex) seed the search too; where blur has left the stroke "
          "no valley, the ring the paper's second moments give is tried, kept only with "
          "a drawing's figure inside and a stroke no lighter than the paper. About 13 us "
          "a blob on one core; 0 = off", 0, 64,
          DEFAULT_SMALL_RING_PAPERS));

  gst_element_class_set_static_metadata (element_class, "vguide ellipse finder",
      "Filter/Analyzer/Video",
      "Landing stage 2: finds the rings in vgbinarize's mask", "vguide");

  analyzer_class->analyze = GST_DEBUG_FUNCPTR (gst_vg_ellipse_finder_analyze);
}

static void
gst_vg_ellipse_finder_init (GstVgEllipseFinder * self)
{
  self->settings = kDefaults;
  self->pockets_func = nullptr;
  self->pockets_launch_func = nullptr;
  self->rings_func = nullptr;
}
