// vgsegmentfinder: stage 3. Straight edge segments inside each ring, over the
// whole frame, or over the frame when the rings give nothing.
#include "elements.h"
#include "gstvgsegmentfinder.h"
#include "vgcommon.h"
#include "vgdecision.h"

#include "vision/landing_detector.h"
#include "vision/segment_finder.h"

#include <algorithm>
#include <cmath>
#include <string>

GST_DEBUG_CATEGORY_STATIC (gst_vg_segment_finder_debug);
#define GST_CAT_DEFAULT gst_vg_segment_finder_debug

static constexpr vg::SegmentParams kDefaults{};
#define DEFAULT_SCOPE kDefaults.scope
#define DEFAULT_CANNY_LOW kDefaults.canny_low
#define DEFAULT_CANNY_HIGH kDefaults.canny_high
#define DEFAULT_HOUGH_THRESHOLD kDefaults.hough_threshold
#define DEFAULT_MIN_LENGTH kDefaults.min_length
#define DEFAULT_MAX_GAP kDefaults.max_gap
#define DEFAULT_REGION_RADIUS kDefaults.region_radius
#define DEFAULT_NORMALIZED_RADIUS kDefaults.normalized_radius
#define DEFAULT_FRAME_MAX_SIDE kDefaults.frame_max_side
#define DEFAULT_FRAME_MAX_SEGMENTS kDefaults.frame_max_segments
#define DEFAULT_FRAME_MIN_EXTENT kDefaults.frame_min_extent

enum {
  PROP_0,
  PROP_SCOPE,
  PROP_CANNY_LOW,
  PROP_CANNY_HIGH,
  PROP_HOUGH_THRESHOLD,
  PROP_MIN_LENGTH,
  PROP_MAX_GAP,
  PROP_REGION_RADIUS,
  PROP_NORMALIZED_RADIUS,
  PROP_FRAME_MAX_SIDE,
  PROP_FRAME_MAX_SEGMENTS,
  PROP_FRAME_MIN_EXTENT,
  PROP_FRAME_MIN_EDGE,
  PROP_OUTLINE_SEGMENTS,
  PROP_HOUGH_ANGLE_STEP,
  PROP_THICKEN_EDGES,
  PROP_MAX_INTERIOR_ROUGHNESS,
  PROP_ROI,
  PROP_VANISHING_POINT_X,
  PROP_VANISHING_POINT_Y,
  PROP_ROI_BOTTOM_WIDTH,
  PROP_ROI_TOP,
  PROP_FRAME_HOUGH,
  PROP_SHARE_DECISION,
};

void
gst_vg_segment_finder_set_frame_edges_func (GstVgSegmentFinder * self, GstVgFrameEdgesFunc func)
{
  self->frame_edges_func = func;
}

void
gst_vg_segment_finder_set_ink_extent_func (GstVgSegmentFinder * self, GstVgInkExtentFunc func)
{
  self->ink_extent_func = func;
}

void
gst_vg_segment_finder_set_launch_func (GstVgSegmentFinder * self, GstVgSegmentLaunchFunc func,
    GstVgSegmentDoneFunc done)
{
  self->launch_func = func;
  self->done_func = done;
}

void
gst_vg_segment_finder_set_gray_window_func (GstVgSegmentFinder * self, GstVgGrayWindowFunc func,
    GstVgWholeGrayFunc whole)
{
  self->gray_window_func = func;
  self->whole_gray_func = whole;
}

void
gst_vg_segment_finder_set_tracked_decision_func (GstVgSegmentFinder * self, GstVgTrackedRoughnessFunc roughness,
    GstVgTrackedDecisionFunc decision)
{
  self->tracked_roughness_func = roughness;
  self->tracked_decision_func = decision;
}

void
gst_vg_segment_finder_set_ring_patch_pair_func (GstVgSegmentFinder * self, GstVgRingPatchPairFunc func)
{
  self->ring_patch_pair_func = func;
}

void
gst_vg_segment_finder_set_ring_patches_func (GstVgSegmentFinder * self, GstVgRingPatchesFunc func)
{
  self->ring_patches_func = func;
}

G_DEFINE_TYPE_WITH_CODE (GstVgSegmentFinder, gst_vg_segment_finder, GST_TYPE_VG_ANALYZER,
    GST_DEBUG_CATEGORY_INIT (gst_vg_segment_finder_debug, "vgsegmentfinder", 0,
        "vguide segment stage"));
