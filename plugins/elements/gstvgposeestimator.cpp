// vgposeestimator: the landing target in metres. For each detection upstream
// found, its pose in the camera frame (vg::PoseEstimator: from the ring, or
// the figure alone at close range), and a tracked target over frames
// (vg::TargetTracker), both on the buffer's VgPoseMeta. Without a calibration
// the frames pass with their detections and no pose (a warning, once).
#include "elements.h"
#include "gstvganalyzer.h"
#include "vgcommon.h"

#include <vguide/vgposemeta.h>

#include "vision/pose_estimator.h"
#include "vision/target_tracker.h"

#include <cmath>
#include <memory>
#include <optional>
#include <string>

GST_DEBUG_CATEGORY_STATIC (gst_vg_pose_estimator_debug);
#define GST_CAT_DEFAULT gst_vg_pose_estimator_debug

#define GST_TYPE_VG_POSE_ESTIMATOR (gst_vg_pose_estimator_get_type ())
G_DECLARE_FINAL_TYPE (GstVgPoseEstimator, gst_vg_pose_estimator, GST, VG_POSE_ESTIMATOR,
    GstVgAnalyzer)

static const vg::PoseParams kPoseDefaults{};
static const vg::TrackParams kTrackDefaults{};
#define DEFAULT_CALIBRATION nullptr
#define DEFAULT_DIAMETER kPoseDefaults.diameter_m
#define DEFAULT_PIXEL_NOISE kPoseDefaults.pixel_noise
#define DEFAULT_TRACK TRUE
#define DEFAULT_SEARCH_REGION TRUE
#define DEFAULT_MAX_PREDICTED kTrackDefaults.max_predicted
#define DEFAULT_GATE kTrackDefaults.gate

enum {
  PROP_0,
  PROP_CALIBRATION,
  PROP_DIAMETER,
  PROP_PIXEL_NOISE,
  PROP_TRACK,
  PROP_SEARCH_REGION,
  PROP_MAX_PREDICTED,
  PROP_GATE,
};

struct PoseSettings {
  std::string calibration;
  double diameter = DEFAULT_DIAMETER;
  double pixel_noise = DEFAULT_PIXEL_NOISE;
  bool track = DEFAULT_TRACK;
  bool search_region = DEFAULT_SEARCH_REGION;
  int max_predicted = DEFAULT_MAX_PREDICTED;
  double gate = DEFAULT_GATE;
};

/* Built on the first frame from the settings, dropped when they change. */
struct PoseStream {
  std::string loaded_from;
  std::optional<vg::CameraModel> camera;  /* at the calibration's size */
  std::unique_ptr<vg::PoseEstimator> estimator;
  cv::Size frame;
  vg::TargetTracker tracker;
  bool warned_no_camera = false;
  cv::Rect sent_region;  /* the last search region sent upstream */
  bool sent_any = false;
  std::optional<vg::TargetPose> last_pose;  /* the tracked target's, for the next frame's check */
  std::optional<vg::Ellipse> last_ring;     /* its ring */
  /* How fast the tracked ring grows (d ln(radius) / dt, 1/s: a pad nearing
   * as the camera descends), from its sizes on consecutive tracked frames,
   * smoothed: the ring sent upstream is grown by it to the frame it is
   * predicted for (the refit looks within a quarter of the predicted
   * size). 0 until two rings were seen. */
  double ring_rate = 0;
  std::optional<double> ring_time;  /* when last_ring was seen (s) */
};

/* The ring's growth rate is held to this (1/s: 18% a frame at 30 frames/s). */
static constexpr double kMaxRingRate = 5.0;

struct _GstVgPoseEstimator {
  GstVgAnalyzer parent;
  PoseSettings *settings;  /* under the object lock */
  PoseStream *stream;
  bool rebuild;            /* under the object lock */
};

G_DEFINE_TYPE_WITH_CODE (GstVgPoseEstimator, gst_vg_pose_estimator, GST_TYPE_VG_ANALYZER,
    GST_DEBUG_CATEGORY_INIT (gst_vg_pose_estimator_debug, "vgposeestimator", 0,
        "vguide target pose and tracking"));
GST_ELEMENT_REGISTER_DEFINE (vgposeestimator, "vgposeestimator", GST_RANK_NONE,
    GST_TYPE_VG_POSE_ESTIMATOR);

