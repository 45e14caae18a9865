// vgcudalinejoiner: vglinejoiner on the GPU (a drop-in: it derives from
// vglinejoiner, so it has the same properties, defaults and meta). The whole
// join runs on the element's own CUDA stream (cuda/cuda_join.h), in the
// GstCudaContext shared through "gst.cuda.context": the segments and regions
// go up in one copy, the segments are ordered and grouped into lines (a
// region a thread), merged, refined on the frame's edges (a profile a
// thread; the gray frame read where a CUDA stage before left it, else
// uploaded), merged and refined again, and intersected (a pair a thread).
// The same lines and intersections as vglinejoiner, to the bit on the grid
// (tests/cuda/test_join_grid.cpp). A frame the device cannot hold (more
// segments or intersections than it keeps) is joined on the CPU, and the
// log says so.
//
// It waits for nothing (issue 4: the lines stay on the GPU): the answer
// stays on the device in memory of the frame's own, its copy back is queued
// behind it, and the lines and intersections are left pending on the meta
// (vgcudajoined.h), added, the CPU's entries with the CPU's ids, when
// anything first reads them. vgcudapatternmatcher after it reads them on
// the device, and its one wait lands them. Without the frame's gray on the
// device (no CUDA stage before it) it waits for its answer once a frame.
//
// Registered whenever the plugin was built with CUDA. Without a driver or a
// device, starting it fails with a message that says so and points to
// vglinejoiner.
#include "elements.h"
#include "gstvglinejoiner.h"
#include "vgcommon.h"
#include "vgcudacommon.h"
#include "vgcudajoined.h"

#include "cuda_join.h"
#include "line_plan.h"

#include <gst/cuda/gstcudautils.h>

#include <vector>

GST_DEBUG_CATEGORY_STATIC (gst_vg_cuda_line_joiner_debug);
#define GST_CAT_DEFAULT gst_vg_cuda_line_joiner_debug

#define GST_TYPE_VG_CUDA_LINE_JOINER (gst_vg_cuda_line_joiner_get_type ())
G_DECLARE_FINAL_TYPE (GstVgCudaLineJoiner, gst_vg_cuda_line_joiner, GST, VG_CUDA_LINE_JOINER, GstVgLineJoiner)

enum {
  PROP_0,
  PROP_DEVICE_ID = 1000,  /* after vglinejoiner's */
};

struct CudaJoinState : vgst::CudaElementState {
  vg::cuda::CudaLineJoiner joiner;
  vg::cuda::JoinPack pack;  /* kept: its vectors are reused */

  void share_stream () override { joiner.use_stream (stream); }
};

struct _GstVgCudaLineJoiner {
  GstVgLineJoiner parent;

  gint device_id;
  GstCudaContext *context;
  guint64 gpu_waits;  /* since start: the gpu-waits property */
  guint64 gpu_allocations;  /* since start: the gpu-allocations property */
  CudaJoinState *cuda;  /* from start to stop */
};

G_DEFINE_TYPE (GstVgCudaLineJoiner, gst_vg_cuda_line_joiner, GST_TYPE_VG_LINE_JOINER);
GST_ELEMENT_REGISTER_DEFINE_WITH_CODE (vgcudalinejoiner, "vgcudalinejoiner", GST_RANK_NONE,
    GST_TYPE_VG_CUDA_LINE_JOINER,
    GST_DEBUG_CATEGORY_INIT (gst_vg_cuda_line_joiner_debug, "vgcudalinejoiner", 0,
        "vguide line joining stage on the GPU"));

VG_CUDA_TWIN_PLUMBING (gst_vg_cuda_line_joiner, GST_VG_CUDA_LINE_JOINER, CudaJoinState, "vglinejoiner");
VG_CUDA_TWIN_FRAME_ON_DEVICE (gst_vg_cuda_line_joiner, GST_VG_CUDA_LINE_JOINER);

