/* vgsegmentfinder's type, for its CUDA twin (gstvgcudasegmentfinder.cpp),
 * which derives from it: the same properties and meta, with the frame
 * search's per-pixel work (downscale, blur, Sobel, Canny, the region of
 * interest) made by a hook. */
#pragma once

#include "gstvganalyzer.h"

#include "vgdecision.h"
#include "vision/segment_finder.h"

#include <memory>
#include <string>
#include <vector>

G_BEGIN_DECLS

#define GST_TYPE_VG_SEGMENT_FINDER (gst_vg_segment_finder_get_type ())
G_DECLARE_FINAL_TYPE (GstVgSegmentFinder, gst_vg_segment_finder, GST, VG_SEGMENT_FINDER,
    GstVgAnalyzer)

/* Makes finder.frame_edges (gray) elsewhere. False with `error` set: the
 * frame fails with it. */
typedef gboolean (*GstVgFrameEdgesFunc) (GstVgSegmentFinder * self, const vg::SegmentFinder & finder,
    const cv::Mat & gray, vg::SegmentFinder::FrameEdges & edges, std::string & error);

/* Makes vg::ink_extent of the meta's mask elsewhere (the frame gate,
 * frame-min-extent), reading the mask where it lies; `frame`: the frame's
 * size. False with `error` set: the frame fails with it. */
typedef gboolean (*GstVgInkExtentFunc) (GstVgSegmentFinder * self, VgAnalysisMeta * meta, cv::Size frame,
    int & extent, std::string & error);

/* Makes finder.make_patch (gray, p) elsewhere for every patch of
 * `patches` (the rings' search's per-pixel work). False with `error` set:
 * the frame fails with it. */
typedef gboolean (*GstVgRingPatchesFunc) (GstVgSegmentFinder * self, const vg::SegmentFinder & finder,
    const cv::Mat & gray, std::vector<vg::SegmentFinder::RingPatch> & patches, std::string & error);

/* A tracked frame's two tries' patches at once (its ink outlines alone,
 * with `outline_finder`; then, if they match nothing, with the Hough too,
 * with `finder`), made elsewhere: `outline_patches` and `patches` are both
 * finders' ring_patches of the frame's rings. False with `error` set: the
 * frame fails with it. */
typedef gboolean (*GstVgRingPatchPairFunc) (GstVgSegmentFinder * self, const vg::SegmentFinder & outline_finder,
    const vg::SegmentFinder & finder, const cv::Mat & gray,
    std::vector<vg::SegmentFinder::RingPatch> & outline_patches,
    std::vector<vg::SegmentFinder::RingPatch> & patches, std::string & error);

/* Called first on a frame whose rings may fall back to the frame search
 * (scope=ellipses-then-frame), before the meta is read and the rings'
 * search: the frame search's and the gate's work queued elsewhere ahead of
 * need, should the hooks above be asked for them (they then take that
 * work's answer, waiting for nothing when the rings' search waited after
 * it), and a tracked ring's patches made where an ellipse stage on that
 * device left the ring (the pair hook then takes them when they are the
 * host's). False with `error` set: the frame fails with it. */
typedef gboolean (*GstVgSegmentLaunchFunc) (GstVgSegmentFinder * self, const vg::SegmentFinder & finder,
    const cv::Mat & gray, VgAnalysisMeta * meta, cv::Size frame, std::string & error);

/* Called last on a frame the launch hook was called on: what it queued and
 * nobody asked for is let go (nothing left reading the frame when it moves
 * on). */
typedef void (*GstVgSegmentDoneFunc) (GstVgSegmentFinder * self);

/* For a frame mapped on the device (its gray on the device too), when only
 * a window of its gray need come down for the CPU's parts: a tracked frame
 * (a predicted ring on the meta) with scope=ellipses-then-frame, whose
 * rings' search and decision read the frame only inside each ring's
 * vg::ring_read_box. `gray` (the frame's size) then holds the frame's
 * pixels inside `window` once the launch hook has returned (elsewhere
 * another frame's); the whole-gray hook copies the rest, when a ring's box
 * reaches past the window (the frame edges' hook makes it whole itself
 * before it searches the frame on the CPU). Asked only when the finder's
 * settings keep its reads in the boxes (reads_within_ring_read_boxes). FALSE with `error`
 * empty: no window (the analyzer's whole gray is read); with `error`: the
 * frame fails with it. An empty window: nothing copied down yet (a tracked
 * decision elsewhere, GstVgTrackedDecisionFunc). */
typedef gboolean (*GstVgGrayWindowFunc) (GstVgSegmentFinder * self, const vg::SegmentFinder & finder,
    VgAnalysisMeta * meta, cv::Size frame, cv::Mat & gray, cv::Rect & window, std::string & error);
