/* vguide analysis metadata: see vguide/vgmeta.h. */
#include "vguide/vgmeta.h"

#include <gst/video/video.h>
#include <math.h>
#include <string.h>

/* A GRAY8 image the meta shares (never copies): scale_x/y map its pixels to
 * the frame's. */
typedef struct {
  GstBuffer *buffer;
  gint width, height, stride;
  gdouble scale_x, scale_y;
} VgImage;

struct _VgAnalysisMeta {
  GstMeta meta;

  gint next_id;
  guint stages;           /* VgStage flags */
  GArray *ellipses;       /* VgEllipse */
  GArray *segments;       /* VgSegment */
  GArray *lines;          /* VgLine */
  GArray *intersections;  /* VgIntersection */
  GArray *detections;     /* VgDetection */
  GArray *lanes;          /* VgLanes */

  VgImage mask;
  gboolean has_region;    /* the search region (a tracker's), frame pixels */
  gint region_x, region_y, region_width, region_height;
  gboolean has_predicted_ring;  /* where the tracker expects the ring */
  VgEllipse predicted_ring;

  /* Entries still being made (vg_analysis_meta_set_pending): */
  GRecMutex pending_lock; /* held by the resolving thread (recursively: its
                           * resolve adds entries), waited for by the others */
  gint pending_state;     /* PENDING_* (atomic) */
  VgAnalysisResolveFunc pending_resolve;
  gpointer pending_data;
  GDestroyNotify pending_destroy;  /* at free: the data outlives its resolve */
  gboolean pending_ellipses;  /* reading the ellipses resolves it too */
};

enum { PENDING_NONE = 0, PENDING_WAITING = 1, PENDING_RESOLVING = 2 };

/* Adds the pending entries, once, whoever asks first; a reader on another
 * thread meanwhile waits for them. */
static void
resolve_pending (const VgAnalysisMeta * meta)
{
  VgAnalysisMeta *m = (VgAnalysisMeta *) meta;  /* lazily made: logically const */
  if (g_atomic_int_get (&m->pending_state) == PENDING_NONE)
    return;
  g_rec_mutex_lock (&m->pending_lock);
  if (g_atomic_int_get (&m->pending_state) == PENDING_WAITING) {
    g_atomic_int_set (&m->pending_state, PENDING_RESOLVING);
    m->pending_resolve (m, m->pending_data);
    g_atomic_int_set (&m->pending_state, PENDING_NONE);
  }
  /* PENDING_RESOLVING here: this thread's own resolve, adding its entries. */
  g_rec_mutex_unlock (&m->pending_lock);
}

static void
clear_pending (VgAnalysisMeta * m)
{
  if (m->pending_destroy && m->pending_data)
    m->pending_destroy (m->pending_data);
  m->pending_resolve = NULL;
  m->pending_data = NULL;
  m->pending_destroy = NULL;
  m->pending_ellipses = FALSE;
}

static const gchar *const pattern_names[] = { "cross", "triangles" };

const gchar *
vg_pattern_to_string (VgPattern pattern)
{
  if ((guint) pattern < G_N_ELEMENTS (pattern_names))
    return pattern_names[pattern];
  return NULL;
}

gboolean
vg_pattern_from_string (const gchar * name, VgPattern * pattern)
{
  for (guint i = 0; name && i < G_N_ELEMENTS (pattern_names); i++) {
    if (g_str_equal (name, pattern_names[i])) {
      if (pattern)
        *pattern = (VgPattern) i;
      return TRUE;
    }
  }
  return FALSE;
}

/* ---- GstMeta plumbing ---- */

GType
vg_analysis_meta_api_get_type (void)
{
  static GType type = 0;
  /* Coordinates depend on the frame's size and orientation, not on its
   * colours: videoconvert keeps the meta, videoscale calls our transform with
   * the scale, and elements that flip or crop drop it. */
  static const gchar *tags[] = { GST_META_TAG_VIDEO_STR,
    GST_META_TAG_VIDEO_ORIENTATION_STR, GST_META_TAG_VIDEO_SIZE_STR, NULL
  };

  if (g_once_init_enter (&type)) {
    GType t = gst_meta_api_type_register ("VgAnalysisMetaAPI", tags);
    g_once_init_leave (&type, t);
  }
  return type;
}