GST_ELEMENT_REGISTER_DEFINE (vgsegmentfinder, "vgsegmentfinder", GST_RANK_NONE,
    GST_TYPE_VG_SEGMENT_FINDER);

GType
gst_vg_segment_scope_get_type (void)
{
  static GType type = 0;
  static const GEnumValue values[] = {
    {int (vg::SegmentScope::Ellipses), "Inside each ring only", "ellipses"},
    {int (vg::SegmentScope::Frame), "Over the whole frame only", "frame"},
    {int (vg::SegmentScope::EllipsesThenFrame),
        "Inside each ring; over the frame when there is no ring or the rings' "
          "segments match no pattern", "ellipses-then-frame"},
    {0, nullptr, nullptr},
  };
  if (g_once_init_enter (&type))
    g_once_init_leave (&type, g_enum_register_static ("GstVgSegmentScope", values));
  return type;
}

GType
gst_vg_frame_hough_get_type (void)
{
  static gsize type = 0;
  static const GEnumValue values[] = {
    {int (vg::FrameHough::Probabilistic), "OpenCV's probabilistic Hough (cv::HoughLinesP)", "probabilistic"},
    {int (vg::FrameHough::Peaks),
        "Peaks of the whole transform, each line walked (deterministic; on the GPU in vgcudasegmentfinder)",
        "peaks"},
    {0, nullptr, nullptr},
  };
  if (g_once_init_enter (&type))
    g_once_init_leave (&type, g_enum_register_static ("GstVgFrameHough", values));
  return GType (type);
}

static void
gst_vg_segment_finder_set_property (GObject * object, guint prop_id,
    const GValue * value, GParamSpec * pspec)
{
  auto *self = GST_VG_SEGMENT_FINDER (object);
  GST_OBJECT_LOCK (self);
  switch (prop_id) {
    case PROP_FRAME_HOUGH:
      self->settings.frame_hough = vg::FrameHough (g_value_get_enum (value));
      break;
    case PROP_SCOPE:
      self->settings.scope = vg::SegmentScope (g_value_get_enum (value));
      break;
    case PROP_CANNY_LOW:
      self->settings.canny_low = g_value_get_double (value);
      break;
    case PROP_CANNY_HIGH:
      self->settings.canny_high = g_value_get_double (value);
      break;
    case PROP_HOUGH_THRESHOLD:
      self->settings.hough_threshold = g_value_get_int (value);
      break;
    case PROP_MIN_LENGTH:
      self->settings.min_length = g_value_get_float (value);
      break;
    case PROP_MAX_GAP:
      self->settings.max_gap = g_value_get_float (value);
      break;
    case PROP_REGION_RADIUS:
      self->settings.region_radius = g_value_get_float (value);
      break;
    case PROP_NORMALIZED_RADIUS:
      self->settings.normalized_radius = g_value_get_int (value);
      break;
    case PROP_FRAME_MAX_SIDE:
      self->settings.frame_max_side = g_value_get_int (value);
      break;
    case PROP_FRAME_MAX_SEGMENTS:
      self->settings.frame_max_segments = g_value_get_int (value);
      break;
    case PROP_FRAME_MIN_EXTENT:
      self->settings.frame_min_extent = g_value_get_float (value);
      break;
    case PROP_FRAME_MIN_EDGE:
      self->settings.frame_min_edge = g_value_get_int (value);
      break;
    case PROP_OUTLINE_SEGMENTS:
      self->settings.outline_segments = g_value_get_boolean (value);
      break;
    case PROP_SHARE_DECISION:
      self->share_decision = g_value_get_boolean (value);
      break;
    case PROP_HOUGH_ANGLE_STEP:
      self->settings.hough_angle_step = g_value_get_double (value);
      break;
    case PROP_THICKEN_EDGES:
      self->settings.thicken_edges = g_value_get_boolean (value);
      break;
    case PROP_MAX_INTERIOR_ROUGHNESS:
      self->settings.max_interior_roughness = g_value_get_float (value);
      break;
    case PROP_ROI: {
      const char *text = g_value_get_string (value);
      std::string error;
      auto polygon = vg::parse_region (text ? text : "", error);
      if (!polygon) {
        /* Rejected like an out-of-range number: a warning, the old value kept. */
        g_warning ("%s: invalid roi \"%s\": %s; keeping \"%s\"", GST_OBJECT_NAME (self), text,
            error.c_str (), self->region->text.c_str ());
        break;
      }
      self->region->text = text ? text : "";
      self->region->polygon = std::move (*polygon);
      break;
    }
    case PROP_VANISHING_POINT_X:
      self->region->vp_x = g_value_get_float (value);
      break;
    case PROP_VANISHING_POINT_Y:
      self->region->vp_y = g_value_get_float (value);
      break;
    case PROP_ROI_BOTTOM_WIDTH:
      self->region->bottom_width = g_value_get_float (value);
      break;
    case PROP_ROI_TOP:
      self->region->top = g_value_get_float (value);
      break;
    default:
      G_OBJECT_WARN_INVALID_PROPERTY_ID (object, prop_id, pspec);
      break;
  }
  GST_OBJECT_UNLOCK (self);
}

