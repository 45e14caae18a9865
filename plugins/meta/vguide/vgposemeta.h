/* vguide pose metadata: the landing target in metres, added by
 * vgposeestimator beside the analysis meta (vguide/vgmeta.h).
 *
 * One VgPoseMeta per buffer: a pose for each detection that had one
 * (detection = the VgDetection's id in the buffer's VgAnalysisMeta), and the
 * tracker's target for the frame, when a track exists. Positions are metres
 * in the camera frame: x right, y down, z along the optical axis; they do
 * not change when the frame is rescaled, the target's pixel fields do.
 *
 * A separate meta (not entries in VgAnalysisMeta) so that applications that
 * only want detections need not know about it; link vguide-pose-meta-1.0.
 */
#ifndef VGUIDE_VGPOSEMETA_H
#define VGUIDE_VGPOSEMETA_H

#include <gst/gst.h>

G_BEGIN_DECLS

typedef enum {
  VG_POSE_SOURCE_RING = 0,    /* the ring's ellipse (figure's centre for the ambiguity) */
  VG_POSE_SOURCE_FIGURE = 1,  /* the figure's points alone (close range) */
} VgPoseSource;

/* "ring" / "figure"; NULL for an unknown value. */
const gchar *vg_pose_source_to_string (VgPoseSource source);

typedef struct {
  gint detection;            /* the VgDetection's id */
  VgPoseSource source;
  gfloat x, y, z;            /* metres, camera frame */
  gfloat sigma_x, sigma_y, sigma_z;  /* metres, standard deviations */
  gboolean has_yaw;          /* triangles only */
  gfloat yaw_deg;            /* the pattern's up seen along the optical axis, clockwise from image up, [0, 360) */
  gfloat sigma_yaw_deg;
  gfloat qw, qx, qy, qz;     /* the pattern's axes (right, down, normal away from the camera) in the camera frame */
  gfloat size_rad;           /* the ring's angular diameter */
} VgPose;

typedef struct {
  gint track_id;             /* a new id each time a track starts */
  gint detection;            /* the detection it took this frame, or -1 (VG_ID_NONE) */
  gboolean predicted;        /* no detection used this frame: a prediction */
  gboolean rejected;         /* a detection came but was rejected as a jump */
  gint predicted_frames;     /* consecutive predicted frames */
  gfloat x_px, y_px;         /* filtered image position */
  gfloat vx_px, vy_px;       /* px/s */
  gfloat radius_px;
  gboolean has_position;
  gfloat x, y, z;            /* metres, filtered */
  gfloat sigma_x, sigma_y, sigma_z;
  gfloat vx, vy, vz;         /* m/s */
  gboolean has_yaw;
  gfloat yaw_deg;
  gfloat size_rad;
  gint roi_x, roi_y, roi_width, roi_height;  /* where to search next frame */
} VgTarget;

GType vg_pose_meta_api_get_type (void);
#define VG_POSE_META_API_TYPE (vg_pose_meta_api_get_type ())
const GstMetaInfo *vg_pose_meta_get_info (void);
#define VG_POSE_META_INFO (vg_pose_meta_get_info ())

typedef struct _VgPoseMeta VgPoseMeta;

VgPoseMeta *gst_buffer_get_vg_pose_meta (GstBuffer * buffer);
/* Added empty when absent (@buffer must be writable then). */
VgPoseMeta *vg_pose_meta_get_or_add (GstBuffer * buffer);

void vg_pose_meta_add_pose (VgPoseMeta * meta, const VgPose * pose);
guint vg_pose_meta_n_poses (const VgPoseMeta * meta);
const VgPose *vg_pose_meta_get_pose (const VgPoseMeta * meta, guint index);
/* The pose of detection @detection, or NULL. */
const VgPose *vg_pose_meta_find_pose (const VgPoseMeta * meta, gint detection);

void vg_pose_meta_set_target (VgPoseMeta * meta, const VgTarget * target);
/* NULL when the frame has no tracked target. */
const VgTarget *vg_pose_meta_get_target (const VgPoseMeta * meta);

G_END_DECLS

#endif /* VGUIDE_VGPOSEMETA_H */