static gboolean
vg_analysis_meta_init (GstMeta * meta, gpointer params, GstBuffer * buffer)
{
  VgAnalysisMeta *m = (VgAnalysisMeta *) meta;
  (void) params;
  (void) buffer;

  m->next_id = 0;
  m->stages = 0;
  m->ellipses = g_array_new (FALSE, FALSE, sizeof (VgEllipse));
  m->segments = g_array_new (FALSE, FALSE, sizeof (VgSegment));
  m->lines = g_array_new (FALSE, FALSE, sizeof (VgLine));
  m->intersections = g_array_new (FALSE, FALSE, sizeof (VgIntersection));
  m->detections = g_array_new (FALSE, FALSE, sizeof (VgDetection));
  m->lanes = g_array_new (FALSE, FALSE, sizeof (VgLanes));
  memset (&m->mask, 0, sizeof m->mask);
  m->has_region = FALSE;
  m->region_x = m->region_y = m->region_width = m->region_height = 0;
  m->has_predicted_ring = FALSE;
  memset (&m->predicted_ring, 0, sizeof m->predicted_ring);
  g_rec_mutex_init (&m->pending_lock);
  m->pending_state = PENDING_NONE;
  m->pending_resolve = NULL;
  m->pending_data = NULL;
  m->pending_destroy = NULL;
  m->pending_ellipses = FALSE;
  return TRUE;
}

static void
vg_analysis_meta_free (GstMeta * meta, GstBuffer * buffer)
{
  VgAnalysisMeta *m = (VgAnalysisMeta *) meta;
  (void) buffer;

  /* The pending data first: work still reading the mask (a refit on a
   * GPU) is done before the mask goes back to its pool. */
  clear_pending (m);
  g_array_unref (m->ellipses);
  g_array_unref (m->segments);
  g_array_unref (m->lines);
  g_array_unref (m->intersections);
  g_array_unref (m->detections);
  g_array_unref (m->lanes);
  gst_clear_buffer (&m->mask.buffer);
  g_rec_mutex_clear (&m->pending_lock);
}

/* The copy gets the entries, the pending ones made first (not what they
 * were made from). */
static void
copy_entries (VgAnalysisMeta * dst, const VgAnalysisMeta * src)
{
  resolve_pending (src);
  g_array_append_vals (dst->ellipses, src->ellipses->data, src->ellipses->len);
  g_array_append_vals (dst->segments, src->segments->data, src->segments->len);
  g_array_append_vals (dst->lines, src->lines->data, src->lines->len);
  g_array_append_vals (dst->intersections, src->intersections->data,
      src->intersections->len);
  g_array_append_vals (dst->detections, src->detections->data,
      src->detections->len);
  g_array_append_vals (dst->lanes, src->lanes->data, src->lanes->len);
  dst->next_id = src->next_id;
  dst->stages = src->stages;
  dst->mask = src->mask;
  if (dst->mask.buffer)
    gst_buffer_ref (dst->mask.buffer);
  dst->has_region = src->has_region;
  dst->region_x = src->region_x, dst->region_y = src->region_y;
  dst->region_width = src->region_width, dst->region_height = src->region_height;
  dst->has_predicted_ring = src->has_predicted_ring;
  dst->predicted_ring = src->predicted_ring;
}

/* The ellipse (cx, cy, w, h, angle) after scaling x by sx and y by sy: the
 * shape matrix of the scaled ellipse, its principal axes, written the way
 * closest to the original angle so an unscaled copy is the same numbers. */
static void
scale_ellipse (VgEllipse * e, gdouble sx, gdouble sy)
{
  const gdouble theta = e->angle_deg * G_PI / 180.0;
  const gdouble a = 0.5 * e->width, b = 0.5 * e->height;
  /* Conjugate semi-diameters after scaling: the columns of S R diag(a, b). */
  const gdouble ux = sx * a * cos (theta), uy = sy * a * sin (theta);
  const gdouble vx = -sx * b * sin (theta), vy = sy * b * cos (theta);
  const gdouble p = ux * ux + vx * vx, q = ux * uy + vx * vy,
      r = uy * uy + vy * vy;
  gdouble phi = 0.5 * atan2 (2.0 * q, p - r);
  gdouble e1 = p * cos (phi) * cos (phi) + 2.0 * q * sin (phi) * cos (phi) +
      r * sin (phi) * sin (phi);
  gdouble e2 = p + r - e1;
  gdouble phi_deg = phi * 180.0 / G_PI;
  /* The same ellipse written with the axes swapped and 90 degrees added. */
  gdouble d0 = fmod (fabs (phi_deg - e->angle_deg), 180.0);
  gdouble d1 = fmod (fabs (phi_deg + 90.0 - e->angle_deg), 180.0);
  d0 = MIN (d0, 180.0 - d0);
  d1 = MIN (d1, 180.0 - d1);
  if (d1 < d0) {
    gdouble t = e1;
    e1 = e2;
    e2 = t;
    phi_deg += 90.0;
  }
  /* Keep the angle in the original's half turn. */
  while (phi_deg - e->angle_deg > 90.0)
    phi_deg -= 180.0;
  while (phi_deg - e->angle_deg < -90.0)
    phi_deg += 180.0;

  e->cx *= sx;
  e->cy *= sy;
  e->width = 2.0 * sqrt (MAX (e1, 0.0));
  e->height = 2.0 * sqrt (MAX (e2, 0.0));
  e->angle_deg = phi_deg;
  e->inner_radius *= sqrt (sx * sy);
}

