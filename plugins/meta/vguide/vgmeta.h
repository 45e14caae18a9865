/* vguide analysis metadata: what the landing stages found in one frame.
 *
 * One VgAnalysisMeta per buffer, shaped like GStreamer 1.24's
 * GstAnalyticsRelationMeta: a container of typed entries, each with an id
 * (unique within the meta) and the id of its parent:
 *
 *   ellipse       (parent: VG_ID_NONE)
 *   segment       (parent: the ellipse it was found in, or VG_ID_NONE = frame)
 *   line          (parent: its region's ellipse, or VG_ID_NONE = frame)
 *   intersection  (parent: its first line; line_b: its second line)
 *   detection     (parent: the ring's ellipse, or VG_ID_NONE at close range)
 *
 * plus the binary mask of the binarize stage. Entries are only ever added:
 * a stage never rewrites what upstream found. Coordinates are pixels of the
 * frame the meta travels with (OpenCV's convention: the centre of pixel (0,0)
 * is at (0,0)).
 *
 * The meta is copied with the buffer (queue, tee, gst_buffer_copy: the mask is
 * shared, not copied), kept by videoconvert, and rescaled by videoscale: all
 * coordinates follow the new size; the mask keeps its own pixels and the
 * scale from mask to frame is recorded (vg_analysis_meta_get_mask).
 *
 * Link with pkg-config vguide-meta-1.0; the plugin is not needed.
 */
#ifndef VGUIDE_VGMETA_H
#define VGUIDE_VGMETA_H

#include <gst/gst.h>

G_BEGIN_DECLS

#define VG_ID_NONE (-1)

typedef enum {
  VG_PATTERN_CROSS = 0,
  VG_PATTERN_TRIANGLES = 1,
} VgPattern;

/* "cross" / "triangles"; NULL for an unknown value. */
const gchar *vg_pattern_to_string (VgPattern pattern);
/* TRUE and *pattern set when @name is a pattern name. */
gboolean vg_pattern_from_string (const gchar * name, VgPattern * pattern);

/* A ring: its outer edge's ellipse (full axis lengths and rotation of the
 * width axis, as cv::RotatedRect), and the inner edge's mean radius when the
 * hole was seen (0 otherwise). */
typedef struct {
  gint id, parent;
  gfloat cx, cy;
  gfloat width, height;
  gfloat angle_deg;
  gfloat inner_radius;
} VgEllipse;

/* A straight edge segment from (x0,y0) to (x1,y1). */
typedef struct {
  gint id, parent;
  gfloat x0, y0, x1, y1;
} VgSegment;

/* A line joined from n_segments collinear segments, spanning (x0,y0)-(x1,y1). */
typedef struct {
  gint id, parent;
  gfloat x0, y0, x1, y1;
  gint n_segments;
} VgLine;

/* Where two lines of one region cross; angle_deg in (0, 90]. */
typedef struct {
  gint id, parent;   /* parent: the first line */
  gint line_b;       /* the second line */
  gint region;       /* the ellipse of the lines' region, or VG_ID_NONE */
  gfloat x, y;
  gfloat angle_deg;
} VgIntersection;

/* A landing pattern. heading_deg (triangles only) is clockwise from image
 * up, in [0, 360); radius_px is the outer ring's mean radius, absent when
 * the pattern was found without its ring. */
typedef struct {
  gint id, parent;
  VgPattern pattern;
  gfloat x, y;
  gboolean has_heading;
  gfloat heading_deg;
  gboolean has_radius;
  gfloat radius_px;
  gfloat score;      /* [0, 1] */
} VgDetection;

/* The stages, so a stage can tell "upstream found nothing" from "there is
 * no such stage upstream". */
typedef enum {
  VG_STAGE_BINARIZE = 1 << 0,
  VG_STAGE_ELLIPSES = 1 << 1,
  VG_STAGE_SEGMENTS = 1 << 2,
  VG_STAGE_LINES = 1 << 3,
  VG_STAGE_PATTERNS = 1 << 4,
  VG_STAGE_LANES = 1 << 5,
} VgStage;

typedef struct _VgAnalysisMeta VgAnalysisMeta;

GType vg_analysis_meta_api_get_type (void);
#define VG_ANALYSIS_META_API_TYPE (vg_analysis_meta_api_get_type ())
const GstMetaInfo *vg_analysis_meta_get_info (void);
#define VG_ANALYSIS_META_INFO (vg_analysis_meta_get_info ())

/* The buffer's analysis, or NULL. */
VgAnalysisMeta *gst_buffer_get_vg_analysis_meta (GstBuffer * buffer);
/* The buffer's analysis, added empty when absent (@buffer must be writable
 * then). */