static void
gst_vg_pose_estimator_set_property (GObject * object, guint prop_id, const GValue * value,
    GParamSpec * pspec)
{
  auto *self = GST_VG_POSE_ESTIMATOR (object);
  GST_OBJECT_LOCK (self);
  PoseSettings & s = *self->settings;
  switch (prop_id) {
    case PROP_CALIBRATION:{
      const gchar *path = g_value_get_string (value);
      s.calibration = path ? path : "";
      break;
    }
    case PROP_DIAMETER:{
      const double d = g_value_get_double (value);
      if (!(d > 0)) {
        GST_OBJECT_UNLOCK (self);
        GST_ELEMENT_WARNING (self, RESOURCE, SETTINGS,
            ("diameter must be more than 0 m (got %g): keeping %g m", d, s.diameter),
            (nullptr));
        return;
      }
      s.diameter = d;
      break;
    }
    case PROP_PIXEL_NOISE:
      s.pixel_noise = g_value_get_double (value);
      break;
    case PROP_TRACK:
      s.track = g_value_get_boolean (value);
      break;
    case PROP_SEARCH_REGION:
      s.search_region = g_value_get_boolean (value);
      break;
    case PROP_MAX_PREDICTED:
      s.max_predicted = g_value_get_int (value);
      break;
    case PROP_GATE:
      s.gate = g_value_get_double (value);
      break;
    default:
      G_OBJECT_WARN_INVALID_PROPERTY_ID (object, prop_id, pspec);
      break;
  }
  self->rebuild = true;
  GST_OBJECT_UNLOCK (self);
}

static void
gst_vg_pose_estimator_get_property (GObject * object, guint prop_id, GValue * value,
    GParamSpec * pspec)
{
  auto *self = GST_VG_POSE_ESTIMATOR (object);
  GST_OBJECT_LOCK (self);
  const PoseSettings & s = *self->settings;
  switch (prop_id) {
    case PROP_CALIBRATION:
      g_value_set_string (value, s.calibration.empty () ? nullptr : s.calibration.c_str ());
      break;
    case PROP_DIAMETER:
      g_value_set_double (value, s.diameter);
      break;
    case PROP_PIXEL_NOISE:
      g_value_set_double (value, s.pixel_noise);
      break;
    case PROP_TRACK:
      g_value_set_boolean (value, s.track);
      break;
    case PROP_SEARCH_REGION:
      g_value_set_boolean (value, s.search_region);
      break;
    case PROP_MAX_PREDICTED:
      g_value_set_int (value, s.max_predicted);
      break;
    case PROP_GATE:
      g_value_set_double (value, s.gate);
      break;
    default:
      G_OBJECT_WARN_INVALID_PROPERTY_ID (object, prop_id, pspec);
      break;
  }
  GST_OBJECT_UNLOCK (self);
}

/* (Re)builds the camera, the estimator and the tracker for these settings and frame size. */
static void
prepare (GstVgPoseEstimator * self, const PoseSettings & s, cv::Size frame)
{
  PoseStream & st = *self->stream;
  if (st.loaded_from != s.calibration || !st.camera) {
    st.loaded_from = s.calibration;
    st.camera.reset ();
    std::string error;
    if (!s.calibration.empty ())
      st.camera = vg::read_camera_model (s.calibration, &error);
    if (!st.camera && !st.warned_no_camera) {
      st.warned_no_camera = true;
      if (s.calibration.empty ())
        GST_ELEMENT_WARNING (self, RESOURCE, SETTINGS,
            ("No camera calibration: set calibration to the file vguide calibrate writes; "
                "detections pass without a pose"), (nullptr));
      else
        GST_ELEMENT_WARNING (self, RESOURCE, READ,
            ("Could not read the camera calibration: %s; detections pass without a pose",
                error.c_str ()), (nullptr));
    }
  }
  st.estimator.reset ();
  if (st.camera) {
    vg::PoseParams p;
    p.diameter_m = s.diameter;
    p.pixel_noise = s.pixel_noise;
    try {
      st.estimator = std::make_unique<vg::PoseEstimator> (st.camera->scaled_to (frame), p);
    } catch (const std::invalid_argument & e) {
      GST_ELEMENT_WARNING (self, RESOURCE, SETTINGS, ("%s", e.what ()), (nullptr));
    }
  }
  vg::TrackParams t;
  t.max_predicted = s.max_predicted;
  t.gate = s.gate;
  t.pixel_noise = s.pixel_noise;
  st.tracker = vg::TargetTracker (t, frame);
  /* The track starts again: nothing of the last one's target is kept (its
   * ring, in another frame size's pixels, would give a growth rate). */
  st.last_pose.reset ();
  st.last_ring.reset ();
  st.ring_rate = 0;
  st.ring_time.reset ();
  st.frame = frame;
}