static gdouble
line_angle_deg (const VgLine * a, const VgLine * b)
{
  gdouble da = atan2 (a->y1 - a->y0, a->x1 - a->x0);
  gdouble db = atan2 (b->y1 - b->y0, b->x1 - b->x0);
  gdouble d = fmod (fabs (da - db) * 180.0 / G_PI, 180.0);
  return d > 90.0 ? 180.0 - d : d;
}

/* A lane line's frame pixels after scaling x by sx and y by sy; the metres
 * of the bird's-eye fit do not change. x' = sx*x(y'/sy). */
static void
scale_lane_line (VgLaneLine * line, gdouble sx, gdouble sy)
{
  line->fit_px[0] *= sx / (sy * sy);
  line->fit_px[1] *= sx / sy;
  line->fit_px[2] *= sx;
  for (guint p = 0; p < line->n_points && p < VG_LANE_MAX_POINTS; p++) {
    line->points[p][0] *= sx;
    line->points[p][1] *= sy;
  }
}

static void
scale_entries (VgAnalysisMeta * m, gdouble sx, gdouble sy)
{
  for (guint i = 0; i < m->ellipses->len; i++)
    scale_ellipse (&g_array_index (m->ellipses, VgEllipse, i), sx, sy);

  for (guint i = 0; i < m->segments->len; i++) {
    VgSegment *s = &g_array_index (m->segments, VgSegment, i);
    s->x0 *= sx, s->x1 *= sx, s->y0 *= sy, s->y1 *= sy;
  }
  for (guint i = 0; i < m->lines->len; i++) {
    VgLine *l = &g_array_index (m->lines, VgLine, i);
    l->x0 *= sx, l->x1 *= sx, l->y0 *= sy, l->y1 *= sy;
  }
  for (guint i = 0; i < m->intersections->len; i++) {
    VgIntersection *x = &g_array_index (m->intersections, VgIntersection, i);
    const VgLine *a = vg_analysis_meta_find_line (m, x->parent);
    const VgLine *b = vg_analysis_meta_find_line (m, x->line_b);
    x->x *= sx;
    x->y *= sy;
    if (a && b)
      x->angle_deg = line_angle_deg (a, b);
  }
  for (guint i = 0; i < m->detections->len; i++) {
    VgDetection *d = &g_array_index (m->detections, VgDetection, i);
    const VgEllipse *ring = vg_analysis_meta_find_ellipse (m, d->parent);
    d->x *= sx;
    d->y *= sy;
    if (d->has_heading) {
      /* The heading's direction (sin h, -cos h) in image axes, scaled. */
      gdouble h = d->heading_deg * G_PI / 180.0;
      gdouble nh = atan2 (sx * sin (h), sy * cos (h)) * 180.0 / G_PI;
      d->heading_deg = nh < 0 ? nh + 360.0 : nh;
      if (d->heading_deg >= 360.0f)
        d->heading_deg = 0.0f;
    }
    if (d->has_radius)
      d->radius_px = ring ? 0.25f * (ring->width + ring->height)
          : d->radius_px * 0.5 * (sx + sy);
  }
  for (guint i = 0; i < m->lanes->len; i++) {
    VgLanes *l = &g_array_index (m->lanes, VgLanes, i);
    scale_lane_line (&l->left, sx, sy);
    scale_lane_line (&l->right, sx, sy);
  }
  m->mask.scale_x *= sx;
  m->mask.scale_y *= sy;
  if (m->has_predicted_ring)
    scale_ellipse (&m->predicted_ring, sx, sy);
  if (m->has_region) {
    /* The rectangle that holds the scaled one. */
    const gdouble x0 = m->region_x * sx, y0 = m->region_y * sy;
    const gdouble x1 = (m->region_x + m->region_width) * sx, y1 = (m->region_y + m->region_height) * sy;
    m->region_x = (gint) floor (x0), m->region_y = (gint) floor (y0);
    m->region_width = (gint) ceil (x1) - m->region_x, m->region_height = (gint) ceil (y1) - m->region_y;
  }

}

