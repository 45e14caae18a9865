#include "gstvganalyzer.h"

#include "vgcommon.h"
#include "vgdecision.h"
#include "vgdevicememory.h"

#include <algorithm>
#include <cmath>

GST_DEBUG_CATEGORY_STATIC (gst_vg_analyzer_debug);
#define GST_CAT_DEFAULT gst_vg_analyzer_debug

struct GstVgAnalyzerPrivate {
  cv::Mat *gray_storage;  /* RGB frames converted to gray, reused */
  /* The last search region a tracker downstream asked for (under the object
   * lock); width 0: the whole frame. */
  gint region_x, region_y, region_width, region_height;
  gboolean has_ring;  /* and the ring it expects there */
  VgEllipse ring;
  gint region_frame_width, region_frame_height;  /* the frame size they refer to (0: ours) */
  /* The frame time they were predicted for and the target's image velocity
   * (px/s, the tracker's pixels): a frame at another time gets them moved
   * by the motion in between (frames in flight, pipelined). NONE: as sent. */
  GstClockTime region_pts;
  gfloat region_vx, region_vy;
  gfloat region_vx_sigma, region_vy_sigma;  /* the velocity's standard deviation (px/s) */
  gfloat ring_scale_rate;  /* how fast the ring grows: d ln(radius) / dt, 1/s */
  GstBuffer *current;  /* the frame being analysed, during analyze */
  bool on_device;      /* ...and whether it was mapped on the device */
  /* A device frame's gray for the host, made when first asked for during
   * analyze (gst_vg_analyzer_gray) and released after it: the class's
   * host_gray memory mapped, or the frame mapped for the CPU. */
  GstMemory *host_gray;
  GstMapInfo host_gray_map;
  bool host_frame_mapped;
  GstVideoFrame host_frame;
  bool host_gray_failed;  /* neither could be had: the frame fails */
};

G_DEFINE_ABSTRACT_TYPE_WITH_CODE (GstVgAnalyzer, gst_vg_analyzer, GST_TYPE_VIDEO_FILTER,
    G_ADD_PRIVATE (GstVgAnalyzer);
    GST_DEBUG_CATEGORY_INIT (gst_vg_analyzer_debug, "vganalyzer", 0,
        "vguide in-place stage base"));

GstBuffer *
gst_vg_analyzer_current_buffer (GstVgAnalyzer * self)
{
  auto *priv = static_cast<GstVgAnalyzerPrivate *> (gst_vg_analyzer_get_instance_private (self));
  return priv->current;
}

bool
gst_vg_analyzer_frame_on_device (GstVgAnalyzer * self)
{
  auto *priv = static_cast<GstVgAnalyzerPrivate *> (gst_vg_analyzer_get_instance_private (self));
  return priv->on_device;
}

void
gst_vg_analyzer_class_add_device_templates (GstElementClass * klass)
{
  /* Same names: they replace the base's system-memory templates. */
  for (GstPadDirection direction : {GST_PAD_SINK, GST_PAD_SRC}) {
    GstCaps *caps = gst_caps_from_string (VG_VIDEO_CAPS "; "
        GST_VIDEO_CAPS_MAKE_WITH_FEATURES ("memory:CUDAMemory", VG_VIDEO_FORMATS));
    gst_element_class_add_pad_template (klass, gst_pad_template_new (direction == GST_PAD_SINK ? "sink" : "src",
            direction, GST_PAD_ALWAYS, caps));
    gst_caps_unref (caps);
  }
}