static void
gst_vg_segment_finder_get_property (GObject * object, guint prop_id, GValue * value,
    GParamSpec * pspec)
{
  auto *self = GST_VG_SEGMENT_FINDER (object);
  GST_OBJECT_LOCK (self);
  switch (prop_id) {
    case PROP_FRAME_HOUGH:
      g_value_set_enum (value, int (self->settings.frame_hough));
      break;
    case PROP_SCOPE:
      g_value_set_enum (value, int (self->settings.scope));
      break;
    case PROP_CANNY_LOW:
      g_value_set_double (value, self->settings.canny_low);
      break;
    case PROP_CANNY_HIGH:
      g_value_set_double (value, self->settings.canny_high);
      break;
    case PROP_HOUGH_THRESHOLD:
      g_value_set_int (value, self->settings.hough_threshold);
      break;
    case PROP_MIN_LENGTH:
      g_value_set_float (value, self->settings.min_length);
      break;
    case PROP_MAX_GAP:
      g_value_set_float (value, self->settings.max_gap);
      break;
    case PROP_REGION_RADIUS:
      g_value_set_float (value, self->settings.region_radius);
      break;
    case PROP_NORMALIZED_RADIUS:
      g_value_set_int (value, self->settings.normalized_radius);
      break;
    case PROP_FRAME_MAX_SIDE:
      g_value_set_int (value, self->settings.frame_max_side);
      break;
    case PROP_FRAME_MAX_SEGMENTS:
      g_value_set_int (value, self->settings.frame_max_segments);
      break;
    case PROP_FRAME_MIN_EXTENT:
      g_value_set_float (value, self->settings.frame_min_extent);
      break;
    case PROP_FRAME_MIN_EDGE:
      g_value_set_int (value, self->settings.frame_min_edge);
      break;
    case PROP_OUTLINE_SEGMENTS:
      g_value_set_boolean (value, self->settings.outline_segments);
      break;
    case PROP_SHARE_DECISION:
      g_value_set_boolean (value, self->share_decision);
      break;
    case PROP_HOUGH_ANGLE_STEP:
      g_value_set_double (value, self->settings.hough_angle_step);
      break;
    case PROP_THICKEN_EDGES:
      g_value_set_boolean (value, self->settings.thicken_edges);
      break;
    case PROP_MAX_INTERIOR_ROUGHNESS:
      g_value_set_float (value, self->settings.max_interior_roughness);
      break;
    case PROP_ROI:
      g_value_set_string (value, self->region->text.c_str ());
      break;
    case PROP_VANISHING_POINT_X:
      g_value_set_float (value, self->region->vp_x);
      break;
    case PROP_VANISHING_POINT_Y:
      g_value_set_float (value, self->region->vp_y);
      break;
    case PROP_ROI_BOTTOM_WIDTH:
      g_value_set_float (value, self->region->bottom_width);
      break;
    case PROP_ROI_TOP:
      g_value_set_float (value, self->region->top);
      break;
    default:
      G_OBJECT_WARN_INVALID_PROPERTY_ID (object, prop_id, pspec);
      break;
  }
  GST_OBJECT_UNLOCK (self);
}

