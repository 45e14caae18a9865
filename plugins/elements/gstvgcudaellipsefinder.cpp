// vgcudaellipsefinder: vgellipsefinder with the mask's rings and the
// small-ring search's first half on the GPU (a drop-in: it derives from
// vgellipsefinder, so it has the same properties, defaults and meta), on the
// element's own CUDA streams, in the GstCudaContext shared through
// "gst.cuda.context".
// - The mask's rings without findContours (cuda/cuda_rings.h): the mask read
//   where it lies (on the device when vgcudabinarize left it there: nothing
//   copied down; else uploaded), labelled by union-find, each component's
//   filled moments, area check and outline deviation, and the arcs of the
//   rings cut by the frame's edge; the candidates and arcs (tens of records)
//   come back and are paired into rings on the host as vgellipsefinder pairs
//   its contours (cuda/ring_plan.h). A tracker's search region's rings too,
//   on the region's part of the mask, and a tracked frame's refit, its rays
//   walked on the mask on the GPU (kernels/refit_ops.h): a tracked chain
//   copies no mask down.
// - The small-ring search's first half, its largest cost on a grainy ground:
//   the frame's local mean, the fine offset, the fine mask, the paper
//   labelled by union-find and its pockets (cuda/cuda_pockets.h); the offset
//   and the few pockets come back, and the rings are fitted around them on
//   the CPU (tests/cuda/test_pockets_device.cpp).
//
// Registered whenever the plugin was built with CUDA. Without a driver or a
// device, starting it fails with a message that says so and points to
// vgellipsefinder.
#include "elements.h"
#include "gstvgellipsefinder.h"
#include "vgcommon.h"
#include "vgcudacommon.h"

#include "vgcudarefit.h"
#include "vgdevicememory.h"

#include "pocket_plan.h"
#include "cuda_rings.h"
#include "ring_plan.h"

GST_DEBUG_CATEGORY_STATIC (gst_vg_cuda_ellipse_finder_debug);
#define GST_CAT_DEFAULT gst_vg_cuda_ellipse_finder_debug

#define GST_TYPE_VG_CUDA_ELLIPSE_FINDER (gst_vg_cuda_ellipse_finder_get_type ())
G_DECLARE_FINAL_TYPE (GstVgCudaEllipseFinder, gst_vg_cuda_ellipse_finder, GST, VG_CUDA_ELLIPSE_FINDER,
    GstVgEllipseFinder)

enum {
  PROP_0,
  PROP_DEVICE_ID = 1000,  /* after vgellipsefinder's */
  /* PROP_DEVICE_ID + 1 and + 2: gpu-waits and gpu-allocations (vgcudacommon.h) */
  PROP_REFITS_ON_GPU = PROP_DEVICE_ID + 10,
};

struct CudaEllipseState : vgst::CudaElementState {
  vg::cuda::CudaPockets pockets;
  const uint8_t *launched_for = nullptr;  /* the gray the pending pocket search was launched on */
  cv::Size launched_size;
  bool launched_spots = false;
  std::vector<vg::cuda::Pocket> found;
  std::vector<uint8_t> spot_grid;
  vg::cuda::Seeds seeds;                       /* the spots' candidates and the papers' blobs, from the GPU */
  std::vector<vg::SpotCandidate> spot_candidates;  /* kept: no allocation a frame */
  std::vector<vg::PaperBlob> blobs;
  vg::cuda::CudaRings rings;
  std::vector<vg::cuda_ops::RingCandidate> candidates;
  std::vector<vg::cuda_ops::ArcGroup> arcs;
  std::vector<vg::cuda_ops::RefitRayIn> refit_rays;  /* a tracked frame's, kept: no allocation a frame */
  std::vector<vg::cuda_ops::RefitHitOut> refit_hits;
  std::vector<vg::EllipseFinder::RefitHit> hits;  /* refit_hits for the host's fit */

  void share_stream () override {
    pockets.use_stream (stream);
    rings.use_stream (stream);
  }
};

struct _GstVgCudaEllipseFinder {
  GstVgEllipseFinder parent;

