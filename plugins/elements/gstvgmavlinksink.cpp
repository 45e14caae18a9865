// vgmavlinksink: the landing target to the autopilot. Each frame's target
// (the tracker's when vgposeestimator tracks, else the best detection's pose)
// goes out as a MAVLink 2 LANDING_TARGET over UDP, at the frame rate or a set
// rate, with a HEARTBEAT once a second. Packed by vision/mavlink_landing.h.
// A destination that cannot be reached is a warning: the pipeline runs on.
#include "elements.h"
#include "vgcommon.h"

#include <gst/base/gstbasesink.h>
#include <vguide/vgmeta.h>
#include <vguide/vgposemeta.h>

#include "vision/mavlink_landing.h"

#include <opencv2/calib3d.hpp>

#include <arpa/inet.h>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <netdb.h>
#include <string>
#include <sys/socket.h>
#include <unistd.h>

GST_DEBUG_CATEGORY_STATIC (gst_vg_mavlink_sink_debug);
#define GST_CAT_DEFAULT gst_vg_mavlink_sink_debug

#define GST_TYPE_VG_MAVLINK_SINK (gst_vg_mavlink_sink_get_type ())
G_DECLARE_FINAL_TYPE (GstVgMavlinkSink, gst_vg_mavlink_sink, GST, VG_MAVLINK_SINK, GstBaseSink)

typedef enum {
  GST_VG_MAV_FRAME_BODY_FRD,
  GST_VG_MAV_FRAME_CAMERA,
} GstVgMavFrame;

#define GST_TYPE_VG_MAV_FRAME (gst_vg_mav_frame_get_type ())
static GType gst_vg_mav_frame_get_type (void);

/* A downward camera whose image top points forward: body forward = -y,
 * right = x, down = z (the optical axis). */
#define DEFAULT_CAMERA_TO_BODY "0,-1,0, 1,0,0, 0,0,1"
#define DEFAULT_HOST "127.0.0.1"
#define DEFAULT_PORT 14550
#define DEFAULT_FRAME GST_VG_MAV_FRAME_BODY_FRD
#define DEFAULT_RATE 0.0
#define DEFAULT_SYSTEM_ID 1
#define DEFAULT_COMPONENT_ID vg::mavlink::kCompIdOnboardComputer
#define DEFAULT_TARGET_NUM 0
#define DEFAULT_HEARTBEAT TRUE

enum {
  PROP_0,
  PROP_HOST,
  PROP_PORT,
  PROP_FRAME,
  PROP_CAMERA_TO_BODY,
  PROP_RATE,
  PROP_SYSTEM_ID,
  PROP_COMPONENT_ID,
  PROP_TARGET_NUM,
  PROP_HEARTBEAT,
};

struct MavSettings {
  std::string host = DEFAULT_HOST;
  int port = DEFAULT_PORT;
  GstVgMavFrame frame = DEFAULT_FRAME;
  std::string camera_to_body = DEFAULT_CAMERA_TO_BODY;
  cv::Matx33d rotation{0, -1, 0, 1, 0, 0, 0, 0, 1};
  double rate = DEFAULT_RATE;
  int system_id = DEFAULT_SYSTEM_ID, component_id = DEFAULT_COMPONENT_ID;
  int target_num = DEFAULT_TARGET_NUM;
  bool heartbeat = DEFAULT_HEARTBEAT;
};

/* From start() to stop(). */
struct MavState {
  int socket = -1;
  sockaddr_storage address{};
  socklen_t address_len = 0;
  vg::mavlink::Framer framer;
  gint64 last_heartbeat_us = -1;
  gint64 last_target_us = -1;
  bool opened = false;
  bool warned_send = false;
  guint64 sent_targets = 0;
};

struct _GstVgMavlinkSink {
  GstBaseSink parent;
  MavSettings *settings;  /* under the object lock */
  MavState *state;
};

G_DEFINE_TYPE_WITH_CODE (GstVgMavlinkSink, gst_vg_mavlink_sink, GST_TYPE_BASE_SINK,
    GST_DEBUG_CATEGORY_INIT (gst_vg_mavlink_sink_debug, "vgmavlinksink", 0,
        "vguide MAVLink LANDING_TARGET sink"));
GST_ELEMENT_REGISTER_DEFINE (vgmavlinksink, "vgmavlinksink", GST_RANK_NONE,
    GST_TYPE_VG_MAVLINK_SINK);