static GstFlowReturn
gst_vg_segment_finder_analyze (GstVgAnalyzer * analyzer, GstVideoFrame * frame,
    VgAnalysisMeta * meta)
{
  auto *self = GST_VG_SEGMENT_FINDER (analyzer);

  /* A tracker's search region, when there is one, else the roi properties. */
  const cv::Size size (GST_VIDEO_FRAME_WIDTH (frame), GST_VIDEO_FRAME_HEIGHT (frame));
  const cv::Rect tracked = gst_vg_analyzer_search_region (meta, size);
  GST_OBJECT_LOCK (self);
  vg::RegionPolygon region = self->region->region ();
  const vg::SegmentParams params = self->settings;
  const bool share_decision = self->share_decision;
  GST_OBJECT_UNLOCK (self);
  if (tracked.area () < size.area ()) {
    const float sx = 1.f / float (std::max (1, size.width - 1)), sy = 1.f / float (std::max (1, size.height - 1));
    const float x0 = float (tracked.x) * sx, y0 = float (tracked.y) * sy;
    const float x1 = float (tracked.x + tracked.width - 1) * sx, y1 = float (tracked.y + tracked.height - 1) * sy;
    region = {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}};
  }
  const vg::SegmentFinder finder (params, region);
  const vg::SegmentScope scope = finder.params ().scope;

  if (scope != vg::SegmentScope::Frame
      && !vg_analysis_meta_has_stage (meta, VG_STAGE_ELLIPSES)) {
    GST_ELEMENT_ERROR (self, CORE, FAILED,
        ("%s needs the rings: add vgellipsefinder upstream (or set scope=frame)",
            GST_ELEMENT_NAME (self)), ("the frame's analysis meta has no ellipse stage"));
    return GST_FLOW_ERROR;
  }

  /* The frame search: here, or its per-pixel part on another device. */
  std::string frame_error;
  /* A tracked frame on another device: only a window of its gray comes
   * down (GstVgGrayWindowFunc), made whole when something reads past it. */
  cv::Mat gray;
  cv::Rect window (0, 0, size.width, size.height);
  const bool windowed = scope == vg::SegmentScope::EllipsesThenFrame && self->gray_window_func
      && finder.reads_within_ring_read_boxes () && self->gray_window_func (self, finder, meta, size, gray, window,
          frame_error);
  /* An empty window: the tracked ring's first try is decided elsewhere
   * (GstVgTrackedDecisionFunc), nothing of the gray copied down yet. */
  const bool decided_elsewhere = windowed && window.empty () && self->tracked_roughness_func
      && self->tracked_decision_func;
  const bool may_decide_elsewhere = self->tracked_roughness_func && self->tracked_decision_func;
  if (!frame_error.empty ()) {
    GST_ELEMENT_ERROR (self, RESOURCE, FAILED, ("%s: %s", GST_ELEMENT_NAME (self),
            frame_error.c_str ()), (nullptr));
    return GST_FLOW_ERROR;
  }
  if (!windowed)
    gray = gst_vg_analyzer_gray (analyzer, frame);
  /* The gray inside `wanted` copied down, when the window does not hold it. */
  auto cover = [&] (const cv::Rect & wanted) {
    if ((wanted & window) == wanted || !frame_error.empty ())
      return;
    self->whole_gray_func (self, wanted, window, frame_error);
  };
  auto make_whole = [&] () { cover (cv::Rect (0, 0, size.width, size.height)); };
  /* The work another device queues ahead comes first, before the meta is
   * read: a tracked ring still on that device (vgcudarefit.h) is read
   * where it lies there. */
  const bool launched = scope != vg::SegmentScope::EllipsesThenFrame || !self->launch_func
      || self->launch_func (self, finder, gray, meta, size, frame_error);
  const vgst::Analysis upstream = vgst::read_analysis (meta);
  if (windowed && !decided_elsewhere) {
    /* What the rings' search and decision read (vg::ring_read_box) inside the window, or the rest comes down. */
    for (const vg::Ellipse & e : upstream.ellipses)
      if (const cv::Rect box = vg::ring_read_box (e, size); (box & window) != box) {
        GST_DEBUG_OBJECT (self, "ring %zu's read box reaches past the gray's window %dx%d+%d+%d: the whole gray",
            size_t (&e - upstream.ellipses.data ()), window.width, window.height, window.x, window.y);
        make_whole ();
        break;
      }
  }
  /* Decided elsewhere and not taken: the gray the rings' search and
   * decision read, about each of the meta's rings (vg::ring_read_box). */
  auto cover_rings = [&] () {
    cv::Rect boxes;
    for (const vg::Ellipse & e : upstream.ellipses)
      boxes |= vg::ring_read_box (e, size);
    if (!boxes.empty ())
      cover (boxes);
  };
  std::vector<vg::Segment> segments;
  /* The fallback decision's join and match, handed on (vgdecision.h). */
  std::shared_ptr<const vgst::StageDecision> decision;
  vg::FrameSearch frame_search;
  if (self->frame_edges_func)
    /* The hook's device reads the gray where it lies; where it searches on
     * the CPU instead it makes a windowed gray whole itself. */
    frame_search = [&] (const cv::Mat & g) {
      vg::SegmentFinder::FrameEdges edges;
      if (!frame_error.empty () || !self->frame_edges_func (self, finder, g, edges, frame_error))
        return std::vector < vg::Segment > ();
      return finder.segments_from_edges (edges);
    };
  else if (windowed)
    frame_search = [&] (const cv::Mat & g) {
      make_whole ();
      return frame_error.empty () ? finder.in_frame (g) : std::vector < vg::Segment > ();
    };
  /* The rings' patches on another device, when there is a hook. */
  auto patches_for = [&] (const vg::SegmentFinder & f) -> vg::SegmentFinder::PatchFunc {
    if (!self->ring_patches_func)
      return {};
    return [&, fp = &f] (std::vector<vg::SegmentFinder::RingPatch> & patches) {
      if (!frame_error.empty () || !self->ring_patches_func (self, *fp, gray, patches, frame_error))
        patches.clear ();  /* the frame fails with frame_error */
    };
  };
  switch (scope) {
    case vg::SegmentScope::Frame:
      segments = frame_search ? frame_search (gray) : finder.in_frame (gray);
      break;
    case vg::SegmentScope::Ellipses:
      segments = finder.in_ellipses (gray, upstream.ellipses, patches_for (finder));
      break;
    case vg::SegmentScope::EllipsesThenFrame: {
      /* Whether the rings' segments match a pattern is the downstream
       * stages' question; it is asked here with their default settings, on
       * the lines as the meta will give them to a matcher (vgst::decide). A
       * tracked frame (a predicted ring on the meta) tries the ink outlines'
       * sides alone first, as LandingDetector::run_tracked does. */
      const vg::LineJoiner joiner;
      const vg::PatternMatcher matcher;
      auto decided_match = [&] (const std::vector<vg::Segment> & s) {
        decision = vgst::decide (upstream, s, gray);
        return !decision->detections.empty ();
      };
      if (!launched)
        break;  /* the frame fails with frame_error */
      /* A tracked ring's tries decided elsewhere: its roughness from there
       * (both tries' ring_patches then read no pixel). */
      std::vector<float> roughness;
      bool rough_elsewhere = false;
      /* The second try's patches, when made with the first's. */
      std::vector<vg::SegmentFinder::RingPatch> full_patches;
      bool have_full = false;
      if (vg_analysis_meta_get_predicted_ring (meta, nullptr) && !upstream.ellipses.empty ()) {
        vg::SegmentParams outline = params;
        outline.ring_hough = false;
        const vg::SegmentFinder outline_finder (outline, region);
        vg::SegmentFinder::PatchFunc first_try = patches_for (outline_finder);
        if (self->ring_patch_pair_func && params.ring_hough)
          /* Both tries' patches in one go elsewhere: the second's kept. */
          first_try = [&] (std::vector<vg::SegmentFinder::RingPatch> & patches) {
            full_patches = patches;  /* the same rings' (ring_patches reads no Hough setting), not made yet */
            const bool ok = frame_error.empty () && self->ring_patch_pair_func (self, outline_finder, finder, gray,
                patches, full_patches, frame_error);
            if (!ok)
              patches.clear ();  /* the frame fails with frame_error */
            /* The hook may make the first try's alone (then no second's). */
            have_full = ok && full_patches.size () == patches.size ();
          };
        /* Decided elsewhere: the ring's roughness from there, then that
         * decision on the same segments; else the CPU's, on the gray. */
        rough_elsewhere = may_decide_elsewhere && self->tracked_roughness_func (self, upstream, roughness,
            frame_error);
        if (!frame_error.empty ())
          break;
        if (decided_elsewhere && !rough_elsewhere)
          cover_rings ();
        segments = outline_finder.in_ellipses (gray, upstream.ellipses, first_try,
            rough_elsewhere ? &roughness : nullptr);
        if (!frame_error.empty ())
          break;
        if (rough_elsewhere
            && self->tracked_decision_func (self, upstream, gray, segments, false, decision, frame_error)) {
          if (!decision->detections.empty ())
            break;
        } else {
          if (decided_elsewhere)
            cover_rings ();
          if (!frame_error.empty ())
            break;
          if (decided_match (segments))
            break;
        }
      }
      /* What is searched or decided on the CPU from here reads the gray
       * about the rings (the frame search makes it whole itself): covered
       * first, unless the second try is decided elsewhere too. */
      if (decided_elsewhere && !rough_elsewhere)
        cover_rings ();
      if (!frame_error.empty ())
        break;
      auto second_match = [&] (const std::vector<vg::Segment> & s) {
        if (rough_elsewhere && self->tracked_decision_func (self, upstream, gray, s, true, decision, frame_error))
          return !decision->detections.empty ();
        if (!frame_error.empty ())
          return false;
        if (decided_elsewhere)
          cover_rings ();
        return frame_error.empty () && decided_match (s);
      };
      vg::SegmentFinder::PatchFunc second_try = patches_for (finder);
      if (have_full)
        second_try = [&, made_apart = second_try] (std::vector<vg::SegmentFinder::RingPatch> & patches) {
          bool same = have_full && patches.size () == full_patches.size ();
          for (size_t k = 0; same && k < patches.size (); ++k)
            same = patches[k].ellipse == full_patches[k].ellipse && patches[k].to_image == full_patches[k].to_image;
          have_full = false;  /* taken once */
          if (same)
            patches.swap (full_patches);  /* the same rings', made with the first try's */
          else if (made_apart)
            made_apart (patches);
          else {
            if (decided_elsewhere)
              cover_rings ();
            for (vg::SegmentFinder::RingPatch & p : patches)
              finder.make_patch (gray, p);
          }
        };
      /* The mask says whether the frame fallback is worth its time
       * (frame-min-extent): asked only when the rings matched nothing, here
       * or on another device where the mask lies; without a mask the frame
       * is searched. */
      auto frame_gate = [&] () -> bool {
        if (params.frame_min_extent <= 0.f
            || !vg_analysis_meta_get_mask (meta, nullptr, nullptr, nullptr, nullptr, nullptr, nullptr))
          return true;
        if (self->ink_extent_func) {
          int extent = 0;
          if (!frame_error.empty () || !self->ink_extent_func (self, meta, size, extent, frame_error))
            return false;
          return extent >= int (std::ceil (params.frame_min_extent * float (std::min (size.width, size.height))));
        }
        vgst::MaskView mask;
        return !mask.load (meta, size) || finder.frame_search_wanted (mask.mat ());
      };
      segments = vg::find_segments (finder, joiner, matcher, gray, cv::Mat (), upstream.ellipses, frame_search,
          frame_gate, second_try, second_match, rough_elsewhere ? &roughness : nullptr);
      break;
    }
  }
  if (scope == vg::SegmentScope::EllipsesThenFrame && self->done_func)
    self->done_func (self);
  if (!frame_error.empty ()) {
    GST_ELEMENT_ERROR (self, RESOURCE, FAILED, ("%s: %s", GST_ELEMENT_NAME (self),
            frame_error.c_str ()), (nullptr));
    return GST_FLOW_ERROR;
  }
  vgst::add_segments (meta, upstream, segments);
  vg_analysis_meta_mark_stage (meta, VG_STAGE_SEGMENTS);
  /* The decision was on these segments when the frame search added none
   * (one from a stage before is no longer the meta's). */
  if (share_decision && decision && decision->segments.size () == segments.size ())
    vgst::attach_decision (frame->buffer, decision);
  else
    vgst::drop_decision (frame->buffer);
  GST_LOG_OBJECT (self, "%zu segments", segments.size ());
  return GST_FLOW_OK;
}

