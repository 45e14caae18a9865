/* vgellipsefinder's type, for its CUDA twin (gstvgcudaellipsefinder.cpp),
 * which derives from it: the same properties and meta, with the small-ring
 * search's first half (the offset and the pockets) made by a hook. */
#pragma once

#include "gstvganalyzer.h"
#include "vgcommon.h"

#include "vision/ellipse_finder.h"

#include <optional>
#include <string>

G_BEGIN_DECLS

#define GST_TYPE_VG_ELLIPSE_FINDER (gst_vg_ellipse_finder_get_type ())
G_DECLARE_FINAL_TYPE (GstVgEllipseFinder, gst_vg_ellipse_finder, GST, VG_ELLIPSE_FINDER,
    GstVgAnalyzer)

/* Makes finder.small_ring_pockets (gray) elsewhere. False with `error` set:
 * the frame fails with it. */
typedef gboolean (*GstVgPocketsFunc) (GstVgEllipseFinder * self, const vg::EllipseFinder & finder,
    const cv::Mat & gray, vg::SmallRingPockets & pockets, std::string & error);

/* Starts finder.small_ring_pockets (gray) elsewhere before the mask's rings
 * are made (GstVgRingsFunc), so that both run at once; the pockets hook then
 * collects it for the same `gray`. False with `error` set: the frame fails
 * with it. */
typedef gboolean (*GstVgPocketsLaunchFunc) (GstVgEllipseFinder * self, const vg::EllipseFinder & finder,
    const cv::Mat & gray, std::string & error);

/* Makes finder.mask_rings (mask (region)) elsewhere (`frame`: the frame's
 * size; `region`: the part searched, the whole frame or a tracker's search
 * region; the rings in the region's pixels): from the meta's mask where it
 * lies (on the device, when a CUDA stage left it there), or from `mask`
 * (loaded, or not yet: the hook loads it when it needs the host's copy and
 * it is empty). False with `error` set: the frame fails with it. */
typedef gboolean (*GstVgRingsFunc) (GstVgEllipseFinder * self, const vg::EllipseFinder & finder,
    VgAnalysisMeta * meta, cv::Size frame, const cv::Rect & region, vgst::MaskView & mask,
    std::vector<vg::Ellipse> & rings, std::string & error);

/* Makes finder.refit (mask, predicted) elsewhere (a tracked frame's ring
 * found again along rays from the prediction), from the meta's mask where
 * it lies. `done` false: it could not (the mask is not there), and the
 * host's copy is refitted instead. `deferred` true: the frame's ellipses
 * are left pending on the meta (vg_analysis_meta_set_pending_ellipses: the
 * refit, or the search when it fails, made when they are first read) and
 * this stage adds none. False with `error` set: the frame fails with it. */
typedef gboolean (*GstVgRefitFunc) (GstVgEllipseFinder * self, const vg::EllipseFinder & finder,
    VgAnalysisMeta * meta, cv::Size frame, const vg::Ellipse & predicted, std::optional<vg::Ellipse> & refitted,
    bool & done, bool & deferred, std::string & error);

struct _GstVgEllipseFinder {
  GstVgAnalyzer parent;

  vg::EllipseParams settings;  /* under the object lock */
  GstVgPocketsFunc pockets_func;  /* NULL: the CPU */
  GstVgPocketsLaunchFunc pockets_launch_func;  /* NULL: the pockets made when asked */
  GstVgRingsFunc rings_func;  /* NULL: the CPU */
  GstVgRefitFunc refit_func;  /* NULL: the CPU */
};

/* Set by a subclass's instance init; NULL: the CPU. */
void gst_vg_ellipse_finder_set_pockets_func (GstVgEllipseFinder * self, GstVgPocketsFunc func);
void gst_vg_ellipse_finder_set_rings_func (GstVgEllipseFinder * self, GstVgRingsFunc func);
void gst_vg_ellipse_finder_set_pockets_launch_func (GstVgEllipseFinder * self, GstVgPocketsLaunchFunc func);
void gst_vg_ellipse_finder_set_refit_func (GstVgEllipseFinder * self, GstVgRefitFunc func);

G_END_DECLS