  gint device_id;
  GstCudaContext *context;
  guint64 gpu_waits;  /* since start: the gpu-waits property */
  guint64 gpu_allocations;  /* since start: the gpu-allocations property */
  CudaEllipseState *cuda;  /* from start to stop */
  /* The left rings' outcomes (refits-on-gpu among them), counted where the
   * ring is read: shared with the pending refits (vgcudarefit.h). */
  std::shared_ptr<vgst::RefitStats> *refit_stats;
};

G_DEFINE_TYPE (GstVgCudaEllipseFinder, gst_vg_cuda_ellipse_finder, GST_TYPE_VG_ELLIPSE_FINDER);
GST_ELEMENT_REGISTER_DEFINE_WITH_CODE (vgcudaellipsefinder, "vgcudaellipsefinder", GST_RANK_NONE,
    GST_TYPE_VG_CUDA_ELLIPSE_FINDER,
    GST_DEBUG_CATEGORY_INIT (gst_vg_cuda_ellipse_finder_debug, "vgcudaellipsefinder", 0,
        "vguide ellipse stage on the GPU"));

VG_CUDA_TWIN_PLUMBING (gst_vg_cuda_ellipse_finder, GST_VG_CUDA_ELLIPSE_FINDER, CudaEllipseState,
    "vgellipsefinder");
VG_CUDA_TWIN_FRAME_ON_DEVICE (gst_vg_cuda_ellipse_finder, GST_VG_CUDA_ELLIPSE_FINDER);

/* The pocket search's parameters, and the CUDA context made current for it
 * (`on`; nothing pushed when the search is off). FALSE with `error` when
 * the context cannot be made current. */
static gboolean
pockets_begin (GstVgCudaEllipseFinder * self, const vg::EllipseFinder & finder, vg::cuda::PocketParams & params,
    bool & on, std::string & error)
{
  on = vg::cuda::pocket_params (finder, params);
  if (on && !gst_cuda_context_push (self->context)) {
    error = "could not make the CUDA context current";
    return FALSE;
  }
  return TRUE;
}

/* vgellipsefinder's hook: the frame's pocket search started on the GPU,
 * before the mask's rings on the element's stream, so that the rings' wait covers it (cuda_pockets collects it). */
static gboolean
cuda_pockets_launch (GstVgEllipseFinder * finder_element, const vg::EllipseFinder & finder, const cv::Mat & gray,
    std::string & error)
{
  auto *self = GST_VG_CUDA_ELLIPSE_FINDER (finder_element);
  CudaEllipseState & cuda = *self->cuda;
  cuda.launched_for = nullptr;
  vg::cuda::PocketParams params;
  bool on;
  if (!pockets_begin (self, finder, params, on, error))
    return FALSE;
  if (!on)
    return TRUE;  /* the search is off */
  /* The local mean's grid: for the dark spots and the papers. */
  const bool spots = finder.params ().small_ring_seeds > 0 || finder.params ().small_ring_papers > 0;
  void *stream = cuda.stream;  /* the element's (made at start) */
  const vg::cuda::SeedParams seeds = vg::cuda::seed_params (finder);
  const bool ok = stream && cuda.pockets.launch (gray.data, int (gray.step), gray.cols, gray.rows, params, error,
      vgst::device_gray_of (GST_VG_ANALYZER (self), gray, self->context, stream), spots, &seeds);
  gst_cuda_context_pop (nullptr);
  if (!ok)
    return FALSE;
  cuda.launched_for = gray.data;
  cuda.launched_size = gray.size ();
  cuda.launched_spots = spots;
  return TRUE;
}

/* vgellipsefinder's hook: this frame's pockets on the GPU (the search
 * cuda_pockets_launch started for this gray, or one now). */