/* The gray hook copies down what `wanted` holds beyond `window` (all of
 * `wanted` when the window is empty, else the rest of the frame) and says
 * in `window` what the image then holds. */
typedef gboolean (*GstVgWholeGrayFunc) (GstVgSegmentFinder * self, const cv::Rect & wanted, cv::Rect & window,
    std::string & error);

/* A tracked frame whose first try (its ring's ink outlines' sides, decided
 * with vgst::decide's settings) another device decides, queued there with
 * the ring's patch by the launch hook (on a frame mapped on that device the
 * gray window hook then copied nothing down: an empty window). Asked on
 * every tracked frame's first try, FALSE when nothing was queued. The roughness hook gives each of the
 * meta's ellipses' ring_interior_roughness as that device measured it (for
 * both tries' ring_patches); the decision hook, given the first try's
 * segments (or with `hough` the second's, the Hough's too), gives that
 * device's decision on them (vgst::decide's, with no gray read) when they
 * are the segments it decided on. FALSE with `error`
 * empty: no such roughness or decision (the gray about the meta's rings,
 * their vg::ring_read_box, comes down and the CPU decides); with `error`:
 * the frame fails with it. */
typedef gboolean (*GstVgTrackedRoughnessFunc) (GstVgSegmentFinder * self, const vgst::Analysis & upstream,
    std::vector<float> & roughness, std::string & error);
typedef gboolean (*GstVgTrackedDecisionFunc) (GstVgSegmentFinder * self, const vgst::Analysis & upstream,
    const cv::Mat & gray, const std::vector<vg::Segment> & segments, bool hough,
    std::shared_ptr<const vgst::StageDecision> & decision, std::string & error);

/* The region of interest: a polygon (roi), else a trapezoid towards a
 * vanishing point when vanishing-point-x is set, else the whole frame. */
struct RegionSettings {
  std::string text;          /* the roi property as given */
  vg::RegionPolygon polygon; /* parsed from it */
  float vp_x = -1.f, vp_y = 0.6f, bottom_width = 1.f, top = 0.9f;

  vg::RegionPolygon region () const {
    if (!polygon.empty ()) return polygon;
    if (vp_x >= 0.f) return vg::road_trapezoid ({vp_x, vp_y}, bottom_width, top);
    return {};
  }
};

struct _GstVgSegmentFinder {
  GstVgAnalyzer parent;

  vg::SegmentParams settings;  /* under the object lock */
  RegionSettings *region;      /* under the object lock; C++ state, so on the heap */
  GstVgFrameEdgesFunc frame_edges_func;  /* NULL: the CPU */
  GstVgInkExtentFunc ink_extent_func;    /* NULL: the CPU */
  GstVgRingPatchesFunc ring_patches_func;  /* NULL: the CPU */
  GstVgRingPatchPairFunc ring_patch_pair_func;  /* NULL: each try's patches apart */
  GstVgSegmentLaunchFunc launch_func;  /* NULL: none */
  GstVgSegmentDoneFunc done_func;      /* NULL: none */
  GstVgGrayWindowFunc gray_window_func;  /* NULL: the whole gray */
  GstVgWholeGrayFunc whole_gray_func;
  GstVgTrackedRoughnessFunc tracked_roughness_func;  /* NULL: no tracked decision elsewhere */
  GstVgTrackedDecisionFunc tracked_decision_func;
  bool share_decision;                 /* under the object lock: vgdecision.h */
};

/* Set by a subclass's instance init; NULL: the CPU (SegmentFinder::in_frame). */
void gst_vg_segment_finder_set_frame_edges_func (GstVgSegmentFinder * self, GstVgFrameEdgesFunc func);
void gst_vg_segment_finder_set_ink_extent_func (GstVgSegmentFinder * self, GstVgInkExtentFunc func);
void gst_vg_segment_finder_set_ring_patches_func (GstVgSegmentFinder * self, GstVgRingPatchesFunc func);
void gst_vg_segment_finder_set_ring_patch_pair_func (GstVgSegmentFinder * self, GstVgRingPatchPairFunc func);
void gst_vg_segment_finder_set_gray_window_func (GstVgSegmentFinder * self, GstVgGrayWindowFunc func,
    GstVgWholeGrayFunc whole);
void gst_vg_segment_finder_set_tracked_decision_func (GstVgSegmentFinder * self, GstVgTrackedRoughnessFunc roughness,
    GstVgTrackedDecisionFunc decision);
void gst_vg_segment_finder_set_launch_func (GstVgSegmentFinder * self, GstVgSegmentLaunchFunc func,
    GstVgSegmentDoneFunc done);

G_END_DECLS