static GstStaticPadTemplate sink_template = GST_STATIC_PAD_TEMPLATE ("sink",
    GST_PAD_SINK, GST_PAD_ALWAYS, GST_STATIC_CAPS ("video/x-raw(ANY)"));

static GType
gst_vg_mav_frame_get_type (void)
{
  static GType type = 0;
  static const GEnumValue values[] = {
    {GST_VG_MAV_FRAME_BODY_FRD,
        "MAV_FRAME_BODY_FRD: x/y/z rotated by camera-to-body (forward, right, down)", "body-frd"},
    {GST_VG_MAV_FRAME_CAMERA,
        "Camera axes (x right, y down, z along the optical axis), unrotated, for autopilots "
          "that apply the camera's orientation themselves; the frame byte says MAV_FRAME_BODY_FRD",
        "camera"},
    {0, nullptr, nullptr},
  };
  if (g_once_init_enter (&type))
    g_once_init_leave (&type, g_enum_register_static ("GstVgMavFrame", values));
  return type;
}

/* Nine numbers, row-major, a rotation (orthonormal to 1e-3); false otherwise. */
static bool
parse_rotation (const gchar * text, cv::Matx33d & out)
{
  if (!text)
    return false;
  gchar **parts = g_strsplit_set (text, ", ", -1);
  std::vector<double> v;
  for (gchar **p = parts; *p; ++p) {
    if (!**p)
      continue;
    gchar *end = nullptr;
    const double x = g_ascii_strtod (*p, &end);
    if (end == *p || *end) {
      g_strfreev (parts);
      return false;
    }
    v.push_back (x);
  }
  g_strfreev (parts);
  if (v.size () != 9)
    return false;
  const cv::Matx33d r (v.data ());
  if (cv::norm (r * r.t () - cv::Matx33d::eye ()) > 1e-3 || cv::determinant (r) < 0)
    return false;
  out = r;
  return true;
}

static void
gst_vg_mavlink_sink_set_property (GObject * object, guint prop_id, const GValue * value,
    GParamSpec * pspec)
{
  auto *self = GST_VG_MAVLINK_SINK (object);
  GST_OBJECT_LOCK (self);
  MavSettings & s = *self->settings;
  switch (prop_id) {
    case PROP_HOST:
      s.host = g_value_get_string (value) ? g_value_get_string (value) : "";
      break;
    case PROP_PORT:
      s.port = g_value_get_int (value);
      break;
    case PROP_FRAME:
      s.frame = GstVgMavFrame (g_value_get_enum (value));
      break;
    case PROP_CAMERA_TO_BODY:{
      cv::Matx33d r;
      const gchar *text = g_value_get_string (value);
      if (parse_rotation (text, r)) {
        s.rotation = r;
        s.camera_to_body = text;
      } else {
        GST_OBJECT_UNLOCK (self);
        GST_ELEMENT_WARNING (self, RESOURCE, SETTINGS,
            ("camera-to-body \"%s\" is not a rotation (nine numbers, row-major): keeping \"%s\"",
                text ? text : "", s.camera_to_body.c_str ()), (nullptr));
        return;
      }
      break;
    }
    case PROP_RATE:
      s.rate = g_value_get_double (value);
      break;
    case PROP_SYSTEM_ID:
      s.system_id = g_value_get_int (value);
      break;
    case PROP_COMPONENT_ID:
      s.component_id = g_value_get_int (value);
      break;
    case PROP_TARGET_NUM:
      s.target_num = g_value_get_int (value);
      break;
    case PROP_HEARTBEAT:
      s.heartbeat = g_value_get_boolean (value);
      break;
    default:
      G_OBJECT_WARN_INVALID_PROPERTY_ID (object, prop_id, pspec);
      break;
  }
  GST_OBJECT_UNLOCK (self);
}