namespace vgst {

PendingJoin::~PendingJoin ()
{
  /* The frame's memory goes back to the joiner's pool, or is freed (the
   * joiner gone) in its context. */
  if (frame && context && gst_cuda_context_push (context)) {
    frame.reset ();
    gst_cuda_context_pop (nullptr);
  } else if (frame) {
    GST_WARNING ("could not make the CUDA context current: a frame's joined lines are left on the device");
    new std::shared_ptr<vg::cuda::CudaJoinedFrame> (std::move (frame));  /* left, not freed elsewhere */
  }
  if (gray)
    gst_memory_unref (gray);
  gst_clear_object (&context);
}

/* The CPU's join of the pending frame, for an answer the device could not
 * give whole; false when its gray cannot be had. */
static bool
join_on_cpu (const PendingJoin & p, const Analysis & upstream, vg::JoinResult & out)
{
  if (!p.params.refine || !p.gray) {
    out = vg::LineJoiner (p.params).run (upstream.segments, upstream.ellipses, cv::Mat ());
    return true;
  }
  GstMapInfo info;
  if (!gst_memory_map (p.gray, &info, GST_MAP_READ))
    return false;
  const cv::Mat gray (p.height, p.width, CV_8U, info.data);
  out = vg::LineJoiner (p.params).run (upstream.segments, upstream.ellipses, gray);
  gst_memory_unmap (p.gray, &info);
  return true;
}

void
resolve_pending_join (VgAnalysisMeta * meta, gpointer data)
{
  auto *p = static_cast<PendingJoin *> (data);
  /* The meta as the joiner read it: its lines are these, not made yet. */
  const Analysis upstream = read_analysis (meta);
  vg::JoinResult joined;
  std::string error, why;
  vg::cuda::JoinBack back;
  bool collected = false;
  if (gst_cuda_context_push (p->context)) {
    collected = p->frame->collect (back, error);
    gst_cuda_context_pop (nullptr);
  } else {
    error = "could not make the CUDA context current";
  }
  if (collected && vg::cuda::unpack_join (p->pack, back, joined, &why)) {
    p->from_device = true;
  } else {
    if (!collected)
      GST_ERROR ("vgcudalinejoiner: the GPU's lines could not be had (%s): this frame joined on the CPU",
          error.c_str ());
    else
      GST_INFO ("vgcudalinejoiner: this frame joined on the CPU: %s", why.c_str ());
    if (!join_on_cpu (*p, upstream, joined)) {
      GST_ERROR ("vgcudalinejoiner: the frame's gray could not be copied down: this frame has no lines");
      return;
    }
  }
  add_joined (meta, upstream, joined);
}

}  // namespace vgst

static void
destroy_pending_join (gpointer data)
{
  delete static_cast<vgst::PendingJoin *> (data);
}

/* The frame's join queued, its lines left pending on the meta: nothing waits.
 * Only for a meta with no lines yet, and a frame whose CPU join (should the
 * device's answer not be taken) can be had later: its gray on the device,
 * or no refinement. False: join now. */
static bool
join_pending (GstVgCudaLineJoiner * self, const vg::JoinParams & params, const cv::Mat & gray, bool refine,
    const uint8_t * device_gray, VgAnalysisMeta * meta, std::string & error,
    bool & failed)
{
  CudaJoinState & cuda = *self->cuda;
  /* The meta's lines are then the join's alone (a stage after may read the
   * device's answer as all of them). */
  if (vg_analysis_meta_n_lines (meta) != 0 || vg_analysis_meta_n_intersections (meta) != 0)
    return false;
  GstMemory *gray_memory = nullptr;
  if (refine) {
    GstBuffer *buffer = gst_vg_analyzer_current_buffer (GST_VG_ANALYZER (self));
    gray_memory = device_gray && buffer ? vgst::device_gray_memory (buffer, gray.cols, gray.rows, self->context)
        : nullptr;
    if (!gray_memory)
      return false;
  }
  auto pending = std::make_unique<vgst::PendingJoin> ();
  pending->gray = gray_memory;
  pending->width = gray.cols;
  pending->height = gray.rows;
  pending->frame = cuda.joiner.launch (cuda.pack, gray.data, int (gray.step), device_gray, error);
  if (!pending->frame) {
    failed = true;
    return false;
  }
  pending->context = GST_CUDA_CONTEXT (gst_object_ref (self->context));
  std::swap (pending->pack, cuda.pack);  /* the frame's; cuda.pack refilled next frame */
  pending->params = params;
  vg_analysis_meta_set_pending (meta, vgst::resolve_pending_join, pending.release (), destroy_pending_join);
  return true;
}