static gboolean
cuda_pockets (GstVgEllipseFinder * finder_element, const vg::EllipseFinder & finder, const cv::Mat & gray,
    vg::SmallRingPockets & out, std::string & error)
{
  auto *self = GST_VG_CUDA_ELLIPSE_FINDER (finder_element);
  CudaEllipseState & cuda = *self->cuda;
  out = {};
  vg::cuda::PocketParams params;
  bool on;
  if (!pockets_begin (self, finder, params, on, error))
    return FALSE;
  if (!on)
    return TRUE;  /* the search is off */
  const bool spots = finder.params ().small_ring_seeds > 0 || finder.params ().small_ring_papers > 0;
  const bool pending = cuda.pockets.launched () && cuda.launched_for == gray.data && cuda.launched_size == gray.size ()
      && cuda.launched_spots == spots;
  cuda.launched_for = nullptr;
  /* A view of a search region has the frame's stride: pass it. */
  void *stream = pending ? nullptr : cuda.stream;
  const vg::cuda::SeedParams seeds = vg::cuda::seed_params (finder);
  const bool ok = pending
      ? cuda.pockets.collect (out.offset, cuda.found, error, spots ? &cuda.spot_grid : nullptr, &cuda.seeds)
      : stream && cuda.pockets.run (gray.data, int (gray.step), gray.cols, gray.rows, params, out.offset, cuda.found,
          error, vgst::device_gray_of (GST_VG_ANALYZER (self), gray, self->context, stream),
          spots ? &cuda.spot_grid : nullptr, &seeds, &cuda.seeds);
  gst_cuda_context_pop (nullptr);
  if (!ok && self->cuda->pockets.overflowed ()) {
    /* More pockets than the device keeps: this frame on the CPU. */
    GST_DEBUG_OBJECT (self, "%s: searching this frame on the CPU", error.c_str ());
    out = finder.small_ring_pockets (gray);
    return TRUE;
  }
  if (!ok)
    return FALSE;
  for (const vg::cuda::Pocket & p : self->cuda->found)
    out.pockets.emplace_back (p.x, p.y, p.width, p.height);
  if (spots) {
    /* The dark spots' candidates and the papers' blobs were found on the
     * device's grid; the few are chosen here as the CPU chooses them (the
     * deepest spots; the brightest blobs, traced at full resolution). A
     * list past the device's room: from the grid, on the CPU (logged). */
    CudaEllipseState & c = *self->cuda;
    const cv::Mat grid (vg::spot_grid_size (gray.size ()), CV_8UC1, c.spot_grid.data ());
    bool from_grid = false;
    vg::cuda::seeds_into (finder, seeds, gray, grid, c.seeds, out, c.spot_candidates, c.blobs, &from_grid);
    if (from_grid)
      GST_DEBUG_OBJECT (self, "more dark spots or paper blobs than the device keeps: those on the CPU this frame");
  }
  return TRUE;
}

/* vgellipsefinder's hook: the mask's rings on the GPU. */
static gboolean
cuda_rings (GstVgEllipseFinder * finder_element, const vg::EllipseFinder & finder, VgAnalysisMeta * meta,
    cv::Size frame, const cv::Rect & region, vgst::MaskView & mask, std::vector<vg::Ellipse> & rings,
    std::string & error)
{
  auto *self = GST_VG_CUDA_ELLIPSE_FINDER (finder_element);
  rings.clear ();
  if (!gst_cuda_context_push (self->context)) {
    error = "could not make the CUDA context current";
    return FALSE;
  }
  void *stream = self->cuda->stream;  /* the element's, every class's (made at start) */
  /* The mask read where it lies (a search region's part of it there: the
   * tracked frames copy no mask down), the rings' stream waiting for the
   * binarizer's on the device; else the host's copy goes up. */
  const uint8_t *device = vgst::device_mask_of (meta, frame, self->context, stream);
  if (device)
    device += size_t (region.y) * size_t (frame.width) + size_t (region.x);
  if (!device && mask.mat ().empty () && !mask.load (meta, frame)) {
    gst_cuda_context_pop (nullptr);
    error = "the mask could not be read";
    return FALSE;
  }
  const vg::EllipseParams & p = finder.params ();
  const cv::Mat host = device ? cv::Mat () : mask.mat ()(region);
  const cv::Size size = region.size ();
  const bool ok = self->cuda->rings.run (device ? nullptr : host.data, device ? frame.width : int (host.step),
      size.width, size.height, vg::cuda::ring_candidate_params (p, size.width, size.height),
      p.boundary_tolerance, self->cuda->candidates, error, device, &self->cuda->arcs, vg::cuda::arc_params (p),
      device ? frame.width : 0);
  gst_cuda_context_pop (nullptr);
  if (!ok && self->cuda->rings.overflowed ()) {
    /* More components than the device keeps: this frame's rings on the CPU. */
    GST_DEBUG_OBJECT (self, "%s: the mask's rings on the CPU this frame", error.c_str ());
    if (mask.mat ().empty () && !mask.load (meta, frame)) {
      error = "the mask could not be read";
      return FALSE;
    }
    rings = finder.mask_rings (mask.mat ()(region));
    return TRUE;
  }
  if (!ok)
    return FALSE;
  rings = vg::cuda::rings_from_candidates (self->cuda->candidates, p,
      vg::cuda::cut_rings_from_arcs (self->cuda->arcs, p, finder.max_radius_for (size)));
  return TRUE;
}