static void
gst_vg_mavlink_sink_get_property (GObject * object, guint prop_id, GValue * value,
    GParamSpec * pspec)
{
  auto *self = GST_VG_MAVLINK_SINK (object);
  GST_OBJECT_LOCK (self);
  const MavSettings & s = *self->settings;
  switch (prop_id) {
    case PROP_HOST:
      g_value_set_string (value, s.host.c_str ());
      break;
    case PROP_PORT:
      g_value_set_int (value, s.port);
      break;
    case PROP_FRAME:
      g_value_set_enum (value, s.frame);
      break;
    case PROP_CAMERA_TO_BODY:
      g_value_set_string (value, s.camera_to_body.c_str ());
      break;
    case PROP_RATE:
      g_value_set_double (value, s.rate);
      break;
    case PROP_SYSTEM_ID:
      g_value_set_int (value, s.system_id);
      break;
    case PROP_COMPONENT_ID:
      g_value_set_int (value, s.component_id);
      break;
    case PROP_TARGET_NUM:
      g_value_set_int (value, s.target_num);
      break;
    case PROP_HEARTBEAT:
      g_value_set_boolean (value, s.heartbeat);
      break;
    default:
      G_OBJECT_WARN_INVALID_PROPERTY_ID (object, prop_id, pspec);
      break;
  }
  GST_OBJECT_UNLOCK (self);
}

static void
send_bytes (GstVgMavlinkSink * self, const std::vector<uint8_t> & bytes)
{
  MavState & st = *self->state;
  if (st.socket < 0)
    return;
  if (sendto (st.socket, bytes.data (), bytes.size (), MSG_DONTWAIT,
          reinterpret_cast<const sockaddr *> (&st.address), st.address_len) < 0) {
    const int err = errno;
    if (!st.warned_send) {
      st.warned_send = true;
      GST_ELEMENT_WARNING (self, RESOURCE, WRITE,
          ("Could not send MAVLink to the autopilot: %s (going on; warned once)",
              g_strerror (err)), (nullptr));
    }
  }
}

/* The destination, on the first frame (so its warning reaches the bus the
 * application watches by then); a failure is warned once and sends nothing. */
static void
open_destination (GstVgMavlinkSink * self, const MavSettings & s)
{
  MavState & st = *self->state;
  st.opened = true;
  addrinfo hints{}, *found = nullptr;
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = SOCK_DGRAM;
  const std::string port = std::to_string (s.port);
  const int rc = getaddrinfo (s.host.c_str (), port.c_str (), &hints, &found);
  if (rc != 0 || !found) {
    GST_ELEMENT_WARNING (self, RESOURCE, NOT_FOUND,
        ("Cannot resolve the autopilot's host \"%s\": %s; nothing is sent", s.host.c_str (),
            gai_strerror (rc)), (nullptr));
    return;  /* the pipeline keeps running */
  }
  st.socket = socket (found->ai_family, SOCK_DGRAM, 0);
  std::memcpy (&st.address, found->ai_addr, found->ai_addrlen);
  st.address_len = found->ai_addrlen;
  freeaddrinfo (found);
  if (st.socket < 0)
    GST_ELEMENT_WARNING (self, RESOURCE, OPEN_WRITE,
        ("Cannot open a UDP socket: %s; nothing is sent", g_strerror (errno)), (nullptr));
}

static gboolean
gst_vg_mavlink_sink_start (GstBaseSink * sink)
{
  auto *self = GST_VG_MAVLINK_SINK (sink);
  GST_OBJECT_LOCK (self);
  const MavSettings s = *self->settings;
  GST_OBJECT_UNLOCK (self);
  delete self->state;
  self->state = new MavState ();
  self->state->framer = vg::mavlink::Framer (uint8_t (s.system_id), uint8_t (s.component_id));
  return TRUE;
}

static gboolean
gst_vg_mavlink_sink_stop (GstBaseSink * sink)
{
  auto *self = GST_VG_MAVLINK_SINK (sink);
  if (self->state && self->state->socket >= 0)
    close (self->state->socket);
  delete self->state;
  self->state = nullptr;
  return TRUE;
}