static void gst_vg_segment_finder_finalize (GObject * object);

static void
gst_vg_segment_finder_class_init (GstVgSegmentFinderClass * klass)
{
  auto *gobject_class = G_OBJECT_CLASS (klass);
  auto *element_class = GST_ELEMENT_CLASS (klass);
  auto *analyzer_class = GST_VG_ANALYZER_CLASS (klass);

  gobject_class->set_property = gst_vg_segment_finder_set_property;
  gobject_class->get_property = gst_vg_segment_finder_get_property;
  gobject_class->finalize = gst_vg_segment_finder_finalize;

  g_object_class_install_property (gobject_class, PROP_FRAME_HOUGH,
      vgst::param_enum ("frame-hough", "Frame Hough",
          "The whole-frame search's Hough: OpenCV's probabilistic transform, or the peaks of the whole "
          "transform (the same close-range recall on the benchmark; run on the GPU by vgcudasegmentfinder)",
          GST_TYPE_VG_FRAME_HOUGH, int (kDefaults.frame_hough)));
  g_object_class_install_property (gobject_class, PROP_SCOPE,
      vgst::param_enum ("scope", "Scope", "Where segments are searched",
          GST_TYPE_VG_SEGMENT_SCOPE, int (DEFAULT_SCOPE)));
  g_object_class_install_property (gobject_class, PROP_CANNY_LOW,
      vgst::param_double ("canny-low", "Canny low",
          "Canny's lower hysteresis threshold, gray levels of gradient (0 = from "
          "the region's contrast)", 0.0, 2000.0, DEFAULT_CANNY_LOW));
  g_object_class_install_property (gobject_class, PROP_CANNY_HIGH,
      vgst::param_double ("canny-high", "Canny high",
          "Canny's upper hysteresis threshold (0 = from the region's contrast)", 0.0,
          2000.0, DEFAULT_CANNY_HIGH));
  g_object_class_install_property (gobject_class, PROP_HOUGH_THRESHOLD,
      vgst::param_int ("hough-threshold", "Hough threshold",
          "Votes a line needs in the probabilistic Hough transform, counted in the "
          "normalised region", 1, 1000, DEFAULT_HOUGH_THRESHOLD));
  g_object_class_install_property (gobject_class, PROP_MIN_LENGTH,
      vgst::param_float ("min-length", "Minimum length",
          "Shortest segment kept, as a fraction of the normalised radius (rings) or "
          "of half the frame's smaller side (frame)", 0.f, 2.f, DEFAULT_MIN_LENGTH));
  g_object_class_install_property (gobject_class, PROP_MAX_GAP,
      vgst::param_float ("max-gap", "Maximum gap",
          "Largest gap bridged within one segment, in min-length's units", 0.f, 1.f,
          DEFAULT_MAX_GAP));
  g_object_class_install_property (gobject_class, PROP_REGION_RADIUS,
      vgst::param_float ("region-radius", "Region radius",
          "Fraction of a ring's outer radius searched (the ring itself is left "
          "out)", 0.1f, 1.f, DEFAULT_REGION_RADIUS));
  g_object_class_install_property (gobject_class, PROP_NORMALIZED_RADIUS,
      vgst::param_int ("normalized-radius", "Normalised radius",
          "Radius in px each ring is resampled to before the search, so one set of "
          "parameters fits every distance and tilt", 16, 1024,
          DEFAULT_NORMALIZED_RADIUS));
  g_object_class_install_property (gobject_class, PROP_FRAME_MAX_SIDE,
      vgst::param_int ("frame-max-side", "Frame maximum side",
          "The whole-frame search works on the frame scaled down to this longer "
          "side in px", 64, 16384, DEFAULT_FRAME_MAX_SIDE));
  g_object_class_install_property (gobject_class, PROP_FRAME_MAX_SEGMENTS,
      vgst::param_int ("frame-max-segments", "Frame maximum segments",
          "The whole-frame search keeps this many of its longest segments "
          "(bounds the work on textured ground)", 4, 4096, DEFAULT_FRAME_MAX_SEGMENTS));
  g_object_class_install_property (gobject_class, PROP_FRAME_MIN_EXTENT,
      vgst::param_float ("frame-min-extent", "Frame minimum extent",
          "With scope=ellipses-then-frame, the whole frame is searched only when "
          "an ink region of vgbinarize's mask spans at least this fraction of the "
          "frame's smaller side, as a pattern larger than the frame does (0 = "
          "always)", 0.f, 1.f, DEFAULT_FRAME_MIN_EXTENT));

  g_object_class_install_property (gobject_class, PROP_FRAME_MIN_EDGE,
      vgst::param_int ("frame-min-edge", "Frame minimum edge",
          "The whole-frame search's Canny high threshold is at least this (a "
          "close-range figure is ink on paper; a textured ground's edges are weaker)",
          0, 2000, kDefaults.frame_min_edge));
  g_object_class_install_property (gobject_class, PROP_SHARE_DECISION,
      vgst::param_boolean ("share-decision", "Share decision",
          "With scope ellipses-then-frame: leave the frame fallback's decision (the rings' segments "
          "joined and matched with vglinejoiner's and vgpatternmatcher's defaults) on the buffer, for a "
          "joiner and a matcher with those settings to take instead of joining and matching again "
          "(their frames-taken property counts it; on a CUDA chain no GPU work and no wait)", true));
  g_object_class_install_property (gobject_class, PROP_OUTLINE_SEGMENTS,
      vgst::param_boolean ("outline-segments", "Outline segments",
          "Also take the straight sides of the ink outlines inside each ring "
          "(Hough misses short sides where the figures come close)", kDefaults.outline_segments));
  g_object_class_install_property (gobject_class, PROP_HOUGH_ANGLE_STEP,
      vgst::param_double ("hough-angle-step", "Hough angle step",
          "Angle resolution of the Hough transform inside the rings in degrees (the "
          "whole-frame search uses 1; each segment is then "
          "fitted to its edge to a fraction of a pixel and a degree, so a coarse "
          "step costs little accuracy and saves much time)", 0.25, 10.0,
          kDefaults.hough_angle_step));
  g_object_class_install_property (gobject_class, PROP_THICKEN_EDGES,
      vgst::param_boolean ("thicken-edges", "Thicken edges",
          "Dilate each ring's edges before Hough, so a side that wanders by a pixel "
          "comes out as one segment", kDefaults.thicken_edges));
  g_object_class_install_property (gobject_class, PROP_MAX_INTERIOR_ROUGHNESS,
      vgst::param_float ("max-interior-roughness", "Maximum interior roughness",
          "A ring whose inside is textured holds no pattern and is not searched: the "
          "median grey step round a circle between the figure and the ring, over the "
          "ring's contrast (bare paper gives about 0, a grainy ground 0.1 or more; "
          "0 searches every ring)", 0.f, 10.f, kDefaults.max_interior_roughness));
  g_object_class_install_property (gobject_class, PROP_ROI,
      g_param_spec_string ("roi", "Region of interest",
          "A polygon the search keeps to, as \"x,y x,y x,y ...\" in fractions of the "
          "frame's width and height (at least three points; rings count when their "
          "centre lies inside). Default empty: the trapezoid below when "
          "vanishing-point-x is set, else the whole frame. A malformed value is rejected "
          "with a warning and the old one kept",
          "", (GParamFlags) (G_PARAM_READWRITE | G_PARAM_STATIC_STRINGS | GST_PARAM_MUTABLE_PLAYING)));
  g_object_class_install_property (gobject_class, PROP_VANISHING_POINT_X,
      vgst::param_float ("vanishing-point-x", "Vanishing point x",
          "The road's vanishing point, as a fraction of the frame's width; with it "
          "(and no roi) the search keeps to a trapezoid: its bottom edge on the "
          "frame's bottom, roi-bottom-width wide and centred below the point, its "
          "sides towards the point, cut at roi-top of the way up (-1: no trapezoid)",
          -1.f, 1.f, -1.f));
  g_object_class_install_property (gobject_class, PROP_VANISHING_POINT_Y,
      vgst::param_float ("vanishing-point-y", "Vanishing point y",
          "The road's vanishing point, as a fraction of the frame's height", 0.f, 1.f, 0.6f));
  g_object_class_install_property (gobject_class, PROP_ROI_BOTTOM_WIDTH,
      vgst::param_float ("roi-bottom-width", "ROI bottom width",
          "The trapezoid's bottom edge as a fraction of the frame's width (above 1 "
          "reaches past the frame's corners)", 0.05f, 4.f, 1.f));
  g_object_class_install_property (gobject_class, PROP_ROI_TOP,
      vgst::param_float ("roi-top", "ROI top",
          "Where the trapezoid is cut: the fraction of the way from the frame's bottom "
          "up to the vanishing point", 0.05f, 1.f, 0.9f));
  gst_element_class_set_static_metadata (element_class, "vguide segment finder",
      "Filter/Analyzer/Video",
      "Landing stage 3: finds straight edge segments inside the rings or over the frame",
      "vguide");

  analyzer_class->analyze = GST_DEBUG_FUNCPTR (gst_vg_segment_finder_analyze);

  gst_type_mark_as_plugin_api (GST_TYPE_VG_SEGMENT_SCOPE, GstPluginAPIFlags (0));
  gst_type_mark_as_plugin_api (GST_TYPE_VG_FRAME_HOUGH, GstPluginAPIFlags (0));
}

static void
gst_vg_segment_finder_init (GstVgSegmentFinder * self)
{
  self->settings = kDefaults;
  self->region = new RegionSettings ();
  self->frame_edges_func = nullptr;
  self->ink_extent_func = nullptr;
  self->ring_patches_func = nullptr;
  self->ring_patch_pair_func = nullptr;
  self->launch_func = nullptr;
  self->done_func = nullptr;
  self->gray_window_func = nullptr;
  self->whole_gray_func = nullptr;
  self->tracked_roughness_func = nullptr;
  self->tracked_decision_func = nullptr;
  self->share_decision = true;
}

static void
gst_vg_segment_finder_finalize (GObject * object)
{
  delete GST_VG_SEGMENT_FINDER (object)->region;
  G_OBJECT_CLASS (gst_vg_segment_finder_parent_class)->finalize (object);
}