static gboolean
vg_analysis_meta_transform (GstBuffer * dest, GstMeta * meta,
    GstBuffer * buffer, GQuark type, gpointer data)
{
  const VgAnalysisMeta *src = (const VgAnalysisMeta *) meta;
  VgAnalysisMeta *dst;
  (void) buffer;

  if (GST_META_TRANSFORM_IS_COPY (type)) {
    /* A region copy of a video buffer is still the same frame's pixels. */
    if (gst_buffer_get_vg_analysis_meta (dest))
      return TRUE;
    dst = vg_analysis_meta_get_or_add (dest);
    copy_entries (dst, src);
    return TRUE;
  }

  if (GST_VIDEO_META_TRANSFORM_IS_SCALE (type)) {
    const GstVideoMetaTransform *trans = (const GstVideoMetaTransform *) data;
    gint in_w = GST_VIDEO_INFO_WIDTH (trans->in_info);
    gint in_h = GST_VIDEO_INFO_HEIGHT (trans->in_info);
    if (in_w <= 0 || in_h <= 0 || gst_buffer_get_vg_analysis_meta (dest))
      return FALSE;
    dst = vg_analysis_meta_get_or_add (dest);
    copy_entries (dst, src);
    scale_entries (dst, (gdouble) GST_VIDEO_INFO_WIDTH (trans->out_info) / in_w,
        (gdouble) GST_VIDEO_INFO_HEIGHT (trans->out_info) / in_h);
    return TRUE;
  }

  /* Other transforms (a crop, a flip) would leave the coordinates wrong. */
  return FALSE;
}

const GstMetaInfo *
vg_analysis_meta_get_info (void)
{
  static const GstMetaInfo *info = NULL;

  if (g_once_init_enter ((GstMetaInfo **) & info)) {
    const GstMetaInfo *i = gst_meta_register (VG_ANALYSIS_META_API_TYPE,
        "VgAnalysisMeta", sizeof (VgAnalysisMeta), vg_analysis_meta_init,
        vg_analysis_meta_free, vg_analysis_meta_transform);
    g_once_init_leave ((GstMetaInfo **) & info, (GstMetaInfo *) i);
  }
  return info;
}

VgAnalysisMeta *
gst_buffer_get_vg_analysis_meta (GstBuffer * buffer)
{
  g_return_val_if_fail (GST_IS_BUFFER (buffer), NULL);
  return (VgAnalysisMeta *) gst_buffer_get_meta (buffer,
      VG_ANALYSIS_META_API_TYPE);
}

VgAnalysisMeta *
vg_analysis_meta_get_or_add (GstBuffer * buffer)
{
  VgAnalysisMeta *meta = gst_buffer_get_vg_analysis_meta (buffer);
  if (meta)
    return meta;
  g_return_val_if_fail (gst_buffer_is_writable (buffer), NULL);
  return (VgAnalysisMeta *) gst_buffer_add_meta (buffer, VG_ANALYSIS_META_INFO,
      NULL);
}

/* ---- entries ----
 * Pending entries are lines and intersections (a joiner's): reading those,
 * or detections (matched from them), adding any entry, or copying the meta
 * makes them first; ellipses too when the pending covers them (a refit's),
 * else they are read as they are, as segments and lanes always are. */

#define VG_ELLIPSES_PENDING(meta) ((meta)->pending_ellipses)

#define VG_DEFINE_ENTRY(Type, name, plural, pending)                          \
  gint vg_analysis_meta_add_##name (VgAnalysisMeta * meta, const Type * entry) \
  {                                                                           \
    Type copy;                                                                \
    g_return_val_if_fail (meta != NULL && entry != NULL, VG_ID_NONE);         \
    resolve_pending (meta);  /* the pending entries' ids come first */        \
    copy = *entry;                                                            \
    copy.id = meta->next_id++;                                                \
    g_array_append_val (meta->plural, copy);                                  \
    return copy.id;                                                           \
  }                                                                           \
  guint vg_analysis_meta_n_##plural (const VgAnalysisMeta * meta)             \
  {                                                                           \
    g_return_val_if_fail (meta != NULL, 0);                                   \
    if (pending)                                                              \
      resolve_pending (meta);                                                 \
    return meta->plural->len;                                                 \
  }                                                                           \
  const Type *vg_analysis_meta_get_##name (const VgAnalysisMeta * meta,       \
      guint index)                                                            \
  {                                                                           \
    g_return_val_if_fail (meta != NULL, NULL);                                \
    if (pending)                                                              \
      resolve_pending (meta);                                                 \
    if (index >= meta->plural->len)                                           \
      return NULL;                                                            \
    return &g_array_index (meta->plural, Type, index);                        \
  }