/* The target to send: the tracker's, else the best-scored detection's pose. */
static bool
pick_target (GstBuffer * buffer, cv::Vec3d & position, cv::Vec4d & q, double & size_rad)
{
  const VgPoseMeta *pm = gst_buffer_get_vg_pose_meta (buffer);
  if (!pm)
    return false;
  const VgTarget *t = vg_pose_meta_get_target (pm);
  const VgAnalysisMeta *am = gst_buffer_get_vg_analysis_meta (buffer);
  const VgPose *best = nullptr;
  float best_score = -1;
  for (guint i = 0; i < vg_pose_meta_n_poses (pm); ++i) {
    const VgPose *p = vg_pose_meta_get_pose (pm, i);
    float score = 0;
    for (guint k = 0; am && k < vg_analysis_meta_n_detections (am); ++k)
      if (vg_analysis_meta_get_detection (am, k)->id == p->detection)
        score = vg_analysis_meta_get_detection (am, k)->score;
    if (t && !t->predicted && t->detection == p->detection)
      score = 2;  /* the tracked one */
    if (score > best_score)
      best = p, best_score = score;
  }
  if (t && t->has_position) {
    position = {t->x, t->y, t->z};
    size_rad = t->size_rad;
    if (t->has_yaw) {
      /* The tracked yaw about the optical axis, the tilt left out. */
      const double h = 0.5 * t->yaw_deg * CV_PI / 180.0;
      q = {std::cos (h), 0, 0, std::sin (h)};
    } else {
      q = best ? cv::Vec4d (best->qw, best->qx, best->qy, best->qz) : cv::Vec4d (1, 0, 0, 0);
    }
    return true;
  }
  if (!best)
    return false;
  position = {best->x, best->y, best->z};
  q = {best->qw, best->qx, best->qy, best->qz};
  size_rad = best->size_rad;
  return true;
}

static cv::Vec4d
quaternion_product (const cv::Vec4d & a, const cv::Vec4d & b)
{
  return {a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3],
    a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2],
    a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1],
    a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0]};
}

static cv::Vec4d
quaternion_of (const cv::Matx33d & r)
{
  cv::Vec3d rv;
  cv::Rodrigues (r, rv);
  const double angle = cv::norm (rv);
  if (angle < 1e-12)
    return {1, 0, 0, 0};
  const cv::Vec3d axis = rv / angle;
  const double s = std::sin (0.5 * angle);
  return {std::cos (0.5 * angle), s * axis[0], s * axis[1], s * axis[2]};
}

static GstFlowReturn
gst_vg_mavlink_sink_render (GstBaseSink * sink, GstBuffer * buffer)
{
  auto *self = GST_VG_MAVLINK_SINK (sink);
  MavState & st = *self->state;
  GST_OBJECT_LOCK (self);
  const MavSettings s = *self->settings;
  GST_OBJECT_UNLOCK (self);

  if (!st.opened)
    open_destination (self, s);
  const gint64 now = g_get_monotonic_time ();
  if (s.heartbeat && (st.last_heartbeat_us < 0 || now - st.last_heartbeat_us >= G_USEC_PER_SEC)) {
    st.last_heartbeat_us = now;
    send_bytes (self, st.framer.frame (vg::mavlink::Heartbeat{}));
  }
  if (s.rate > 0 && st.last_target_us >= 0 && now - st.last_target_us < G_USEC_PER_SEC / s.rate)
    return GST_FLOW_OK;

  cv::Vec3d cam;
  cv::Vec4d q;
  double size_rad = 0;
  if (!pick_target (buffer, cam, q, size_rad))
    return GST_FLOW_OK;

  vg::mavlink::LandingTarget m;
  const GstClockTime pts = GST_BUFFER_PTS (buffer);
  m.time_usec = GST_CLOCK_TIME_IS_VALID (pts) ? pts / 1000 : guint64 (g_get_real_time ());
  m.target_num = uint8_t (s.target_num);
  m.frame = vg::mavlink::kFrameBodyFrd;
  /* The angles are the target's offset from the image centre, in the camera's axes. */
  m.angle_x = float (std::atan2 (cam[0], cam[2]));
  m.angle_y = float (std::atan2 (cam[1], cam[2]));
  m.distance = float (cv::norm (cam));
  m.size_x = m.size_y = float (size_rad);
  cv::Vec3d out = cam;
  if (s.frame == GST_VG_MAV_FRAME_BODY_FRD) {
    out = s.rotation * cam;
    q = quaternion_product (quaternion_of (s.rotation), q);
  }
  m.x = float (out[0]), m.y = float (out[1]), m.z = float (out[2]);
  for (int k = 0; k < 4; ++k)
    m.q[k] = float (q[k]);
  m.type = vg::mavlink::kTargetVisionFiducial;
  m.position_valid = 1;
  send_bytes (self, st.framer.frame (m));
  st.last_target_us = now;
  st.sent_targets++;
  return GST_FLOW_OK;
}

static void
gst_vg_mavlink_sink_finalize (GObject * object)
{
  auto *self = GST_VG_MAVLINK_SINK (object);
  delete self->settings;
  delete self->state;
  G_OBJECT_CLASS (gst_vg_mavlink_sink_parent_class)->finalize (object);
}