static VgPose
to_meta (const vg::TargetPose & p, gint detection, double diameter)
{
  VgPose v{};
  v.detection = detection;
  v.source = p.source == vg::PoseSource::Ring ? VG_POSE_SOURCE_RING : VG_POSE_SOURCE_FIGURE;
  v.x = float (p.position[0]), v.y = float (p.position[1]), v.z = float (p.position[2]);
  v.sigma_x = float (p.sigma[0]), v.sigma_y = float (p.sigma[1]), v.sigma_z = float (p.sigma[2]);
  v.has_yaw = p.yaw_deg.has_value ();
  v.yaw_deg = float (p.yaw_deg.value_or (0));
  v.sigma_yaw_deg = float (p.sigma_yaw_deg);
  /* Rotation matrix -> quaternion (w, x, y, z). */
  const cv::Matx33d & r = p.rotation;
  const double w = 0.5 * std::sqrt (std::max (0.0, 1 + r (0, 0) + r (1, 1) + r (2, 2)));
  const double x = 0.5 * std::copysign (std::sqrt (std::max (0.0, 1 + r (0, 0) - r (1, 1) - r (2, 2))), r (2, 1) - r (1, 2));
  const double y = 0.5 * std::copysign (std::sqrt (std::max (0.0, 1 - r (0, 0) + r (1, 1) - r (2, 2))), r (0, 2) - r (2, 0));
  const double z = 0.5 * std::copysign (std::sqrt (std::max (0.0, 1 - r (0, 0) - r (1, 1) + r (2, 2))), r (1, 0) - r (0, 1));
  v.qw = float (w), v.qx = float (x), v.qy = float (y), v.qz = float (z);
  v.size_rad = float (2 * std::atan2 (0.5 * diameter, p.distance ()));
  return v;
}