/* vglinejoiner's hook: the frame's join on the GPU, its lines left pending
 * on the meta (or, when they cannot be, waited for). */
static gboolean
cuda_join (GstVgLineJoiner * joiner, const vg::JoinParams & params, const vgst::Analysis & upstream,
    const cv::Mat & gray, VgAnalysisMeta * meta, vg::JoinResult & out, bool & pending, std::string & error)
{
  auto *self = GST_VG_CUDA_LINE_JOINER (joiner);
  CudaJoinState & cuda = *self->cuda;
  const std::vector<vg::Segment> & segments = upstream.segments;
  const std::vector<vg::Ellipse> & ellipses = upstream.ellipses;
  const bool refine = params.refine && !gray.empty ();
  std::string why;
  if (!vg::cuda::pack_join (segments, ellipses, gray.size (), params, refine, cuda.pack, why)) {
    GST_INFO_OBJECT (self, "this frame joined on the CPU: %s", why.c_str ());
    out = vg::LineJoiner (params).run (segments, ellipses, gray);
    return TRUE;
  }
  if (!gst_cuda_context_push (self->context)) {
    error = "could not make the CUDA context current";
    return FALSE;
  }
  /* The gray read where it lies, the join's stream waiting for the binarizer's on the device. */
  void *stream = self->cuda->stream;  /* the element's, every class's (made at start) */
  const uint8_t *device_gray = refine ? vgst::device_gray_of (GST_VG_ANALYZER (self), gray, self->context, stream)
      : nullptr;
  bool failed = false;
  pending = join_pending (self, params, gray, refine, device_gray, meta, error, failed);
  if (pending || failed) {
    gst_cuda_context_pop (nullptr);
    return !failed;
  }
  vg::cuda::JoinBack back;
  const bool ok = cuda.joiner.run (cuda.pack, gray.data, int (gray.step), device_gray, back, error);
  gst_cuda_context_pop (nullptr);
  if (!ok)
    return FALSE;
  if (!vg::cuda::unpack_join (cuda.pack, back, out, &why)) {
    GST_INFO_OBJECT (self, "this frame joined on the CPU: %s", why.c_str ());
    out = vg::LineJoiner (params).run (segments, ellipses, gray);
  }
  return TRUE;
}

static void
gst_vg_cuda_line_joiner_class_init (GstVgCudaLineJoinerClass * klass)
{
  auto *gobject_class = G_OBJECT_CLASS (klass);
  auto *element_class = GST_ELEMENT_CLASS (klass);

  gst_vg_cuda_line_joiner_install_plumbing (gobject_class);
  gst_vg_cuda_line_joiner_install_frame_on_device (GST_VG_ANALYZER_CLASS (klass));
  gst_element_class_set_static_metadata (element_class, "vguide line joiner (CUDA)",
      "Filter/Analyzer/Video",
      "vglinejoiner on the GPU (grouping, merges, the sub-pixel refinement on the frame's "
      "edges and the intersections), waiting for nothing: the lines stay on the GPU for "
      "vgcudapatternmatcher and reach the analysis meta when first read; the same properties, "
      "the same lines and intersections on the meta", "vguide");
}

static void
gst_vg_cuda_line_joiner_init (GstVgCudaLineJoiner * self)
{
  self->device_id = -1;
  self->context = nullptr;
  self->cuda = nullptr;
  gst_vg_line_joiner_set_join_func (GST_VG_LINE_JOINER (self), cuda_join);
}