cv::Mat
gst_vg_analyzer_gray (GstVgAnalyzer * self, const GstVideoFrame * frame)
{
  auto *priv = static_cast<GstVgAnalyzerPrivate *> (gst_vg_analyzer_get_instance_private (self));
  if (!priv->on_device || frame->buffer != priv->current)
    return vg::gray_view (vgst::frame_view (frame), *priv->gray_storage);
  /* The frame's planes are device pointers: the host's copy of its gray. */
  const int width = GST_VIDEO_FRAME_WIDTH (frame), height = GST_VIDEO_FRAME_HEIGHT (frame);
  if (priv->host_gray_failed)
    return *priv->gray_storage;
  if (!priv->host_gray && !priv->host_frame_mapped) {
    auto *klass = GST_VG_ANALYZER_GET_CLASS (self);
    GstMemory *gray = klass->host_gray ? klass->host_gray (self, frame->buffer) : nullptr;
    const bool mapped = gray && gst_memory_map (gray, &priv->host_gray_map, GST_MAP_READ);
    if (mapped && priv->host_gray_map.size >= gsize (width) * gsize (height)) {
      priv->host_gray = gray;
    } else {
      if (mapped)
        gst_memory_unmap (gray, &priv->host_gray_map);
      if (gray)
        gst_memory_unref (gray);
      priv->host_gray_map = GstMapInfo ();
      priv->host_frame_mapped = gst_video_frame_map (&priv->host_frame, &frame->info, frame->buffer,
          GstMapFlags (GST_MAP_READ | GST_VIDEO_FRAME_MAP_FLAG_NO_REF));
      if (!priv->host_frame_mapped) {
        /* The frame fails (after analyze, with an element error); until
         * then its parts read a blank image rather than throw on none. */
        priv->host_gray_failed = true;
        priv->gray_storage->create (height, width, CV_8UC1);
        priv->gray_storage->setTo (0);
        return *priv->gray_storage;
      }
    }
  }
  if (priv->host_gray)
    return cv::Mat (height, width, CV_8UC1, priv->host_gray_map.data);
  return vg::gray_view (vgst::frame_view (&priv->host_frame), *priv->gray_storage);
}

static GstStaticPadTemplate sink_template = GST_STATIC_PAD_TEMPLATE ("sink",
    GST_PAD_SINK, GST_PAD_ALWAYS, GST_STATIC_CAPS (VG_VIDEO_CAPS));
static GstStaticPadTemplate src_template = GST_STATIC_PAD_TEMPLATE ("src",
    GST_PAD_SRC, GST_PAD_ALWAYS, GST_STATIC_CAPS (VG_VIDEO_CAPS));

/* A caps event is the format upstream has settled on: when we cannot take it,
 * say so with the formats we can take. The probe runs before the pad's own
 * accept-caps check, which would refuse it silently (not-negotiated). Caps
 * queries are left alone: refusing those is part of normal negotiation. */
static GstPadProbeReturn
check_caps_probe (GstPad * pad, GstPadProbeInfo * info, gpointer user_data)
{
  GstEvent *event = GST_PAD_PROBE_INFO_EVENT (info);
  auto *self = static_cast<GstVgAnalyzer *> (user_data);
  GstCaps *caps = nullptr;

  if (GST_EVENT_TYPE (event) != GST_EVENT_CAPS)
    return GST_PAD_PROBE_OK;
  gst_event_parse_caps (event, &caps);
  GstCaps *templ = gst_pad_get_pad_template_caps (pad);
  if (!gst_caps_can_intersect (caps, templ)) {
    gchar *text = gst_caps_to_string (caps);
    bool device = false;  /* a CUDA twin's templates take CUDA memory too */
    for (guint i = 0; i < gst_caps_get_size (templ); ++i)
      device = device || gst_caps_features_contains (gst_caps_get_features (templ, i), "memory:CUDAMemory");
    GST_ELEMENT_ERROR (self, CORE, NEGOTIATION,
        ("%s cannot take %s: it takes video/x-raw in %s, format "
            VG_VIDEO_FORMATS_TEXT " (add videoconvert before it)",
            GST_ELEMENT_NAME (self), text, device ? "system or CUDA memory" : "system memory"),
        ("not-negotiated"));
    g_free (text);
  }
  gst_caps_unref (templ);
  return GST_PAD_PROBE_OK;
}

