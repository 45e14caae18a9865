/* vguide pose metadata: see vguide/vgposemeta.h. */
#include "vguide/vgposemeta.h"

#include <gst/video/video.h>
#include <string.h>

struct _VgPoseMeta {
  GstMeta meta;
  GArray *poses;       /* VgPose */
  gboolean has_target;
  VgTarget target;
};

const gchar *
vg_pose_source_to_string (VgPoseSource source)
{
  return source == VG_POSE_SOURCE_RING ? "ring"
      : source == VG_POSE_SOURCE_FIGURE ? "figure" : NULL;
}

GType
vg_pose_meta_api_get_type (void)
{
  static GType type = 0;
  /* As the analysis meta: pixel fields follow the frame's size. */
  static const gchar *tags[] = { GST_META_TAG_VIDEO_STR,
    GST_META_TAG_VIDEO_ORIENTATION_STR, GST_META_TAG_VIDEO_SIZE_STR, NULL
  };
  if (g_once_init_enter (&type)) {
    GType t = gst_meta_api_type_register ("VgPoseMetaAPI", tags);
    g_once_init_leave (&type, t);
  }
  return type;
}

static gboolean
vg_pose_meta_init (GstMeta * meta, gpointer params, GstBuffer * buffer)
{
  VgPoseMeta *m = (VgPoseMeta *) meta;
  (void) params;
  (void) buffer;
  m->poses = g_array_new (FALSE, FALSE, sizeof (VgPose));
  m->has_target = FALSE;
  memset (&m->target, 0, sizeof m->target);
  return TRUE;
}

static void
vg_pose_meta_free (GstMeta * meta, GstBuffer * buffer)
{
  (void) buffer;
  g_array_unref (((VgPoseMeta *) meta)->poses);
}

static void
copy_into (VgPoseMeta * dst, const VgPoseMeta * src)
{
  g_array_append_vals (dst->poses, src->poses->data, src->poses->len);
  dst->has_target = src->has_target;
  dst->target = src->target;
}

static gboolean
vg_pose_meta_transform (GstBuffer * dest, GstMeta * meta, GstBuffer * buffer,
    GQuark type, gpointer data)
{
  const VgPoseMeta *src = (const VgPoseMeta *) meta;
  (void) buffer;
  if (gst_buffer_get_vg_pose_meta (dest))
    return TRUE;
  if (GST_META_TRANSFORM_IS_COPY (type)) {
    copy_into (vg_pose_meta_get_or_add (dest), src);
    return TRUE;
  }
  if (GST_VIDEO_META_TRANSFORM_IS_SCALE (type)) {
    const GstVideoMetaTransform *trans = (const GstVideoMetaTransform *) data;
    gint in_w = GST_VIDEO_INFO_WIDTH (trans->in_info);
    gint in_h = GST_VIDEO_INFO_HEIGHT (trans->in_info);
    if (in_w <= 0 || in_h <= 0)
      return FALSE;
    VgPoseMeta *dst = vg_pose_meta_get_or_add (dest);
    copy_into (dst, src);
    const gdouble sx = (gdouble) GST_VIDEO_INFO_WIDTH (trans->out_info) / in_w;
    const gdouble sy = (gdouble) GST_VIDEO_INFO_HEIGHT (trans->out_info) / in_h;
    VgTarget *t = &dst->target;
    t->x_px *= sx, t->y_px *= sy, t->vx_px *= sx, t->vy_px *= sy;
    t->radius_px *= 0.5 * (sx + sy);
    t->roi_x = (gint) (t->roi_x * sx), t->roi_y = (gint) (t->roi_y * sy);
    t->roi_width = (gint) (t->roi_width * sx + 0.5);
    t->roi_height = (gint) (t->roi_height * sy + 0.5);
    return TRUE;
  }
  return FALSE;
}

const GstMetaInfo *
vg_pose_meta_get_info (void)
{
  static const GstMetaInfo *info = NULL;
  if (g_once_init_enter ((GstMetaInfo **) & info)) {
    const GstMetaInfo *i = gst_meta_register (VG_POSE_META_API_TYPE,
        "VgPoseMeta", sizeof (VgPoseMeta), vg_pose_meta_init,
        vg_pose_meta_free, vg_pose_meta_transform);
    g_once_init_leave ((GstMetaInfo **) & info, (GstMetaInfo *) i);
  }
  return info;
}

VgPoseMeta *
gst_buffer_get_vg_pose_meta (GstBuffer * buffer)
{
  g_return_val_if_fail (GST_IS_BUFFER (buffer), NULL);
  return (VgPoseMeta *) gst_buffer_get_meta (buffer, VG_POSE_META_API_TYPE);
}

VgPoseMeta *
vg_pose_meta_get_or_add (GstBuffer * buffer)
{
  VgPoseMeta *meta = gst_buffer_get_vg_pose_meta (buffer);
  if (meta)
    return meta;
  g_return_val_if_fail (gst_buffer_is_writable (buffer), NULL);
  return (VgPoseMeta *) gst_buffer_add_meta (buffer, VG_POSE_META_INFO, NULL);
}

void
vg_pose_meta_add_pose (VgPoseMeta * meta, const VgPose * pose)
{
  g_return_if_fail (meta != NULL && pose != NULL);
  g_array_append_val (meta->poses, *pose);
}

guint
vg_pose_meta_n_poses (const VgPoseMeta * meta)
{
  g_return_val_if_fail (meta != NULL, 0);
  return meta->poses->len;
}

const VgPose *
vg_pose_meta_get_pose (const VgPoseMeta * meta, guint index)
{
  g_return_val_if_fail (meta != NULL, NULL);
  return index < meta->poses->len ? &g_array_index (meta->poses, VgPose, index) : NULL;
}

const VgPose *
vg_pose_meta_find_pose (const VgPoseMeta * meta, gint detection)
{
  g_return_val_if_fail (meta != NULL, NULL);
  for (guint i = 0; i < meta->poses->len; i++)
    if (g_array_index (meta->poses, VgPose, i).detection == detection)
      return &g_array_index (meta->poses, VgPose, i);
  return NULL;
}

void
vg_pose_meta_set_target (VgPoseMeta * meta, const VgTarget * target)
{
  g_return_if_fail (meta != NULL && target != NULL);
  meta->target = *target;
  meta->has_target = TRUE;
}

const VgTarget *
vg_pose_meta_get_target (const VgPoseMeta * meta)
{
  g_return_val_if_fail (meta != NULL, NULL);
  return meta->has_target ? &meta->target : NULL;
}
