// vgcudalanefinder: vglanefinder with its per-pixel work on the GPU (a
// drop-in: it derives from vglanefinder, so it has the same properties,
// defaults and meta). The frame is uploaded once; the bird's-eye remap and
// the paint masks of the view and of the near field run on the element's own
// CUDA stream (cuda/cuda_lanes.h) in the GstCudaContext shared through the
// "gst.cuda.context" GstContext (pushed and popped around the work, never
// cudaSetDevice); the two small masks come back, and the line search (sliding
// windows, fits, Hough on the near field) runs on the CPU as in vglanefinder:
// the same lanes, bit for bit (tests/cuda/test_lanes_device.cpp).
//
// Registered whenever the plugin was built with CUDA. Without a driver or a
// device, starting it fails with a message that says so and points to
// vglanefinder.
#include "elements.h"
#include "gstvglanefinder.h"
#include "vgcommon.h"
#include "vgcudacommon.h"
#include "vglanecommon.h"

#include "lane_plan.h"

#include <gst/cuda/gstcudautils.h>

#include <memory>

GST_DEBUG_CATEGORY_STATIC (gst_vg_cuda_lane_finder_debug);
#define GST_CAT_DEFAULT gst_vg_cuda_lane_finder_debug

#define GST_TYPE_VG_CUDA_LANE_FINDER (gst_vg_cuda_lane_finder_get_type ())
G_DECLARE_FINAL_TYPE (GstVgCudaLaneFinder, gst_vg_cuda_lane_finder, GST, VG_CUDA_LANE_FINDER,
    GstVgLaneFinder)

enum {
  PROP_0,
  PROP_DEVICE_ID = 1000,  /* after vglanefinder's */
};

struct CudaLaneState : vgst::CudaElementState {
  vg::cuda::CudaLaneMasks masks;
  guint generation = G_MAXUINT;  /* the finder the plan on the device is for */
  cv::Mat bgr;                   /* I420/NV12 frames, converted on the CPU */

  void share_stream () override { masks.use_stream (stream); }
};

struct _GstVgCudaLaneFinder {
  GstVgLaneFinder parent;

  gint device_id;
  GstCudaContext *context;
  guint64 gpu_waits;  /* since start: the gpu-waits property */
  guint64 gpu_allocations;  /* since start: the gpu-allocations property */
  CudaLaneState *cuda;  /* from start to stop */
};

G_DEFINE_TYPE (GstVgCudaLaneFinder, gst_vg_cuda_lane_finder, GST_TYPE_VG_LANE_FINDER);
GST_ELEMENT_REGISTER_DEFINE_WITH_CODE (vgcudalanefinder, "vgcudalanefinder", GST_RANK_NONE,
    GST_TYPE_VG_CUDA_LANE_FINDER,
    GST_DEBUG_CATEGORY_INIT (gst_vg_cuda_lane_finder_debug, "vgcudalanefinder", 0,
        "vguide lane finder on the GPU"));

VG_CUDA_TWIN_PLUMBING (gst_vg_cuda_lane_finder, GST_VG_CUDA_LANE_FINDER, CudaLaneState, "vglanefinder");

/* vglanefinder's hook: this frame's masks on the GPU. */
static gboolean
cuda_lane_masks (GstVgLaneFinder * finder_element, GstVideoFrame * frame, const vg::LaneFinder & finder,
    guint generation, cv::Mat & view, cv::Mat & near, std::string & error)
{
  auto *self = GST_VG_CUDA_LANE_FINDER (finder_element);
  CudaLaneState & cuda = *self->cuda;
  vg::cuda::HostFrame host;
  if (!vgst::cuda_host_frame (frame, false, host)) {
    /* I420/NV12: the colours are needed, so the frame goes up as BGR. */
    const cv::Mat bgr = vgst::frame_bgr (frame, cuda.bgr);
    host = {vg::cuda::FrameLayout::BGR, bgr.cols, bgr.rows, bgr.data, int (bgr.step)};
  }
  const vg::LaneMaskPlan & plan = finder.mask_plan ();
  view.create (plan.birds_eye_size, CV_8U);
  if (plan.near_box.empty ())
    near.release ();
  else
    near.create (plan.near_size, CV_8U);
  if (!gst_cuda_context_push (self->context)) {
    error = "could not make the CUDA context current";
    return FALSE;
  }
  bool ok = true;
  if (generation != cuda.generation) {
    ok = cuda.masks.set_plan (vg::cuda::lane_plan (plan, {host.width, host.height}), error);
    if (ok)
      cuda.generation = generation;
  }
  if (ok)
    ok = cuda.masks.run (host, view.data, near.empty () ? nullptr : near.data, error);
  gst_cuda_context_pop (nullptr);
  return ok;
}

static void
gst_vg_cuda_lane_finder_class_init (GstVgCudaLaneFinderClass * klass)
{
  auto *gobject_class = G_OBJECT_CLASS (klass);
  auto *element_class = GST_ELEMENT_CLASS (klass);

  gst_vg_cuda_lane_finder_install_plumbing (gobject_class);
  gst_element_class_set_static_metadata (element_class, "vguide lane finder (CUDA)",
      "Filter/Analyzer/Video",
      "vglanefinder with the bird's-eye warp and the paint masks on the GPU: the same "
      "properties, the same lanes on the analysis meta", "vguide");
}

static void
gst_vg_cuda_lane_finder_init (GstVgCudaLaneFinder * self)
{
  self->device_id = -1;
  self->context = nullptr;
  self->cuda = nullptr;
  gst_vg_lane_finder_set_masks_func (GST_VG_LANE_FINDER (self), cuda_lane_masks);
}