static gboolean
gst_vg_analyzer_set_info (GstVideoFilter * filter, GstCaps *, GstVideoInfo * in_info,
    GstCaps *, GstVideoInfo *)
{
  if (GST_VIDEO_INFO_WIDTH (in_info) < kVgMinFrameSide
      || GST_VIDEO_INFO_HEIGHT (in_info) < kVgMinFrameSide) {
    GST_ELEMENT_ERROR (filter, STREAM, FORMAT,
        ("%s: frames of %dx%d are too small, the smallest is %dx%d",
            GST_ELEMENT_NAME (filter), GST_VIDEO_INFO_WIDTH (in_info),
            GST_VIDEO_INFO_HEIGHT (in_info), kVgMinFrameSide, kVgMinFrameSide),
        (nullptr));
    return FALSE;
  }
  return TRUE;
}

/* The tracker's search region's half side in ring radii
 * (vg::TrackParams::roi_scale's default), for the region grown with a ring
 * that grows while it is moved on. */
static constexpr double kRegionRadii = 1.6;

/* Instead of GstVideoFilter's, which maps every frame for writing: an
 * analyzer only reads, so a frame shared with a tee branch is not copied. */
static GstFlowReturn
gst_vg_analyzer_transform_ip (GstBaseTransform * trans, GstBuffer * buffer)
{
  auto *self = GST_VG_ANALYZER (trans);
  auto *filter = GST_VIDEO_FILTER (trans);
  auto *klass = GST_VG_ANALYZER_GET_CLASS (self);
  GstVideoFrame frame;

  if (!filter->negotiated) {
    GST_ELEMENT_ERROR (self, CORE, NEGOTIATION, (nullptr),
        ("a buffer arrived before caps were set"));
    return GST_FLOW_NOT_NEGOTIATED;
  }
  /* Before the map: a mapped frame holds a ref, so the buffer would no
   * longer be writable. */
  VgAnalysisMeta *meta = vg_analysis_meta_get_or_add (buffer);
  if (klass->writes_pixels) {
    /* A stage that rewrites the frame (vgundistort, vgoverlay) leaves a
     * device gray of the old one stale, and the segment stage's decision
     * made on it: drop them. */
    if (GstMeta *gray = gst_buffer_get_meta (buffer, vgst::gray_meta_api ()))
      gst_buffer_remove_meta (buffer, gray);
    vgst::drop_decision (buffer);
  }
  const GstMapFlags device = klass->device_map_flags ? klass->device_map_flags (self, buffer) : GstMapFlags (0);
  const GstMapFlags flags =
      GstMapFlags ((klass->writes_pixels ? GST_MAP_READWRITE : GST_MAP_READ) | device);
  const bool mapped = !klass->reads_no_pixels;
  if (!mapped) {
    /* The size and the buffer alone: nothing mapped, nothing copied. */
    frame = GstVideoFrame ();
    frame.info = filter->in_info;
    frame.buffer = buffer;
  } else if (!gst_video_frame_map (&frame, &filter->in_info, buffer,
          GstMapFlags (flags | GST_VIDEO_FRAME_MAP_FLAG_NO_REF))) {
    GST_ELEMENT_ERROR (self, STREAM, FAILED, ("could not map the frame"), (nullptr));
    return GST_FLOW_ERROR;
  }
  /* The first stage to see the frame gives it the tracker's search region;
   * the later ones find it on the meta, so all search the same part. */
  if (!vg_analysis_meta_get_search_region (meta, nullptr, nullptr, nullptr, nullptr)
      && !vg_analysis_meta_has_stage (meta, VG_STAGE_BINARIZE)) {
    auto *priv = static_cast<GstVgAnalyzerPrivate *> (gst_vg_analyzer_get_instance_private (self));
    GST_OBJECT_LOCK (self);
    cv::Rect region (priv->region_x, priv->region_y, priv->region_width, priv->region_height);
    gboolean has_ring = priv->has_ring;
    VgEllipse ring = priv->ring;
    const gint fw = priv->region_frame_width, fh = priv->region_frame_height;
    const GstClockTime for_pts = priv->region_pts;
    const float vx = priv->region_vx, vy = priv->region_vy;
    const float vx_sigma = priv->region_vx_sigma, vy_sigma = priv->region_vy_sigma;
    const float scale_rate = priv->ring_scale_rate;
    GST_OBJECT_UNLOCK (self);
    const int width = GST_VIDEO_FRAME_WIDTH (&frame), height = GST_VIDEO_FRAME_HEIGHT (&frame);
    const GstClockTime pts = GST_BUFFER_PTS (frame.buffer);
    /* Within a few milliseconds it is the frame predicted for (timestamps
     * rounded to the nanosecond, a live source's jitter). */
    constexpr GstClockTime kSameFrame = 4 * GST_MSECOND;
    if (region.area () > 0 && GST_CLOCK_TIME_IS_VALID (for_pts) && GST_CLOCK_TIME_IS_VALID (pts)
        && (pts > for_pts ? pts - for_pts : for_pts - pts) > kSameFrame) {
      /* This frame is not the one the tracker predicted for (frames were in
       * flight between the two, or the frame rate is not the tracker's
       * default): the region and the ring moved on by the target's motion
       * (at most a second of it), the region widened by three sigmas of
       * that motion (a young track's speed is barely known); neither by
       * more than the frame's size. */
      const double dt = std::clamp ((double (pts) - double (for_pts)) / GST_SECOND, -1.0, 1.0);
      const double reach = double (std::max (width, height));
      const double mx = std::clamp (vx * dt, -reach, reach), my = std::clamp (vy * dt, -reach, reach);
      const int gx = int (std::ceil (std::min (3.0 * vx_sigma * std::abs (dt), reach)));
      const int gy = int (std::ceil (std::min (3.0 * vy_sigma * std::abs (dt), reach)));
      region.x += int (std::lround (mx)) - gx;
      region.y += int (std::lround (my)) - gy;
      region.width += 2 * gx;
      region.height += 2 * gy;
      ring.cx += float (mx);
      ring.cy += float (my);
      /* And the ring grown (or shrunk) by its own rate over that time (a
       * pad nearing as the camera descends: the refit looks for it within
       * a quarter of the predicted size), the region by as much. */
      const double grow = std::exp (std::clamp (double (scale_rate) * dt, -0.7, 0.7));
      if (has_ring && grow != 1.0) {
        const double before = 0.25 * (double (ring.width) + double (ring.height));
        ring.width = float (ring.width * grow);
        ring.height = float (ring.height * grow);
        ring.inner_radius = float (ring.inner_radius * grow);
        const int g = int (std::ceil (kRegionRadii * before * std::max (0.0, grow - 1.0)));
        region.x -= g;
        region.y -= g;
        region.width += 2 * g;
        region.height += 2 * g;
      }
    }
    if (fw > 0 && fh > 0 && (fw != width || fh != height)) {
      /* The tracker sees the frames scaled (a videoscale between): its
       * request in our pixels; the ring is left to the full search. */
      const double sx = double (width) / fw, sy = double (height) / fh;
      region = cv::Rect (cvFloor (region.x * sx), cvFloor (region.y * sy), cvCeil (region.width * sx) + 1,
          cvCeil (region.height * sy) + 1);
      has_ring = FALSE;
    }
    const cv::Rect clipped = region & cv::Rect (0, 0, width, height);
    if (clipped.width >= kVgMinFrameSide && clipped.height >= kVgMinFrameSide) {
      vg_analysis_meta_set_search_region (meta, clipped.x, clipped.y, clipped.width, clipped.height);
      if (has_ring)
        vg_analysis_meta_set_predicted_ring (meta, &ring);
    }
  }
  auto *priv = static_cast<GstVgAnalyzerPrivate *> (gst_vg_analyzer_get_instance_private (self));
  priv->current = frame.buffer;
  priv->on_device = device != 0;
  GstFlowReturn ret = klass->analyze (self, &frame, meta);
  if (priv->host_gray) {
    gst_memory_unmap (priv->host_gray, &priv->host_gray_map);
    gst_memory_unref (priv->host_gray);
    priv->host_gray = nullptr;
    priv->host_gray_map = GstMapInfo ();
  }
  if (priv->host_frame_mapped) {
    gst_video_frame_unmap (&priv->host_frame);
    priv->host_frame_mapped = false;
  }
  if (priv->host_gray_failed) {
    priv->host_gray_failed = false;
    GST_ELEMENT_ERROR (self, STREAM, FAILED,
        ("%s: the frame in CUDA memory could not be copied down for the CPU (neither its gray nor the frame)",
            GST_ELEMENT_NAME (self)), (nullptr));
    ret = GST_FLOW_ERROR;
  }
  priv->current = nullptr;
  priv->on_device = false;
  if (mapped)
    gst_video_frame_unmap (&frame);
  return ret;
}