namespace vgst {

PendingRefit::~PendingRefit ()
{
  /* The frame's memory goes back to the finder's pool, or is freed (the
   * finder gone) in its context. */
  if (frame && context && gst_cuda_context_push (context)) {
    frame.reset ();
    gst_cuda_context_pop (nullptr);
  } else if (frame) {
    GST_WARNING ("could not make the CUDA context current: a frame's refit is left on the device");
    new std::shared_ptr<vg::cuda::CudaRefitFrame> (std::move (frame));  /* left, not freed elsewhere */
  }
  if (gray)
    gst_memory_unref (gray);
  gst_clear_object (&context);
}

/* The CPU's search of the tracker's region, as vgellipsefinder's when its
 * refit fails; false when the mask or the gray cannot be had. */
static bool
search_on_cpu (const PendingRefit & p, const VgAnalysisMeta * meta, std::vector<vg::Ellipse> & ellipses)
{
  MaskView mask;
  if (!mask.load (meta, p.size))
    return false;
  GstMapInfo info;
  cv::Mat gray;
  if (p.gray) {
    if (!gst_memory_map (p.gray, &info, GST_MAP_READ))
      return false;
    gray = cv::Mat (p.size.height, p.size.width, CV_8U, info.data);
  }
  const cv::Mat g = gray.empty () ? gray : gray (p.region);
  ellipses = vg::EllipseFinder (p.params).run (mask.mat ()(p.region), g);
  for (vg::Ellipse & e : ellipses)
    e.center += cv::Point2f (float (p.region.x), float (p.region.y));
  if (p.gray)
    gst_memory_unmap (p.gray, &info);
  return true;
}

void
resolve_pending_refit (VgAnalysisMeta * meta, gpointer data)
{
  auto *p = static_cast<PendingRefit *> (data);
  vg::cuda_ops::RefitFitOut fit{};
  std::string error;
  bool collected = false;
  if (gst_cuda_context_push (p->context)) {
    collected = p->frame->collect (fit, error);
    gst_cuda_context_pop (nullptr);
  } else {
    error = "could not make the CUDA context current";
  }
  std::vector<vg::Ellipse> ellipses;
  if (collected && fit.ok == 1) {
    ellipses.push_back (vg::cuda::refit_ellipse (fit));
    if (p->stats) {
      ++p->stats->on_gpu;
      p->stats->failed = false;
    }
  } else {
    if (p->stats)
      p->stats->failed = true;
    if (!collected)
      GST_ERROR ("vgcudaellipsefinder: the GPU's refit could not be had (%s): this frame's rings searched on the CPU",
          error.c_str ());
    if (!search_on_cpu (*p, meta, ellipses)) {
      GST_ERROR ("vgcudaellipsefinder: the mask or the gray could not be copied down: this frame has no rings");
      return;
    }
    GST_DEBUG ("vgcudaellipsefinder: the tracked ring was not refitted: %zu rings in the tracker's region, "
        "searched on the CPU", ellipses.size ());
  }
  add_ellipses (meta, ellipses);
  /* The gray back to its pool: only this read it. The refit's memory stays
   * until the meta goes (or its pending is replaced): a segment stage on
   * another thread (a tee's branch) that saw it pending may be reading the
   * ring there now. */
  if (p->gray) {
    gst_memory_unref (p->gray);
    p->gray = nullptr;
  }
}

}  // namespace vgst

static void
destroy_pending_refit (gpointer data)
{
  delete static_cast<vgst::PendingRefit *> (data);
}