static GstFlowReturn
gst_vg_pose_estimator_analyze (GstVgAnalyzer * analyzer, GstVideoFrame * frame,
    VgAnalysisMeta * meta)
{
  auto *self = GST_VG_POSE_ESTIMATOR (analyzer);
  const cv::Size size (GST_VIDEO_FRAME_WIDTH (frame), GST_VIDEO_FRAME_HEIGHT (frame));

  if (!vg_analysis_meta_has_stage (meta, VG_STAGE_PATTERNS)) {
    GST_ELEMENT_ERROR (self, CORE, FAILED,
        ("%s needs detections: add vglandingdetector (or vgpatternmatcher) upstream",
            GST_ELEMENT_NAME (self)), ("the frame's analysis meta has no pattern stage"));
    return GST_FLOW_ERROR;
  }
  GST_OBJECT_LOCK (self);
  const PoseSettings s = *self->settings;
  const bool rebuild = self->rebuild;
  self->rebuild = false;
  GST_OBJECT_UNLOCK (self);
  PoseStream & st = *self->stream;
  if (rebuild || st.frame != size)
    prepare (self, s, size);

  const vgst::Analysis upstream = vgst::read_analysis (meta);
  std::vector<vg::TrackMeasurement> candidates;
  std::vector<gint> candidate_ids;
  std::vector<float> scores;
  std::vector<VgPose> poses;
  for (guint i = 0; i < vg_analysis_meta_n_detections (meta); ++i) {
    const VgDetection *d = vg_analysis_meta_get_detection (meta, i);
    vg::Detection det;
    det.pattern = d->pattern == VG_PATTERN_TRIANGLES ? vg::Pattern::Triangles : vg::Pattern::Cross;
    det.center = {d->x, d->y};
    if (d->has_heading)
      det.heading_deg = d->heading_deg;
    if (d->has_radius)
      det.radius_px = d->radius_px;
    det.score = d->score;
    det.region = upstream.region_index (d->parent);
    const vg::Ellipse *ring = det.region >= 0 ? &upstream.ellipses[size_t (det.region)] : nullptr;

    vg::TrackMeasurement m;
    m.image = {d->x, d->y};
    m.radius_px = d->has_radius ? d->radius_px : 0.5 * std::min (size.width, size.height);
    if (st.estimator) {
      std::vector<cv::Point2f> points;
      for (const vg::Intersection & x : upstream.intersections)
        if (x.region == det.region)
          points.push_back (x.point);
      m.pose = st.estimator->estimate (det, ring, points, st.last_pose ? &*st.last_pose : nullptr);
      if (m.pose) {
        poses.push_back (to_meta (*m.pose, d->id, s.diameter));
        if (!ring)
          m.radius_px = 0.5 * st.estimator->camera ().matrix (0, 0) * s.diameter / m.pose->position[2];
      }
    }
    candidates.push_back (m);
    candidate_ids.push_back (d->id);
    scores.push_back (d->score);
  }

  GstBuffer *buffer = frame->buffer;
  VgPoseMeta *pose_meta = vg_pose_meta_get_or_add (buffer);
  for (const VgPose & p : poses)
    vg_pose_meta_add_pose (pose_meta, &p);

  if (s.track) {
    const GstClockTime pts = GST_BUFFER_PTS (buffer);
    const double t = GST_CLOCK_TIME_IS_VALID (pts) ? double (pts) / GST_SECOND : 0.0;
    int pick = st.tracker.choose (candidates, t);
    if (pick < 0 && !st.tracker.state ().active && !candidates.empty ())
      pick = int (std::max_element (scores.begin (), scores.end ()) - scores.begin ());
    if (pick < 0 && !candidates.empty ())
      pick = 0;  /* none near: the tracker decides whether it is a jump */
    const vg::TrackState & ts = st.tracker.update (t, pick >= 0 ? &candidates[size_t (pick)] : nullptr);
    /* The tracked target's pose and ring, for the next frame. */
    const std::optional<vg::Ellipse> previous_ring = st.last_ring;
    st.last_pose.reset ();
    st.last_ring.reset ();
    if (ts.active && !ts.predicted && pick >= 0) {
      st.last_pose = candidates[size_t (pick)].pose;
      const VgDetection *d = vg_analysis_meta_get_detection (meta, guint (pick));
      const int region = upstream.region_index (d->parent);
      if (region >= 0) st.last_ring = upstream.ellipses[size_t (region)];
    }
    /* The ring's growth: from two rings in a row, with time between them. */
    if (st.last_ring && previous_ring && st.ring_time && GST_CLOCK_TIME_IS_VALID (pts) && t > *st.ring_time
        && previous_ring->mean_radius () > 0.f && st.last_ring->mean_radius () > 0.f) {
      const double rate = std::log (double (st.last_ring->mean_radius ()) / double (previous_ring->mean_radius ()))
          / (t - *st.ring_time);
      st.ring_rate = 0.5 * (st.ring_rate + std::clamp (rate, -kMaxRingRate, kMaxRingRate));
    } else if (!st.last_ring) {
      st.ring_rate = 0;
    }
    st.ring_time = st.last_ring && GST_CLOCK_TIME_IS_VALID (pts) ? std::optional<double> (t) : std::nullopt;
    if (ts.active) {
      VgTarget v{};
      v.track_id = ts.id;
      v.detection = ts.predicted || pick < 0 ? VG_ID_NONE : candidate_ids[size_t (pick)];
      v.predicted = ts.predicted;
      v.rejected = ts.rejected;
      v.predicted_frames = ts.predicted_frames;
      v.x_px = float (ts.image.x), v.y_px = float (ts.image.y);
      v.vx_px = float (ts.image_velocity.x), v.vy_px = float (ts.image_velocity.y);
      v.radius_px = float (ts.radius_px);
      v.has_position = ts.position.has_value ();
      if (ts.position) {
        v.x = float ((*ts.position)[0]), v.y = float ((*ts.position)[1]), v.z = float ((*ts.position)[2]);
        v.sigma_x = float ((*ts.sigma)[0]), v.sigma_y = float ((*ts.sigma)[1]), v.sigma_z = float ((*ts.sigma)[2]);
        v.vx = float ((*ts.velocity)[0]), v.vy = float ((*ts.velocity)[1]), v.vz = float ((*ts.velocity)[2]);
        v.size_rad = float (2 * std::atan2 (0.5 * s.diameter, cv::norm (*ts.position)));
      }
      v.has_yaw = ts.yaw_deg.has_value ();
      v.yaw_deg = float (ts.yaw_deg.value_or (0));
      v.roi_x = ts.roi.x, v.roi_y = ts.roi.y, v.roi_width = ts.roi.width, v.roi_height = ts.roi.height;
      vg_pose_meta_set_target (pose_meta, &v);
    }
    if (s.search_region) {
      /* Upstream, to the detector's stages: search near the prediction next
       * frame, or the whole frame again when there is no track. The region
       * unclipped (the stages clip it to the frame once moved on to the
       * frame it lands on), and sent every tracked frame: it names the time
       * it predicts for. */
      const bool tracked = ts.active && ts.roi.area () > 0;
      const cv::Rect r = tracked ? ts.search : cv::Rect ();
      if (r != st.sent_region || !st.sent_any || st.last_ring || tracked) {
        GstStructure *request = gst_structure_new (VG_SEARCH_REGION_EVENT, "x", G_TYPE_INT, r.x, "y",
            G_TYPE_INT, r.y, "width", G_TYPE_INT, r.width, "height", G_TYPE_INT, r.height,
            "frame-width", G_TYPE_INT, size.width, "frame-height", G_TYPE_INT, size.height, nullptr);
        if (r.area () > 0 && GST_CLOCK_TIME_IS_VALID (pts)) {
          /* The time it is predicted for (the next frame, default_dt on) and
           * the target's motion and its uncertainty: the detector's first
           * stage moves the region on to the frame it lands on, which may be
           * later (frames in flight), and widens it by what the motion's
           * uncertainty adds over that time. */
          const GstClockTime next = pts + GstClockTime (std::llround (st.tracker.params ().default_dt * GST_SECOND));
          gst_structure_set (request, "for-pts", G_TYPE_UINT64, guint64 (next), "vx", G_TYPE_FLOAT,
              float (ts.image_velocity.x), "vy", G_TYPE_FLOAT, float (ts.image_velocity.y), "vx-sigma",
              G_TYPE_FLOAT, float (ts.image_velocity_sigma.x), "vy-sigma", G_TYPE_FLOAT,
              float (ts.image_velocity_sigma.y), nullptr);
        }
        if (st.last_ring && r.area () > 0) {
          /* Last frame's ring at the centre and the size predicted for the
           * next frame, and its growth rate, for a later frame's stage to
           * grow it further (frames in flight). */
          const double dt = st.tracker.params ().default_dt;
          const cv::Point2f centre (float (ts.image.x + ts.image_velocity.x * dt),
              float (ts.image.y + ts.image_velocity.y * dt));
          const float grow = float (std::exp (st.ring_rate * dt));
          gst_structure_set (request, "ring-cx", G_TYPE_FLOAT, centre.x, "ring-cy", G_TYPE_FLOAT, centre.y,
              "ring-width", G_TYPE_FLOAT, st.last_ring->axes.width * grow, "ring-height", G_TYPE_FLOAT,
              st.last_ring->axes.height * grow, "ring-angle", G_TYPE_FLOAT, st.last_ring->angle_deg, "ring-inner",
              G_TYPE_FLOAT, st.last_ring->inner_radius * grow, "ring-scale-rate", G_TYPE_FLOAT, float (st.ring_rate),
              nullptr);
        }
        gst_pad_push_event (GST_BASE_TRANSFORM_SINK_PAD (self),
            gst_event_new_custom (GST_EVENT_CUSTOM_UPSTREAM, request));
        st.sent_region = r;
        st.sent_any = true;
      }
    }
  }
  return GST_FLOW_OK;
}