static void
gst_vg_mavlink_sink_class_init (GstVgMavlinkSinkClass * klass)
{
  auto *gobject_class = G_OBJECT_CLASS (klass);
  auto *element_class = GST_ELEMENT_CLASS (klass);
  auto *sink_class = GST_BASE_SINK_CLASS (klass);

  gobject_class->set_property = gst_vg_mavlink_sink_set_property;
  gobject_class->get_property = gst_vg_mavlink_sink_get_property;
  gobject_class->finalize = gst_vg_mavlink_sink_finalize;

  const GParamFlags ready = GParamFlags (G_PARAM_READWRITE | G_PARAM_STATIC_STRINGS |
      GST_PARAM_MUTABLE_READY);
  g_object_class_install_property (gobject_class, PROP_HOST,
      g_param_spec_string ("host", "Host",
          "The autopilot's (or the MAVLink router's) host name or address; read when the "
          "pipeline starts. Default \"" DEFAULT_HOST "\".", DEFAULT_HOST, ready));
  g_object_class_install_property (gobject_class, PROP_PORT,
      g_param_spec_int ("port", "Port",
          "The UDP port MAVLink is sent to. Range 1 to 65535, default 14550.", 1, 65535,
          DEFAULT_PORT, ready));
  g_object_class_install_property (gobject_class, PROP_FRAME,
      vgst::param_enum ("frame", "Frame", "The frame x, y, z and q are given in",
          GST_TYPE_VG_MAV_FRAME, DEFAULT_FRAME));
  g_object_class_install_property (gobject_class, PROP_CAMERA_TO_BODY,
      g_param_spec_string ("camera-to-body", "Camera to body",
          "The rotation from camera axes (x right, y down, z optical axis) to the body's "
          "FRD axes, nine numbers row-major; the default is a downward camera with the "
          "image's top forward. Default \"" DEFAULT_CAMERA_TO_BODY "\".",
          DEFAULT_CAMERA_TO_BODY, GParamFlags (G_PARAM_READWRITE | G_PARAM_STATIC_STRINGS |
              GST_PARAM_MUTABLE_PLAYING)));
  g_object_class_install_property (gobject_class, PROP_RATE,
      vgst::param_double ("rate", "Rate",
          "Most LANDING_TARGET messages a second (0 = one per frame with a target)", 0.0,
          1000.0, DEFAULT_RATE));
  g_object_class_install_property (gobject_class, PROP_SYSTEM_ID,
      vgst::param_int ("system-id", "System id", "The MAVLink system id sent", 1, 255,
          DEFAULT_SYSTEM_ID));
  g_object_class_install_property (gobject_class, PROP_COMPONENT_ID,
      vgst::param_int ("component-id", "Component id",
          "The MAVLink component id sent (191 = MAV_COMP_ID_ONBOARD_COMPUTER)", 1, 255,
          DEFAULT_COMPONENT_ID));
  g_object_class_install_property (gobject_class, PROP_TARGET_NUM,
      vgst::param_int ("target-num", "Target number", "LANDING_TARGET's target_num", 0, 255,
          DEFAULT_TARGET_NUM));
  g_object_class_install_property (gobject_class, PROP_HEARTBEAT,
      vgst::param_boolean ("heartbeat", "Heartbeat", "Send a HEARTBEAT once a second",
          DEFAULT_HEARTBEAT));

  gst_element_class_add_static_pad_template (element_class, &sink_template);
  gst_element_class_set_static_metadata (element_class, "vguide MAVLink sink",
      "Sink/Network",
      "Sends the landing target as MAVLink 2 LANDING_TARGET over UDP, with a heartbeat",
      "vguide");

  sink_class->start = GST_DEBUG_FUNCPTR (gst_vg_mavlink_sink_start);
  sink_class->stop = GST_DEBUG_FUNCPTR (gst_vg_mavlink_sink_stop);
  sink_class->render = GST_DEBUG_FUNCPTR (gst_vg_mavlink_sink_render);

  gst_type_mark_as_plugin_api (GST_TYPE_VG_MAV_FRAME, GstPluginAPIFlags (0));
}

static void
gst_vg_mavlink_sink_init (GstVgMavlinkSink * self)
{
  self->settings = new MavSettings ();
  self->state = nullptr;
  gst_base_sink_set_sync (GST_BASE_SINK (self), FALSE);
}