/* vgellipsefinder's hook: a tracked frame's refit, its rays walked and the
 * ring fitted through their edge points on the GPU on the mask where it
 * lies, left on the device with the frame's ellipses pending on the meta
 * (vgcudarefit.h: nothing waits here; the segment stage reads the ring
 * where it lies). When the search a failed refit falls back to cannot be
 * had later (it needs the frame's gray, and the frame has none on the
 * device), the edge points come back and the fit is made here (one wait).
 * Without the mask on the device: not done. */
static gboolean
cuda_refit (GstVgEllipseFinder * finder_element, const vg::EllipseFinder & finder, VgAnalysisMeta * meta,
    cv::Size frame, const vg::Ellipse & predicted, std::optional<vg::Ellipse> & refitted, bool & done,
    bool & deferred, std::string & error)
{
  auto *self = GST_VG_CUDA_ELLIPSE_FINDER (finder_element);
  CudaEllipseState & cuda = *self->cuda;
  refitted.reset ();
  done = false;
  deferred = false;
  if (!gst_cuda_context_push (self->context)) {
    error = "could not make the CUDA context current";
    return FALSE;
  }
  void *stream = self->cuda->stream;  /* the element's, every class's (made at start) */
  const uint8_t *device = vgst::device_mask_of (meta, frame, self->context, stream);
  if (!device) {
    gst_cuda_context_pop (nullptr);
    return TRUE;
  }
  const std::vector<vg::EllipseFinder::RefitRay> rays = vg::EllipseFinder::refit_rays (predicted);
  cuda.refit_rays.clear ();
  for (const vg::EllipseFinder::RefitRay & r : rays)
    cuda.refit_rays.push_back ({r.dir.x, r.dir.y, r.reach});
  /* The search after a failed refit reads the frame's gray when it looks
   * for small rings: then only with the gray on the device to copy down. */
  GstMemory *gray = nullptr;
  /* After a left ring's refit failed (a ring cut by the frame's edge fails
   * frame after frame), refitted here until one holds: a failure's search
   * then runs on the GPU, not on the CPU where the ring is read. */
  const std::shared_ptr<vgst::RefitStats> stats = *self->refit_stats;
  bool defer = !stats->failed.load ();
  if (defer && finder.params ().small_ring_radius > 0.f) {
    GstBuffer *buffer = gst_vg_analyzer_current_buffer (GST_VG_ANALYZER (self));
    gray = buffer ? vgst::device_gray_memory (buffer, frame.width, frame.height, self->context) : nullptr;
    defer = gray != nullptr;
  }
  if (defer) {
    std::shared_ptr<vg::cuda::CudaRefitFrame> launched = cuda.rings.launch_refit (device, frame.width, frame.width,
        frame.height, predicted.center.x, predicted.center.y, predicted.axes.width, predicted.axes.height,
        finder.params ().boundary_tolerance, cuda.refit_rays, error);
    if (!launched) {
      if (gray)
        gst_memory_unref (gray);
      gst_cuda_context_pop (nullptr);
      return FALSE;
    }
    auto pending = std::make_unique<vgst::PendingRefit> ();
    pending->context = static_cast<GstCudaContext *> (gst_object_ref (self->context));
    pending->frame = std::move (launched);
    pending->params = finder.params ();
    pending->region = gst_vg_analyzer_search_region (meta, frame);
    pending->size = frame;
    pending->gray = gray;
    pending->stats = *self->refit_stats;
    gst_cuda_context_pop (nullptr);
    vg_analysis_meta_set_pending_ellipses (meta, vgst::resolve_pending_refit, pending.release (),
        destroy_pending_refit);
    done = deferred = true;
    return TRUE;
  }
  const bool ok = cuda.rings.refit_walks (device, frame.width, frame.width, frame.height, predicted.center.x,
      predicted.center.y, cuda.refit_rays, cuda.refit_hits, error);
  gst_cuda_context_pop (nullptr);
  if (!ok)
    return FALSE;
  std::vector<vg::EllipseFinder::RefitHit> & hits = cuda.hits;
  hits.resize (cuda.refit_hits.size ());
  for (size_t k = 0; k < hits.size (); ++k) {
    const vg::cuda_ops::RefitHitOut & h = cuda.refit_hits[k];
    hits[k].outer = h.outer != 0;
    hits[k].inner = h.inner != 0;
    hits[k].outer_at = {h.ox, h.oy};
    hits[k].inner_at = {h.ix, h.iy};
  }
  refitted = finder.refit_from_hits (predicted, hits);
  if (refitted)
    stats->failed = false;  /* the next frame's ring left on the GPU again */
  done = true;
  return TRUE;
}

