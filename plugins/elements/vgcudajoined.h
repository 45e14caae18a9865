/* A frame's lines still on the GPU (issue 4: the lines stay on the device
 * from vgcudalinejoiner to vgcudapatternmatcher). vgcudalinejoiner queues
 * its join and waits for nothing: it leaves the lines and intersections
 * pending on the analysis meta (vg_analysis_meta_set_pending) with this,
 * and they are added, the CPU's entries with the CPU's ids, the first time
 * anything reads the meta (resolve_pending_join: the answer's copy back
 * collected, waited for only if it has not landed). vgcudapatternmatcher
 * reads them where they lie first (joined->frame->on_device()), its own
 * stream waiting for the joiner's on the device, and its one wait lands
 * both: the pair waits once a frame, not twice. Built only with CUDA. */
#pragma once

#include <gst/cuda/gstcudacontext.h>

#include "cuda_join.h"
#include "vgcommon.h"

#include <memory>
#include <vector>

namespace vgst {

struct PendingJoin {
  GstCudaContext *context = nullptr;  /* a ref: the frame's memory goes in it */
  std::shared_ptr<vg::cuda::CudaJoinedFrame> frame;
  vg::cuda::JoinPack pack;             /* what was joined (unpack_join reads it) */
  /* For the CPU's join of a frame whose device answer cannot be taken (more
   * intersections than the device keeps): its settings, and the frame's
   * gray (a device memory, copied down then) when it refines. What it
   * joins, the segments and ellipses, are the meta's: read there (nothing
   * is added to a meta with pending lines before they are made). */
  vg::JoinParams params;
  GstMemory *gray = nullptr;
  int width = 0, height = 0;
  /* Set by the resolve: the entries are the device's answer (a stage that
   * read it on the device read what the meta holds). */
  bool from_device = false;

  PendingJoin () = default;
  PendingJoin (const PendingJoin &) = delete;
  PendingJoin & operator= (const PendingJoin &) = delete;
  ~PendingJoin ();  /* with its context current */
};

/* The meta's pending function (gstvgcudalinejoiner.cpp). */
void resolve_pending_join (VgAnalysisMeta * meta, gpointer data);

/* The meta's pending join (resolved or not), or nullptr. */
inline PendingJoin *
pending_join_of (const VgAnalysisMeta * meta)
{
  return static_cast<PendingJoin *> (vg_analysis_meta_peek_pending (meta, resolve_pending_join));
}

}  // namespace vgst