VgAnalysisMeta *vg_analysis_meta_get_or_add (GstBuffer * buffer);

/* Adders copy the entry, give it a new id (the entry's own id is ignored)
 * and return that id. */
gint vg_analysis_meta_add_ellipse (VgAnalysisMeta * meta, const VgEllipse * e);
gint vg_analysis_meta_add_segment (VgAnalysisMeta * meta, const VgSegment * s);
gint vg_analysis_meta_add_line (VgAnalysisMeta * meta, const VgLine * l);
gint vg_analysis_meta_add_intersection (VgAnalysisMeta * meta,
    const VgIntersection * i);
gint vg_analysis_meta_add_detection (VgAnalysisMeta * meta,
    const VgDetection * d);

/* Entries in the order they were added; NULL when index is out of range. */
guint vg_analysis_meta_n_ellipses (const VgAnalysisMeta * meta);
const VgEllipse *vg_analysis_meta_get_ellipse (const VgAnalysisMeta * meta,
    guint index);
guint vg_analysis_meta_n_segments (const VgAnalysisMeta * meta);
const VgSegment *vg_analysis_meta_get_segment (const VgAnalysisMeta * meta,
    guint index);
guint vg_analysis_meta_n_lines (const VgAnalysisMeta * meta);
const VgLine *vg_analysis_meta_get_line (const VgAnalysisMeta * meta,
    guint index);
guint vg_analysis_meta_n_intersections (const VgAnalysisMeta * meta);
const VgIntersection *vg_analysis_meta_get_intersection (const VgAnalysisMeta *
    meta, guint index);
guint vg_analysis_meta_n_detections (const VgAnalysisMeta * meta);
const VgDetection *vg_analysis_meta_get_detection (const VgAnalysisMeta * meta,
    guint index);

/* All detections at once: *n_detections entries (NULL when there are none). */
const VgDetection *vg_analysis_meta_get_detections (const VgAnalysisMeta * meta,
    guint * n_detections);

/* The entry with this id, or NULL (also when the id is another kind's). */
const VgEllipse *vg_analysis_meta_find_ellipse (const VgAnalysisMeta * meta,
    gint id);
const VgLine *vg_analysis_meta_find_line (const VgAnalysisMeta * meta, gint id);

/* Lines and intersections still being made: a stage whose results are
 * still on their way (from a GPU) leaves them pending, and @resolve adds
 * them (with the adders above) the first time anything reads the meta's
 * lines, intersections or detections, adds an entry of any kind, or copies
 * the meta; so every reader sees the same entries, with the same ids, as if
 * the stage had added them at once (ellipses, segments and lanes are read
 * as they are). @resolve runs once, on the thread that asks first (a reader
 * of the same meta on another thread waits for it; other metas do not).
 * @data lives until the meta is freed (@destroy, or NULL), or a second
 * pending replaces it (the first resolved before): a stage after may read
 * the results where they are (vg_analysis_meta_peek_pending). Set by the
 * meta's writer (its buffer writable). */
typedef void (*VgAnalysisResolveFunc) (VgAnalysisMeta * meta, gpointer data);
void vg_analysis_meta_set_pending (VgAnalysisMeta * meta,
    VgAnalysisResolveFunc resolve, gpointer data, GDestroyNotify destroy);
/* The same for a stage whose ellipses are still on their way too (a
 * tracked frame's refit on a GPU): reading the meta's ellipses resolves
 * them as well. */
void vg_analysis_meta_set_pending_ellipses (VgAnalysisMeta * meta,
    VgAnalysisResolveFunc resolve, gpointer data, GDestroyNotify destroy);
/* Whether entries are pending (not resolved yet). Resolves nothing. */
gboolean vg_analysis_meta_is_pending (const VgAnalysisMeta * meta);
/* The data set with @resolve, resolved or not, while the meta lives; NULL
 * when none was set with that function (a copy of the meta has none).
 * Resolves nothing. */
gpointer vg_analysis_meta_peek_pending (const VgAnalysisMeta * meta,
    VgAnalysisResolveFunc resolve);

/* A stage marks the meta once it has run on the frame, found or not. */
void vg_analysis_meta_mark_stage (VgAnalysisMeta * meta, VgStage stage);
gboolean vg_analysis_meta_has_stage (const VgAnalysisMeta * meta,
    VgStage stage);

/* The binary mask: GRAY8, 255 = ink, @stride bytes a row, in @mask (a
 * reference is taken; the pixels are never copied). The mask is set once:
 * FALSE (and nothing changed) when the meta already has one. */