VG_DEFINE_ENTRY (VgEllipse, ellipse, ellipses, VG_ELLIPSES_PENDING (meta))
VG_DEFINE_ENTRY (VgSegment, segment, segments, FALSE)
VG_DEFINE_ENTRY (VgLine, line, lines, TRUE)
VG_DEFINE_ENTRY (VgIntersection, intersection, intersections, TRUE)
VG_DEFINE_ENTRY (VgDetection, detection, detections, TRUE)
VG_DEFINE_ENTRY (VgLanes, lanes, lanes, FALSE)

const gchar *
vg_lane_color_to_string (VgLaneColor color)
{
  return color == VG_LANE_COLOR_YELLOW ? "yellow"
      : color == VG_LANE_COLOR_WHITE ? "white" : NULL;
}

const gchar *
vg_lane_type_to_string (VgLaneType type)
{
  return type == VG_LANE_TYPE_DASHED ? "dashed"
      : type == VG_LANE_TYPE_SOLID ? "solid" : NULL;
}

const gchar *
vg_steering_hint_to_string (VgSteeringHint hint)
{
  switch (hint) {
    case VG_STEERING_STRAIGHT:
      return "straight";
    case VG_STEERING_LEFT:
      return "left";
    case VG_STEERING_RIGHT:
      return "right";
  }
  return NULL;
}

const VgDetection *
vg_analysis_meta_get_detections (const VgAnalysisMeta * meta,
    guint * n_detections)
{
  g_return_val_if_fail (meta != NULL, NULL);
  resolve_pending (meta);
  if (n_detections)
    *n_detections = meta->detections->len;
  return meta->detections->len ? (const VgDetection *) meta->detections->data
      : NULL;
}

const VgEllipse *
vg_analysis_meta_find_ellipse (const VgAnalysisMeta * meta, gint id)
{
  g_return_val_if_fail (meta != NULL, NULL);
  if (meta->pending_ellipses)
    resolve_pending (meta);
  for (guint i = 0; id != VG_ID_NONE && i < meta->ellipses->len; i++)
    if (g_array_index (meta->ellipses, VgEllipse, i).id == id)
      return &g_array_index (meta->ellipses, VgEllipse, i);
  return NULL;
}

const VgLine *
vg_analysis_meta_find_line (const VgAnalysisMeta * meta, gint id)
{
  g_return_val_if_fail (meta != NULL, NULL);
  resolve_pending (meta);
  for (guint i = 0; id != VG_ID_NONE && i < meta->lines->len; i++)
    if (g_array_index (meta->lines, VgLine, i).id == id)
      return &g_array_index (meta->lines, VgLine, i);
  return NULL;
}

void
vg_analysis_meta_mark_stage (VgAnalysisMeta * meta, VgStage stage)
{
  g_return_if_fail (meta != NULL);
  meta->stages |= stage;
}

gboolean
vg_analysis_meta_has_stage (const VgAnalysisMeta * meta, VgStage stage)
{
  g_return_val_if_fail (meta != NULL, FALSE);
  return (meta->stages & stage) == (guint) stage;
}

void
vg_analysis_meta_set_pending (VgAnalysisMeta * meta, VgAnalysisResolveFunc resolve, gpointer data,
    GDestroyNotify destroy)
{
  if (meta == NULL || resolve == NULL) {
    if (destroy && data)  /* it was given away */
      destroy (data);
    g_return_if_fail (meta != NULL && resolve != NULL);
  }
  /* Its writer's (the buffer is writable): no reader meanwhile. An earlier
   * pending's entries first. */
  resolve_pending (meta);
  clear_pending (meta);
  meta->pending_resolve = resolve;
  meta->pending_data = data;
  meta->pending_destroy = destroy;
  g_atomic_int_set (&meta->pending_state, PENDING_WAITING);
}