/* The tracker's request travels upstream through every stage: each keeps the
 * latest, and passes it on. */
static gboolean
gst_vg_analyzer_src_event (GstBaseTransform * trans, GstEvent * event)
{
  if (GST_EVENT_TYPE (event) == GST_EVENT_CUSTOM_UPSTREAM
      && gst_event_has_name (event, VG_SEARCH_REGION_EVENT)) {
    const GstStructure *s = gst_event_get_structure (event);
    gint x = 0, y = 0, w = 0, h = 0;
    if (gst_structure_get (s, "x", G_TYPE_INT, &x, "y", G_TYPE_INT, &y, "width", G_TYPE_INT, &w,
            "height", G_TYPE_INT, &h, nullptr)) {
      auto *priv = static_cast<GstVgAnalyzerPrivate *> (
          gst_vg_analyzer_get_instance_private (GST_VG_ANALYZER (trans)));
      VgEllipse ring{};
      const gboolean has_ring = gst_structure_get (s, "ring-cx", G_TYPE_FLOAT, &ring.cx, "ring-cy", G_TYPE_FLOAT,
          &ring.cy, "ring-width", G_TYPE_FLOAT, &ring.width, "ring-height", G_TYPE_FLOAT, &ring.height,
          "ring-angle", G_TYPE_FLOAT, &ring.angle_deg, "ring-inner", G_TYPE_FLOAT, &ring.inner_radius, nullptr);
      gint fw = 0, fh = 0;
      gst_structure_get_int (s, "frame-width", &fw);
      gst_structure_get_int (s, "frame-height", &fh);
      gfloat scale_rate = 0.f;
      if (!has_ring || !gst_structure_get (s, "ring-scale-rate", G_TYPE_FLOAT, &scale_rate, nullptr) || !std::isfinite (scale_rate))
        scale_rate = 0.f;
      guint64 for_pts = GST_CLOCK_TIME_NONE;
      gfloat vx = 0.f, vy = 0.f, vx_sigma = 0.f, vy_sigma = 0.f;
      if (!gst_structure_get (s, "for-pts", G_TYPE_UINT64, &for_pts, "vx", G_TYPE_FLOAT, &vx, "vy", G_TYPE_FLOAT,
              &vy, nullptr))
        for_pts = GST_CLOCK_TIME_NONE, vx = vy = 0.f;
      if (!gst_structure_get (s, "vx-sigma", G_TYPE_FLOAT, &vx_sigma, "vy-sigma", G_TYPE_FLOAT, &vy_sigma, nullptr))
        vx_sigma = vy_sigma = 0.f;
      GST_OBJECT_LOCK (trans);
      priv->region_pts = for_pts;
      priv->region_vx = std::isfinite (vx) ? vx : 0.f;
      priv->region_vy = std::isfinite (vy) ? vy : 0.f;
      priv->region_vx_sigma = std::isfinite (vx_sigma) ? std::abs (vx_sigma) : 0.f;
      priv->region_vy_sigma = std::isfinite (vy_sigma) ? std::abs (vy_sigma) : 0.f;
      priv->region_x = x, priv->region_y = y, priv->region_width = w, priv->region_height = h;
      priv->has_ring = has_ring && w > 0;
      priv->ring = ring;
      priv->ring_scale_rate = scale_rate;
      priv->region_frame_width = fw, priv->region_frame_height = fh;
      GST_OBJECT_UNLOCK (trans);
      GST_LOG_OBJECT (trans, "search region %dx%d at (%d, %d)", w, h, x, y);
    }
  }
  return GST_BASE_TRANSFORM_CLASS (gst_vg_analyzer_parent_class)->src_event (trans, event);
}