gboolean vg_analysis_meta_set_mask (VgAnalysisMeta * meta, GstBuffer * mask,
    gint width, gint height, gint stride);
/* FALSE when there is no mask. @mask is borrowed (transfer none). A mask
 * pixel (u, v) covers the frame point (u * scale_x, v * scale_y): 1 unless the
 * frame was rescaled after the mask was made. Any out argument may be NULL. */
gboolean vg_analysis_meta_get_mask (const VgAnalysisMeta * meta,
    GstBuffer ** mask, gint * width, gint * height, gint * stride,
    gdouble * scale_x, gdouble * scale_y);

/* The search region: the part of the frame the stages searched, set when a
 * tracker downstream (vgposeestimator) asked the detector to look only near
 * its prediction (the upstream event "vguide/search-region"); absent: the
 * whole frame. Frame pixels; rescaled with the frame. A width or height of 0
 * clears it. */
void vg_analysis_meta_set_search_region (VgAnalysisMeta * meta, gint x, gint y,
    gint width, gint height);
gboolean vg_analysis_meta_get_search_region (const VgAnalysisMeta * meta,
    gint * x, gint * y, gint * width, gint * height);

/* Where the tracker expects the ring this frame (last frame's ring at the
 * predicted centre), with the search region: the ring finder refits it there
 * instead of tracing every contour. NULL clears it. */
void vg_analysis_meta_set_predicted_ring (VgAnalysisMeta * meta, const VgEllipse * ring);
gboolean vg_analysis_meta_get_predicted_ring (const VgAnalysisMeta * meta, VgEllipse * ring);

/* The upstream event's structure name and fields: gint x, y, width, height
 * (width 0 = search the whole frame again), gint frame-width, frame-height
 * (the size of the frames they are in: a stage that sees other sizes scales
 * the region), and optionally the predicted
 * ring, gfloat ring-cx, ring-cy, ring-width, ring-height, ring-angle,
 * ring-inner (as VgEllipse), and gfloat ring-scale-rate (how fast it grows,
 * d ln(radius) / dt in 1/s: a stage that moves the ring on to a later frame
 * grows it, and the region, by as much; 0 when absent). */
#define VG_SEARCH_REGION_EVENT "vguide/search-region"

/* ---- lanes (vglanefinder) ----
 *
 * One VgLanes entry per frame in which an ego lane was found (none when no
 * line was seen: never an invented lane). */

typedef enum {
  VG_LANE_COLOR_WHITE = 0,
  VG_LANE_COLOR_YELLOW = 1,
} VgLaneColor;

typedef enum {
  VG_LANE_TYPE_SOLID = 0,
  VG_LANE_TYPE_DASHED = 1,
} VgLaneType;

typedef enum {
  VG_STEERING_STRAIGHT = 0,
  VG_STEERING_LEFT = 1,
  VG_STEERING_RIGHT = 2,
} VgSteeringHint;

/* "white"/"yellow", "solid"/"dashed", "straight"/"left"/"right". */
const gchar *vg_lane_color_to_string (VgLaneColor color);
const gchar *vg_lane_type_to_string (VgLaneType type);
const gchar *vg_steering_hint_to_string (VgSteeringHint hint);

#define VG_LANE_MAX_POINTS 20

/* One lane line. fit_m: the bird's-eye polynomial x = a*y^2 + b*y + c in
 * metres (x right of the vehicle, y forward from the bottom of the frame);
 * fit_px: x = a*y^2 + b*y + c in frame pixels; points: the line in frame
 * pixels, bottom to top. */
typedef struct {
  gboolean present;
  VgLaneColor color;
  VgLaneType type;
  gdouble fit_m[3];
  gdouble fit_px[3];
  guint n_points;
  gfloat points[VG_LANE_MAX_POINTS][2];
} VgLaneLine;

/* The ego lane. radius_m: curvature radius in metres (has_radius FALSE when
 * straight within the fit's noise); offset_m: positive when the vehicle is
 * right of the lane centre; held: carried over from earlier frames. */
typedef struct {
  gint id, parent;
  VgLaneLine left, right;
  gboolean has_radius;
  gdouble radius_m;
  gboolean has_offset;
  gdouble offset_m;
  VgSteeringHint hint;
  gboolean held;
  gfloat score;      /* [0, 1] */
} VgLanes;

gint vg_analysis_meta_add_lanes (VgAnalysisMeta * meta, const VgLanes * lanes);
guint vg_analysis_meta_n_lanes (const VgAnalysisMeta * meta);
const VgLanes *vg_analysis_meta_get_lanes (const VgAnalysisMeta * meta,
    guint index);

G_END_DECLS

#endif /* VGUIDE_VGMETA_H */
