/* A tracked frame's ring still on the GPU (issue 4: no wait between the
 * ellipse and the segment stages on a tracked frame). vgcudaellipsefinder
 * queues the refit (its rays' walks and the fit through them,
 * cuda/kernels/refit_ops.h) and waits for nothing: it leaves the frame's
 * ellipses pending on the analysis meta (vg_analysis_meta_set_pending_ellipses)
 * with this, and they are added the first time anything reads the meta
 * (resolve_pending_refit: the fit collected, waited for only if it has not
 * landed; when the refit failed, the CPU's search of the tracker's region, as
 * vgellipsefinder's, on the mask and gray copied down). vgcudasegmentfinder
 * reads the fit where it lies first (refit->on_device()), plans the ring's
 * patch on the device and queues its work behind the refit's event, and its
 * one wait lands both. Built only with CUDA. */
#pragma once

#include <gst/cuda/gstcudacontext.h>

#include "cuda_rings.h"
#include "vision/ellipse_finder.h"
#include "vgcommon.h"

#include <atomic>
#include <memory>

namespace vgst {

/* What the element learns of its left rings where they are read (any
 * thread, maybe after the element is gone: shared with them). */
struct RefitStats {
  std::atomic<guint64> on_gpu{0};  /* rings that were the GPU's fits: refits-on-gpu */
  /* The last one read failed (the ring cut by the frame's edge, or lost):
   * the next frames refit and search as before (the search on the GPU),
   * until a refit holds again. */
  std::atomic<bool> failed{false};
};

struct PendingRefit {
  GstCudaContext *context = nullptr;  /* a ref: the frame's memory lives in it */
  std::shared_ptr<vg::cuda::CudaRefitFrame> frame;
  /* For the search when the refit fails: the finder's settings, the
   * tracker's region, the frame's size and gray (a device memory, copied
   * down then; nullptr when the search reads no gray). */
  vg::EllipseParams params;
  cv::Rect region;
  cv::Size size;
  GstMemory *gray = nullptr;
  /* Where the resolve tells how the refit went (RefitStats). */
  std::shared_ptr<RefitStats> stats;

  PendingRefit () = default;
  PendingRefit (const PendingRefit &) = delete;
  PendingRefit & operator= (const PendingRefit &) = delete;
  ~PendingRefit ();  /* with its context current */
};

/* The meta's pending function (gstvgcudaellipsefinder.cpp). Once resolved,
 * the gray is let go; the frame's memory lives with the meta (a stage that
 * saw the ring pending may still read it where it lies). */
void resolve_pending_refit (VgAnalysisMeta * meta, gpointer data);

/* The meta's pending refit (resolved or not), or nullptr. */
inline PendingRefit *
pending_refit_of (const VgAnalysisMeta * meta)
{
  return static_cast<PendingRefit *> (vg_analysis_meta_peek_pending (meta, resolve_pending_refit));
}

}  // namespace vgst