/* A new stream or a seek: the track is about frames that are gone. */
static gboolean
gst_vg_pose_estimator_sink_event (GstBaseTransform * trans, GstEvent * event)
{
  if (GST_EVENT_TYPE (event) == GST_EVENT_STREAM_START || GST_EVENT_TYPE (event) == GST_EVENT_FLUSH_STOP) {
    auto *self = GST_VG_POSE_ESTIMATOR (trans);
    if (self->stream) {
      self->stream->tracker.reset ();
      self->stream->last_pose.reset ();
      self->stream->last_ring.reset ();
      self->stream->ring_rate = 0;
      self->stream->ring_time.reset ();
      self->stream->sent_any = false;
    }
  }
  return GST_BASE_TRANSFORM_CLASS (gst_vg_pose_estimator_parent_class)->sink_event (trans, event);
}

static gboolean
gst_vg_pose_estimator_start (GstBaseTransform * trans)
{
  auto *self = GST_VG_POSE_ESTIMATOR (trans);
  delete self->stream;
  self->stream = new PoseStream ();
  GST_OBJECT_LOCK (self);
  self->rebuild = true;
  GST_OBJECT_UNLOCK (self);
  return TRUE;
}

static gboolean
gst_vg_pose_estimator_stop (GstBaseTransform * trans)
{
  auto *self = GST_VG_POSE_ESTIMATOR (trans);
  delete self->stream;
  self->stream = new PoseStream ();
  return TRUE;
}