/* The plumbing's properties, and refits-on-gpu. */
static void
gst_vg_cuda_ellipse_finder_get_own_property (GObject * object, guint prop_id, GValue * value, GParamSpec * pspec)
{
  auto *self = GST_VG_CUDA_ELLIPSE_FINDER (object);
  if (prop_id == PROP_REFITS_ON_GPU)
    g_value_set_uint64 (value, (*self->refit_stats)->on_gpu.load ());
  else
    gst_vg_cuda_ellipse_finder_get_property (object, prop_id, value, pspec);
}

static GstStateChangeReturn
gst_vg_cuda_ellipse_finder_change_state (GstElement * element, GstStateChange transition)
{
  auto *self = GST_VG_CUDA_ELLIPSE_FINDER (element);
  if (transition == GST_STATE_CHANGE_READY_TO_PAUSED)
    *self->refit_stats = std::make_shared<vgst::RefitStats> ();  /* since start; the last run's frames keep theirs */
  return GST_ELEMENT_CLASS (gst_vg_cuda_ellipse_finder_parent_class)->change_state (element, transition);
}

static void
gst_vg_cuda_ellipse_finder_finalize (GObject * object)
{
  auto *self = GST_VG_CUDA_ELLIPSE_FINDER (object);
  delete self->refit_stats;
  self->refit_stats = nullptr;
  G_OBJECT_CLASS (gst_vg_cuda_ellipse_finder_parent_class)->finalize (object);
}

static void
gst_vg_cuda_ellipse_finder_class_init (GstVgCudaEllipseFinderClass * klass)
{
  auto *gobject_class = G_OBJECT_CLASS (klass);
  auto *element_class = GST_ELEMENT_CLASS (klass);

  gst_vg_cuda_ellipse_finder_install_plumbing (gobject_class);
  gst_vg_cuda_ellipse_finder_install_frame_on_device (GST_VG_ANALYZER_CLASS (klass));
  gobject_class->get_property = gst_vg_cuda_ellipse_finder_get_own_property;
  gobject_class->finalize = gst_vg_cuda_ellipse_finder_finalize;
  element_class->change_state = gst_vg_cuda_ellipse_finder_change_state;
  g_object_class_install_property (gobject_class, PROP_REFITS_ON_GPU,
      g_param_spec_uint64 ("refits-on-gpu", "Refits on the GPU",
          "Tracked frames whose ring this element refitted on the GPU and left there for the stages after "
          "(counted where the ring is read; where its refit failed, that frame was searched on the CPU, and the "
          "next frames are refitted and searched in this element until a refit holds), since it started "
          "(read-only)", 0, G_MAXUINT64, 0, (GParamFlags) (G_PARAM_READABLE | G_PARAM_STATIC_STRINGS)));
  gst_element_class_set_static_metadata (element_class, "vguide ellipse finder (CUDA)",
      "Filter/Analyzer/Video",
      "vgellipsefinder with the mask's rings (union-find labelling, filled moments, the area and "
      "outline checks, cut rings' arcs; no findContours) and the small-ring search's local mean, fine "
      "mask, paper labelling and pockets on the GPU: the same properties, the same rings on the "
      "analysis meta", "vguide");
}

static void
gst_vg_cuda_ellipse_finder_init (GstVgCudaEllipseFinder * self)
{
  self->device_id = -1;
  self->context = nullptr;
  self->cuda = nullptr;
  self->refit_stats = new std::shared_ptr<vgst::RefitStats> (std::make_shared<vgst::RefitStats> ());
  gst_vg_ellipse_finder_set_pockets_func (GST_VG_ELLIPSE_FINDER (self), cuda_pockets);
  gst_vg_ellipse_finder_set_pockets_launch_func (GST_VG_ELLIPSE_FINDER (self), cuda_pockets_launch);
  gst_vg_ellipse_finder_set_rings_func (GST_VG_ELLIPSE_FINDER (self), cuda_rings);
  gst_vg_ellipse_finder_set_refit_func (GST_VG_ELLIPSE_FINDER (self), cuda_refit);
}
