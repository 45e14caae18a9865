/* vglanefinder's type, for its CUDA twin (gstvgcudalanefinder.cpp), which
 * derives from it: the same properties, meta and CPU line search, with the
 * per-pixel masks made by a hook. */
#pragma once

#include "gstvganalyzer.h"

#include "vision/lane_finder.h"

#include <opencv2/core.hpp>

#include <memory>
#include <string>

G_BEGIN_DECLS

#define GST_TYPE_VG_LANE_FINDER (gst_vg_lane_finder_get_type ())
G_DECLARE_FINAL_TYPE (GstVgLaneFinder, gst_vg_lane_finder, GST, VG_LANE_FINDER, GstVgAnalyzer)

/* Makes one frame's two masks as finder.make_masks would (view and near,
 * sized by finder.mask_plan()); `generation` changes whenever the finder was
 * rebuilt (a new warp). False with `error` set: the frame fails with it. */
typedef gboolean (*GstVgLaneMasksFunc) (GstVgLaneFinder * self, GstVideoFrame * frame,
    const vg::LaneFinder & finder, guint generation, cv::Mat & view, cv::Mat & near,
    std::string & error);

static const vg::LaneFinderOptions kDefaults{};
#define DEFAULT_QUAD "0.14,1.0 0.429,0.65 0.571,0.65 0.86,1.0"
#define DEFAULT_WARP_LENGTH vg::kDefaultWarpLengthM
#define DEFAULT_LANE_WIDTH vg::kLaneWidthM
#define DEFAULT_CAMERA_HEIGHT 0.0
#define DEFAULT_CAMERA_PITCH 2.0
#define DEFAULT_FOCAL_LENGTH 900.0
#define DEFAULT_CAMERA_NEAR 5.0
#define DEFAULT_VANISHING_POINT ""

struct LaneFinderSettings {
  std::string quad = DEFAULT_QUAD;
  std::string vanishing_point = DEFAULT_VANISHING_POINT;  /* "x,y" fractions, or empty */
  double warp_length = DEFAULT_WARP_LENGTH;
  double camera_height = DEFAULT_CAMERA_HEIGHT;  // > 0: the warp comes from the camera
  double camera_pitch = DEFAULT_CAMERA_PITCH;
  double focal_length = DEFAULT_FOCAL_LENGTH;
  double camera_near = DEFAULT_CAMERA_NEAR;
  vg::LaneFinderOptions options = kDefaults;
};

/* Built in set_info (the warp depends on the frame size), freed in stop. */
struct LaneFinderState {
  std::unique_ptr<vg::LaneFinder> finder;
  guint generation = 0;  /* bumped each time the finder is built */
  cv::Mat bgr, view_mask, near_mask;
  guint settings_version = 0;
};

struct _GstVgLaneFinder {
  GstVgAnalyzer parent;

  LaneFinderSettings settings;  /* under the object lock */
  guint settings_version;       /* bumped on each change: the finder is rebuilt */
  LaneFinderState *state;
  GstVgLaneMasksFunc masks_func;  /* NULL: the CPU */
};

/* Set by a subclass's instance init; NULL: the CPU (LaneFinder::find). */
void gst_vg_lane_finder_set_masks_func (GstVgLaneFinder * self, GstVgLaneMasksFunc func);

G_END_DECLS