static void
gst_vg_pose_estimator_finalize (GObject * object)
{
  auto *self = GST_VG_POSE_ESTIMATOR (object);
  delete self->settings;
  delete self->stream;
  G_OBJECT_CLASS (gst_vg_pose_estimator_parent_class)->finalize (object);
}

static void
gst_vg_pose_estimator_class_init (GstVgPoseEstimatorClass * klass)
{
  auto *gobject_class = G_OBJECT_CLASS (klass);
  auto *element_class = GST_ELEMENT_CLASS (klass);
  auto *trans_class = GST_BASE_TRANSFORM_CLASS (klass);
  auto *analyzer_class = GST_VG_ANALYZER_CLASS (klass);

  gobject_class->set_property = gst_vg_pose_estimator_set_property;
  gobject_class->get_property = gst_vg_pose_estimator_get_property;
  gobject_class->finalize = gst_vg_pose_estimator_finalize;

  g_object_class_install_property (gobject_class, PROP_CALIBRATION,
      g_param_spec_string ("calibration", "Calibration",
          "The camera calibration file (OpenCV YAML with camera_matrix, "
          "distortion_coefficients, image_width, image_height, as vguide calibrate "
          "writes it); the intrinsics scale to the frame's size. Unset: no pose. "
          "Default unset.", DEFAULT_CALIBRATION,
          GParamFlags (G_PARAM_READWRITE | G_PARAM_STATIC_STRINGS | GST_PARAM_MUTABLE_PLAYING)));
  g_object_class_install_property (gobject_class, PROP_DIAMETER,
      vgst::param_double ("diameter", "Diameter",
          "The printed ring's outer diameter in metres (0 or less is refused)", 0.0, 1000.0,
          DEFAULT_DIAMETER));
  g_object_class_install_property (gobject_class, PROP_PIXEL_NOISE,
      vgst::param_double ("pixel-noise", "Pixel noise",
          "Standard deviation of a measured point in pixels, propagated into the pose's sigmas",
          0.01, 10.0, DEFAULT_PIXEL_NOISE));
  g_object_class_install_property (gobject_class, PROP_TRACK,
      vgst::param_boolean ("track", "Track",
          "Track the target over frames (smoothing, prediction through losses, jump rejection)",
          DEFAULT_TRACK));
  g_object_class_install_property (gobject_class, PROP_SEARCH_REGION,
      vgst::param_boolean ("search-region", "Search region",
          "While a target is tracked, ask the detector upstream (with the event "
          "\"" VG_SEARCH_REGION_EVENT "\") to search only the region around the next "
          "frame's prediction (the target's extent plus three sigmas) and to refit the ring "
          "where it is expected (last frame's ring at the predicted centre, grown or shrunk "
          "by its own rate of growth, as a descending camera's pad grows), and the whole "
          "frame again once the track is lost: a tracked frame costs a fraction of a full "
          "search", DEFAULT_SEARCH_REGION));
  g_object_class_install_property (gobject_class, PROP_MAX_PREDICTED,
      vgst::param_int ("max-predicted", "Maximum predicted frames",
          "Frames the track is predicted without a detection before it is dropped", 0, 1000,
          DEFAULT_MAX_PREDICTED));
  g_object_class_install_property (gobject_class, PROP_GATE,
      vgst::param_double ("gate", "Gate",
          "A detection further from the prediction than this many sigmas is a jump and rejected",
          1.0, 100.0, DEFAULT_GATE));

  gst_element_class_set_static_metadata (element_class, "vguide pose estimator",
      "Filter/Analyzer/Video",
      "The landing target in metres (camera frame) and its track: VgPoseMeta on each buffer",
      "vguide");

  trans_class->start = GST_DEBUG_FUNCPTR (gst_vg_pose_estimator_start);
  trans_class->sink_event = GST_DEBUG_FUNCPTR (gst_vg_pose_estimator_sink_event);
  trans_class->stop = GST_DEBUG_FUNCPTR (gst_vg_pose_estimator_stop);
  analyzer_class->analyze = GST_DEBUG_FUNCPTR (gst_vg_pose_estimator_analyze);
  /* It reads the detections and the frame's size, never its pixels: a
   * frame in CUDA memory (a CUDA chain fed by cudaupload) passes as it is,
   * nothing copied down. */
  analyzer_class->reads_no_pixels = TRUE;
  gst_vg_analyzer_class_add_device_templates (element_class);
}

static void
gst_vg_pose_estimator_init (GstVgPoseEstimator * self)
{
  self->settings = new PoseSettings ();
  self->stream = new PoseStream ();
  self->rebuild = true;
}