void
vg_analysis_meta_set_pending_ellipses (VgAnalysisMeta * meta, VgAnalysisResolveFunc resolve, gpointer data,
    GDestroyNotify destroy)
{
  vg_analysis_meta_set_pending (meta, resolve, data, destroy);
  if (meta != NULL && resolve != NULL)
    meta->pending_ellipses = TRUE;
}

gboolean
vg_analysis_meta_is_pending (const VgAnalysisMeta * meta)
{
  g_return_val_if_fail (meta != NULL, FALSE);
  return g_atomic_int_get (&((VgAnalysisMeta *) meta)->pending_state) != PENDING_NONE;
}

gpointer
vg_analysis_meta_peek_pending (const VgAnalysisMeta * meta, VgAnalysisResolveFunc resolve)
{
  g_return_val_if_fail (meta != NULL, NULL);
  /* Set by the meta's writer before the buffer went on, kept until it is
   * freed: nothing changes them while it is read. */
  return meta->pending_resolve == resolve ? meta->pending_data : NULL;
}

/* ---- mask ---- */

static gboolean
set_image (VgImage * image, GstBuffer * buffer, gint width, gint height,
    gint stride)
{
  g_return_val_if_fail (GST_IS_BUFFER (buffer), FALSE);
  g_return_val_if_fail (width > 0 && height > 0 && stride >= width, FALSE);
  g_return_val_if_fail (gst_buffer_get_size (buffer) >= (gsize) stride * height,
      FALSE);
  if (image->buffer)
    return FALSE;
  image->buffer = gst_buffer_ref (buffer);
  image->width = width;
  image->height = height;
  image->stride = stride;
  image->scale_x = image->scale_y = 1.0;
  return TRUE;
}

static gboolean
get_image (const VgImage * image, GstBuffer ** buffer, gint * width,
    gint * height, gint * stride, gdouble * scale_x, gdouble * scale_y)
{
  if (!image->buffer)
    return FALSE;
  if (buffer)
    *buffer = image->buffer;
  if (width)
    *width = image->width;
  if (height)
    *height = image->height;
  if (stride)
    *stride = image->stride;
  if (scale_x)
    *scale_x = image->scale_x;
  if (scale_y)
    *scale_y = image->scale_y;
  return TRUE;
}

gboolean
vg_analysis_meta_set_mask (VgAnalysisMeta * meta, GstBuffer * mask,
    gint width, gint height, gint stride)
{
  g_return_val_if_fail (meta != NULL, FALSE);
  return set_image (&meta->mask, mask, width, height, stride);
}

gboolean
vg_analysis_meta_get_mask (const VgAnalysisMeta * meta, GstBuffer ** mask,
    gint * width, gint * height, gint * stride, gdouble * scale_x,
    gdouble * scale_y)
{
  g_return_val_if_fail (meta != NULL, FALSE);
  return get_image (&meta->mask, mask, width, height, stride, scale_x, scale_y);
}

void
vg_analysis_meta_set_search_region (VgAnalysisMeta * meta, gint x, gint y, gint width, gint height)
{
  g_return_if_fail (meta != NULL);
  if (width <= 0 || height <= 0) {
    meta->has_region = FALSE;
    return;
  }
  meta->has_region = TRUE;
  meta->region_x = x, meta->region_y = y;
  meta->region_width = width, meta->region_height = height;
}

gboolean
vg_analysis_meta_get_search_region (const VgAnalysisMeta * meta, gint * x, gint * y, gint * width,
    gint * height)
{
  g_return_val_if_fail (meta != NULL, FALSE);
  if (!meta->has_region)
    return FALSE;
  if (x) *x = meta->region_x;
  if (y) *y = meta->region_y;
  if (width) *width = meta->region_width;
  if (height) *height = meta->region_height;
  return TRUE;
}

void
vg_analysis_meta_set_predicted_ring (VgAnalysisMeta * meta, const VgEllipse * ring)
{
  g_return_if_fail (meta != NULL);
  meta->has_predicted_ring = ring != NULL;
  if (ring) {
    meta->predicted_ring = *ring;
    meta->predicted_ring.id = meta->predicted_ring.parent = VG_ID_NONE;
  }
}

gboolean
vg_analysis_meta_get_predicted_ring (const VgAnalysisMeta * meta, VgEllipse * ring)
{
  g_return_val_if_fail (meta != NULL, FALSE);
  if (!meta->has_predicted_ring)
    return FALSE;
  if (ring)
    *ring = meta->predicted_ring;
  return TRUE;
}