/* A new stream, or a seek: the tracker's last request is about frames that
 * are gone. */
static gboolean
gst_vg_analyzer_sink_event (GstBaseTransform * trans, GstEvent * event)
{
  if (GST_EVENT_TYPE (event) == GST_EVENT_STREAM_START || GST_EVENT_TYPE (event) == GST_EVENT_FLUSH_STOP) {
    auto *priv = static_cast<GstVgAnalyzerPrivate *> (
        gst_vg_analyzer_get_instance_private (GST_VG_ANALYZER (trans)));
    GST_OBJECT_LOCK (trans);
    priv->region_width = priv->region_height = 0;
    priv->region_pts = GST_CLOCK_TIME_NONE;
    priv->has_ring = FALSE;
    GST_OBJECT_UNLOCK (trans);
  }
  return GST_BASE_TRANSFORM_CLASS (gst_vg_analyzer_parent_class)->sink_event (trans, event);
}

cv::Rect
gst_vg_analyzer_search_region (const VgAnalysisMeta * meta, cv::Size frame)
{
  gint x, y, w, h;
  if (!vg_analysis_meta_get_search_region (meta, &x, &y, &w, &h)) return {0, 0, frame.width, frame.height};
  const cv::Rect r = cv::Rect (x, y, w, h) & cv::Rect (0, 0, frame.width, frame.height);
  return r.area () > 0 ? r : cv::Rect (0, 0, frame.width, frame.height);
}

static void
gst_vg_analyzer_finalize (GObject * object)
{
  auto *priv = static_cast<GstVgAnalyzerPrivate *> (
      gst_vg_analyzer_get_instance_private (GST_VG_ANALYZER (object)));
  delete priv->gray_storage;
  G_OBJECT_CLASS (gst_vg_analyzer_parent_class)->finalize (object);
}

static void
gst_vg_analyzer_class_init (GstVgAnalyzerClass * klass)
{
  G_OBJECT_CLASS (klass)->finalize = gst_vg_analyzer_finalize;
  auto *element_class = GST_ELEMENT_CLASS (klass);
  auto *trans_class = GST_BASE_TRANSFORM_CLASS (klass);
  auto *filter_class = GST_VIDEO_FILTER_CLASS (klass);

  gst_element_class_add_static_pad_template (element_class, &sink_template);
  gst_element_class_add_static_pad_template (element_class, &src_template);

  trans_class->passthrough_on_same_caps = FALSE;
  trans_class->transform_ip_on_passthrough = FALSE;
  trans_class->transform_ip = GST_DEBUG_FUNCPTR (gst_vg_analyzer_transform_ip);
  trans_class->src_event = GST_DEBUG_FUNCPTR (gst_vg_analyzer_src_event);
  trans_class->sink_event = GST_DEBUG_FUNCPTR (gst_vg_analyzer_sink_event);
  filter_class->set_info = GST_DEBUG_FUNCPTR (gst_vg_analyzer_set_info);

  gst_type_mark_as_plugin_api (GST_TYPE_VG_ANALYZER, GstPluginAPIFlags (0));
}

static void
gst_vg_analyzer_init (GstVgAnalyzer * self)
{
  auto *priv = static_cast<GstVgAnalyzerPrivate *> (gst_vg_analyzer_get_instance_private (self));
  priv->gray_storage = new cv::Mat ();
  priv->region_pts = GST_CLOCK_TIME_NONE;
  gst_base_transform_set_in_place (GST_BASE_TRANSFORM (self), TRUE);
  gst_pad_add_probe (GST_BASE_TRANSFORM_SINK_PAD (self),
      GST_PAD_PROBE_TYPE_EVENT_DOWNSTREAM, check_caps_probe, self, nullptr);
}
