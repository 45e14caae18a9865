// vgcudasegmentfinder: vgsegmentfinder with the frame search's per-pixel
// work on the GPU (a drop-in: it derives from vgsegmentfinder, so it has the
// same properties, defaults, region of interest and meta). The gray frame is
// uploaded once; the downscale, the blur, the Sobel gradients, Canny (its
// thresholds from the gradients' histogram on the device) and the region of
// interest run on the element's own CUDA stream (cuda/cuda_edges.h), in the
// GstCudaContext shared through "gst.cuda.context"; the small gradients and
// edges come back, and Hough and the refinement run on the CPU, as in
// vgsegmentfinder: the same segments (tests/cuda/test_edges_device.cpp). The
// frame gate (frame-min-extent: the largest ink region of the mask) runs on
// the GPU too, on the mask where it lies (cuda/cuda_extent.h: nothing copied
// down when vgcudabinarize left it on the device), and only when the rings
// matched nothing. The rings' own search makes its patches on the GPU too
// (cuda/cuda_patches.h: every ring resampled as cv::warpAffine does it,
// blurred, its gradients and Canny edges inside its disc, cv::HoughLinesP
// on them one warp a patch, the ink outlines' sides one thread a patch; one
// launch a step for all rings, one wait), and the refinement on the
// gradients runs on the CPU (tests/cuda/test_patch_grid.cpp,
// test_houghp_grid.cpp, test_outline_grid.cpp). On a tracked frame (the
// ring refitted on the GPU by vgcudaellipsefinder, past 1.1 times
// far-ring-radius predicted) both tries are decided on the GPU too,
// queued behind the ring's patch (cuda/cuda_decision.h: the ring's
// roughness, each try's segments, the whole line joiner and the line rules
// on them where they lie), and the patch's one wait lands the answers: the
// CPU only makes them into the stage's decision, and from CUDA memory none of
// the gray comes down (else the window about the ring, cuda/cuda_window.h).
//
// Registered whenever the plugin was built with CUDA. Without a driver or a
// device, starting it fails with a message that says so and points to
// vgsegmentfinder.
#include "elements.h"
#include "gstvgsegmentfinder.h"
#include "vgcommon.h"
#include "vgcudacommon.h"
#include "vgcudarefit.h"

#include "cuda_decision.h"
#include "cuda_edges.h"
#include "cuda_extent.h"
#include "cuda_window.h"
#include "line_plan.h"
#include "match_plan.h"
#include "patch_run.h"

#include <gst/cuda/gstcudautils.h>

#include <algorithm>
#include <cstring>
#include <vector>

GST_DEBUG_CATEGORY_STATIC (gst_vg_cuda_segment_finder_debug);
#define GST_CAT_DEFAULT gst_vg_cuda_segment_finder_debug

#define GST_TYPE_VG_CUDA_SEGMENT_FINDER (gst_vg_cuda_segment_finder_get_type ())
G_DECLARE_FINAL_TYPE (GstVgCudaSegmentFinder, gst_vg_cuda_segment_finder, GST, VG_CUDA_SEGMENT_FINDER,
    GstVgSegmentFinder)

enum {
  PROP_0,
  PROP_DEVICE_ID = 1000,  /* after vgsegmentfinder's */
  /* PROP_DEVICE_ID + 1 and + 2: gpu-waits and gpu-allocations (vgcudacommon.h) */
  PROP_DECISIONS_ON_GPU = PROP_DEVICE_ID + 10,
};

struct CudaSegmentState : vgst::CudaElementState {
  std::vector<vg::cuda_ops::HoughSegment> lines;  /* the frame's Hough segments, frame-hough=peaks */
  std::vector<vg::cuda_ops::HoughPSegment> plines;  /* the frame's cv::HoughLinesP segments, frame-hough=probabilistic */
  std::vector<vg::cuda_ops::RefinedSegment> refined;  /* and each one refined on the gradients */
  vg::cuda::CudaRingPatches patches;
  vg::cuda::PatchScratch patch_scratch;  /* kept: reused frame to frame */
  vg::cuda::CudaFrameEdges edges;
  vg::cuda::CudaInkExtent extent;
  cv::Mat region;  /* the region of interest uploaded, to tell when it changes */
  bool region_valid = false;  /* `region` is what the device holds (an empty one: none) */
  cv::Size region_size;
  /* Work queued ahead of need: by cuda_launch when the last frame asked
   * for it (a frame that falls back to the frame search is mostly followed
   * by another: a pad too close for rings), or the search by the gate's
   * hook, before the gate. */
  bool frame_wanted = false, gate_wanted = false;  /* this frame asked (for the next one) */
  bool frame_queued = false, gate_queued = false;  /* this frame's, queued ahead */
  /* This frame's finder and gray (cuda_launch to cuda_done), for the gate's
   * hook to queue the frame search with the gate when neither was ahead. */
  const vg::SegmentFinder *frame_finder = nullptr;
  cv::Mat frame_gray;
  /* A tracked frame's patches made by cuda_launch on the ring the ellipse
   * stage left on the device (vgcudarefit.h), for the pair hook to take
   * when the host's patch is the one the device planned. */
  bool tracked_ready = false;
  vg::cuda::PatchRun tracked_run;
  vg::cuda_ops::PatchPlan tracked_plan{};
  guint64 tracked_taken = 0, tracked_refused = 0;  /* for the log */
  /* A tracked frame's gray window (cuda_gray_window): cuda_launch lands it. */
  vg::cuda::CudaGrayWindow window;
  /* This frame's gray on the device when it is windowed (the pointer the
   * window's copy found, the stream made to wait for its writes then), and
   * whether the host's image has been made whole since (cuda_done clears both). */
  const uint8_t *window_gray = nullptr;
  bool window_whole = false;
  guint64 windows = 0, windows_made_whole = 0;  /* for the log */
  /* A tracked frame's first try decided on the GPU (cuda/cuda_decision.h):
   * chosen by cuda_gray_window (then nothing of the gray comes down),
   * queued by cuda_launch behind the ring's patch, collected by the
   * roughness hook (the patch's wait landed it) and taken by the decision
   * hook. */
  vg::cuda::CudaTrackedDecision decision[2];  /* the first try's (the outlines' sides), the second's (the Hough's too) */
  bool decide_on_device = false;  /* this frame's window chose it */
  /* Collected, and the meta's ring is the one each decided on. */
  bool decided_ok[2] = {false, false};
  vg::cuda::TrackedDecisionBack decided[2];
  guint64 decisions_taken = 0, decisions_refused = 0;  /* for the log */

  void share_stream () override {
    patches.use_stream (stream);
    edges.use_stream (stream);
    extent.use_stream (stream);
    window.use_stream (stream);
    decision[0].use_stream (stream);
    decision[1].use_stream (stream);
  }
};

struct _GstVgCudaSegmentFinder {
  GstVgSegmentFinder parent;

  gint device_id;
  GstCudaContext *context;
  guint64 gpu_waits;  /* since start: the gpu-waits property */
  guint64 gpu_allocations;  /* since start: the gpu-allocations property */
  guint64 gpu_decisions;    /* since start, under the object lock: the decisions-on-gpu property */
  CudaSegmentState *cuda;  /* from start to stop */
};

G_DEFINE_TYPE (GstVgCudaSegmentFinder, gst_vg_cuda_segment_finder, GST_TYPE_VG_SEGMENT_FINDER);
GST_ELEMENT_REGISTER_DEFINE_WITH_CODE (vgcudasegmentfinder, "vgcudasegmentfinder", GST_RANK_NONE,
    GST_TYPE_VG_CUDA_SEGMENT_FINDER,
    GST_DEBUG_CATEGORY_INIT (gst_vg_cuda_segment_finder_debug, "vgcudasegmentfinder", 0,
        "vguide segment stage on the GPU"));

VG_CUDA_TWIN_PLUMBING (gst_vg_cuda_segment_finder, GST_VG_CUDA_SEGMENT_FINDER, CudaSegmentState, "vgsegmentfinder");
VG_CUDA_TWIN_FRAME_ON_DEVICE (gst_vg_cuda_segment_finder, GST_VG_CUDA_SEGMENT_FINDER);

/* The frame's gray on the device for work on the element's stream (with the
 * context current): on a windowed frame the one the window's copy found
 * (the stream waits for its writes already), never an upload of the host's
 * image, which holds the window alone; else where a stage before left it
 * (vgst::device_gray_of), or nullptr (the classes upload `gray`). */
static const uint8_t *
device_gray_here (GstVgCudaSegmentFinder * self, const cv::Mat & gray, void *stream)
{
  if (self->cuda->window_gray)
    return self->cuda->window_gray;
  return vgst::device_gray_of (GST_VG_ANALYZER (self), gray, self->context, stream);
}

/* The gate's work on the meta's mask queued (with the context current);
 * `readable` false when there is no mask to read (nothing queued). */
static bool
launch_ink_extent (GstVgCudaSegmentFinder * self, VgAnalysisMeta * meta, cv::Size frame, bool & readable,
    std::string & error)
{
  /* The mask read where it lies, the gate's stream waiting for the binarizer's on the device. */
  void *stream = self->cuda->stream;  /* the element's, every class's (made at start) */
  const uint8_t *device = vgst::device_mask_of (meta, frame, self->context, stream);
  vgst::MaskView mask;
  readable = device || mask.load (meta, frame);
  if (!readable)
    return true;
  const cv::Mat & host = mask.mat ();
  return self->cuda->extent.launch (device ? nullptr : host.data, device ? frame.width : int (host.step),
      frame.width, frame.height, error, device);
}

/* The frame search's settings on the device, from the finder's. */
struct FramePlan {
  int factor = 1, w = 0, h = 0;
  bool whole = true;  /* the scaled size a whole factor of the frame's (else the CPU's search) */
  bool peaks = false;
  cv::Mat region;
  vg::cuda::FrameEdgesParams params;
  vg::cuda_ops::HoughGrid grid{};
  vg::cuda_ops::HoughPGrid pgrid{};
  double theta = CV_PI / 180.0;  /* the frame search's 1 degree (SegmentFinder::segments_from_edges) */
};

static FramePlan
frame_plan (const vg::SegmentFinder & finder, const cv::Mat & gray)
{
  FramePlan plan;
  plan.factor = finder.frame_factor (gray.size ());
  vg::cuda::CudaFrameEdges::edges_size (gray.cols, gray.rows, plan.factor, plan.w, plan.h);
  /* The scaled size rounds up past the frame (1024x768 by 5): the last
   * block is partial, which OpenCV averages its own way. The CPU's search
   * is the reference; these few frame sizes use it. */
  plan.whole = plan.w * plan.factor <= gray.cols && plan.h * plan.factor <= gray.rows;
  if (!plan.whole)
    return plan;
  plan.region = finder.frame_region ({plan.w, plan.h});
  plan.params.factor = plan.factor;
  plan.params.canny_low = finder.params ().canny_low;
  plan.params.canny_high = finder.params ().canny_high;
  plan.params.frame_min_edge = finder.params ().frame_min_edge;
  const vg::SegmentParams & p = finder.params ();
  plan.peaks = p.frame_hough == vg::FrameHough::Peaks;
  const double unit = 0.5 * std::min (plan.w, plan.h);
  plan.grid = vg::cuda_ops::hough_grid (plan.w, plan.h, p.hough_threshold * 3, p.min_length * unit,
      p.max_gap * unit);
  plan.pgrid = vg::cuda_ops::houghp_grid (plan.w, plan.h, plan.theta, p.hough_threshold * 3, p.min_length * unit,
      p.max_gap * unit);
  return plan;
}

/* The plan's region of interest on the device (uploaded when it changed). */
static bool
use_region (CudaSegmentState & cuda, const FramePlan & plan, std::string & error)
{
  const cv::Mat & region = plan.region;
  const bool same_region = cuda.region_valid && (region.empty () ? cuda.region.empty ()
      : (!cuda.region.empty () && cuda.region.size () == region.size ()
          && cv::countNonZero (cuda.region != region) == 0));
  if (same_region)
    return true;
  cuda.region_valid = false;  /* a failed upload leaves the device's unknown */
  if (!cuda.edges.set_region (region.empty () ? nullptr : region.data, plan.w, plan.h, error))
    return false;
  cuda.region = region.clone ();
  cuda.region_valid = true;
  return true;
}

/* The frame search queued, its answer left for cuda_frame_edges (with the
 * context current): the default Hough's only (the peaks' is run when
 * asked). One that cannot be queued is left to be run when asked. */
static void
queue_frame_search (GstVgCudaSegmentFinder * self, const vg::SegmentFinder & finder, const cv::Mat & gray)
{
  CudaSegmentState & cuda = *self->cuda;
  const FramePlan plan = frame_plan (finder, gray);
  if (!plan.whole || plan.peaks)
    return;
  std::string why;
  cuda.frame_queued = use_region (cuda, plan, why) && cuda.edges.launch_probabilistic (gray.data, int (gray.step),
      gray.cols, gray.rows, plan.params, plan.pgrid, plan.theta, cuda.plines, cuda.refined, why,
      device_gray_here (self, gray, cuda.stream));
  if (!cuda.frame_queued)
    GST_DEBUG_OBJECT (self, "the frame search not queued ahead: %s", why.c_str ());
}

/* A tracked frame's gray window: the tracker's search region and the
 * predicted ring's read box with its axes this much longer (the refit ring
 * may have moved or grown). vgsegmentfinder checks that the refit ring's
 * read box lies inside, and has the rest copied down when not. */
static constexpr float kWindowGrowth = 1.25f;

/* A tracked ring's patch is planned on the device with its disc from a table
 * of every radius's (patch_plan.h): made and uploaded once, 290 KB at the
 * defaults, growing as the cube of normalized-radius; past this the ring is
 * read on the host first (a wait more a tracked frame). */
static constexpr size_t kMaxDiscTable = 16u << 20;

/* Whether this frame's ring is one the ellipse stage left refitting on the
 * device, in this element's context, not read yet: its two tries' patches
 * are then made on it there (cuda_launch). */
static bool
tracked_on_device (GstVgCudaSegmentFinder * self, const vg::SegmentFinder & finder, VgAnalysisMeta * meta)
{
  vgst::PendingRefit *refit = vgst::pending_refit_of (meta);
  return refit && vg_analysis_meta_is_pending (meta) && refit->context == self->context
      && finder.params ().ring_hough && vg_analysis_meta_get_predicted_ring (meta, nullptr)
      && vg::cuda::tracked_disc_table_bytes (finder) <= kMaxDiscTable;
}

/* A predicted ring this much larger than far-ring-radius is decided on the
 * GPU: the ring it is refitted to is the prediction within a few per cent
 * (vgposeestimator predicts its growth; SearchRegion's tests: 1%). */
static constexpr float kFarMargin = 1.1f;

/* Whether a tracked frame's tries are decided on the GPU
 * (cuda/cuda_decision.h): its ring refitted there, its outlines' sides
 * searched, and a predicted ring large enough that the matcher compares no
 * figure (a ring under vg::MatchParams::far_ring_radius has its inside
 * compared with the drawing on the CPU: the window then). */
static bool
decides_on_device (GstVgCudaSegmentFinder * self, const vg::SegmentFinder & finder, VgAnalysisMeta * meta,
    const VgEllipse & predicted)
{
  const float mean_radius = 0.25f * (predicted.width + predicted.height);
  return finder.params ().outline_segments && tracked_on_device (self, finder, meta)
      && mean_radius >= kFarMargin * vg::MatchParams ().far_ring_radius;
}

/* vgsegmentfinder's hook: on a tracked frame mapped on the device, only a
 * window of its gray is copied down for the CPU's parts, queued on the
 * element's stream ahead of the rings' work (cuda_launch lands it: the
 * tracked patches' one wait); none at all when the first try is decided on
 * the GPU (an empty window). */
static gboolean
cuda_gray_window (GstVgSegmentFinder * finder_element, const vg::SegmentFinder & finder, VgAnalysisMeta * meta,
    cv::Size frame, cv::Mat & gray, cv::Rect & window, std::string & error)
{
  auto *self = GST_VG_CUDA_SEGMENT_FINDER (finder_element);
  CudaSegmentState & cuda = *self->cuda;
  cuda.window_gray = nullptr;
  cuda.window_whole = false;
  cuda.decide_on_device = false;
  VgEllipse predicted;
  GstBuffer *buffer = gst_vg_analyzer_current_buffer (GST_VG_ANALYZER (self));
  if (!buffer || !gst_vg_analyzer_frame_on_device (GST_VG_ANALYZER (self))
      || !vg_analysis_meta_get_predicted_ring (meta, &predicted))
    return FALSE;
  vg::Ellipse ring;
  ring.center = cv::Point2f (predicted.cx, predicted.cy);
  ring.axes = cv::Size2f (predicted.width * kWindowGrowth, predicted.height * kWindowGrowth);
  cv::Rect box = vg::ring_read_box (ring, frame);
  gint x = 0, y = 0, w = 0, h = 0;
  if (vg_analysis_meta_get_search_region (meta, &x, &y, &w, &h))
    box |= cv::Rect (x, y, w, h);
  box &= cv::Rect (0, 0, frame.width, frame.height);
  const bool on_device = decides_on_device (self, finder, meta, predicted);
  if (on_device)
    box = cv::Rect ();
  else if (box.empty () || box.area () == frame.area ())
    return FALSE;  /* the whole gray, as any frame's */
  if (!gst_cuda_context_push (self->context)) {
    error = "could not make the CUDA context current";
    return FALSE;
  }
  /* The copy waits on the device for the binarizer's gray. */
  const auto *device = static_cast<const uint8_t *> (vgst::device_gray_find_on (buffer, frame.width, frame.height,
          self->context, cuda.stream, error));
  const bool ok = device && cuda.window.launch (device, frame.width, frame.height, box.x, box.y, box.width,
      box.height, error);
  gst_cuda_context_pop (nullptr);
  if (!ok)
    return FALSE;  /* with `error`, the frame fails; without, the whole gray is read */
  gray = cv::Mat (frame.height, frame.width, CV_8UC1, const_cast<uint8_t *> (cuda.window.host ()));
  window = box;
  cuda.window_gray = device;
  cuda.decide_on_device = on_device;
  ++cuda.windows;
  return TRUE;
}

/* vgsegmentfinder's hook: what `wanted` holds of the windowed gray copied
 * down (the rest of the frame when the window was not empty). */
static gboolean
cuda_whole_gray (GstVgSegmentFinder * finder_element, const cv::Rect & wanted, cv::Rect & window,
    std::string & error)
{
  auto *self = GST_VG_CUDA_SEGMENT_FINDER (finder_element);
  CudaSegmentState & cuda = *self->cuda;
  if (!gst_cuda_context_push (self->context)) {
    error = "could not make the CUDA context current";
    return FALSE;
  }
  const bool ok = cuda.window.cover (wanted.x, wanted.y, wanted.width, wanted.height, error);
  int x = 0, y = 0, w = 0, h = 0;
  cuda.window.window (x, y, w, h);
  gst_cuda_context_pop (nullptr);
  window = cv::Rect (x, y, w, h);
  cuda.window_whole = ok && cuda.window.whole ();
  ++cuda.windows_made_whole;
  GST_DEBUG_OBJECT (self, "the gray's window now %dx%d+%d+%d (%" G_GUINT64_FORMAT " of %" G_GUINT64_FORMAT
      " windowed frames so far)", w, h, x, y, cuda.windows_made_whole, cuda.windows);
  return ok ? TRUE : FALSE;
}

/* This frame's gray window queued and not landed yet. */
static bool
window_launched (const CudaSegmentState & cuda)
{
  return cuda.window_gray && cuda.window.pending ();
}

/* The gray window queued for this frame landed (with the context current):
 * the CPU's parts read it after cuda_launch. Mostly landed by then (the
 * tracked patches' wait came after it): no wait. */
static bool
land_window (CudaSegmentState & cuda, std::string & error)
{
  return !window_launched (cuda) || cuda.window.land (error);
}

/* vgsegmentfinder's first hook: when the last frame fell back to the frame
 * search (or its gate), this frame's is queued now, ahead of the rings'
 * search, so that the rings' one wait lands it too (the frame search first,
 * then the gate: the gate's wait, when the rings have none, lands both).
 * Its answer is taken only if asked for; else it is dropped. Without it,
 * the gate's hook queues the search before the gate (one wait for both). */
static gboolean
cuda_launch (GstVgSegmentFinder * finder_element, const vg::SegmentFinder & finder, const cv::Mat & gray,
    VgAnalysisMeta * meta, cv::Size frame, std::string & error)
{
  auto *self = GST_VG_CUDA_SEGMENT_FINDER (finder_element);
  CudaSegmentState & cuda = *self->cuda;
  const bool frame_wanted = cuda.frame_wanted, gate_wanted = cuda.gate_wanted;
  cuda.frame_wanted = cuda.gate_wanted = false;
  cuda.frame_queued = cuda.gate_queued = false;
  cuda.tracked_ready = false;
  cuda.frame_finder = &finder;
  cuda.frame_gray = gray;
  /* A tracked ring the ellipse stage left on the device, in this context,
   * not read yet: its two tries' patches (the pair hook's) are made on it
   * there, behind the refit, before the meta is read. */
  vgst::PendingRefit *refit = vgst::pending_refit_of (meta);
  const bool tracked = tracked_on_device (self, finder, meta);
  if (!frame_wanted && !gate_wanted && !tracked && !window_launched (cuda))
    return TRUE;
  if (!gst_cuda_context_push (self->context)) {
    error = "could not make the CUDA context current";
    return FALSE;
  }
  if (!frame_wanted && !gate_wanted && !tracked) {
    const bool landed = land_window (cuda, error);
    gst_cuda_context_pop (nullptr);
    return landed ? TRUE : FALSE;
  }
  /* Work no one has asked for yet: one that cannot be queued is left to
   * the hooks, asked (they fail the frame then, if it fails again). */
  std::string why;
  if (frame_wanted)
    queue_frame_search (self, finder, gray);
  if (gate_wanted) {
    bool readable = true;
    why.clear ();
    cuda.gate_queued = launch_ink_extent (self, meta, frame, readable, why) && readable;
    if (!why.empty ())
      GST_DEBUG_OBJECT (self, "the gate not queued ahead: %s", why.c_str ());
  }
  /* A frame in system memory (or whose window is the whole gray) has its
   * first try decided on the GPU too: the CPU is spared the join and the
   * rules, and nothing more waits. A windowed frame's window chose. */
  VgEllipse predicted;
  if (tracked && !cuda.window_gray && vg_analysis_meta_get_predicted_ring (meta, &predicted))
    cuda.decide_on_device = decides_on_device (self, finder, meta, predicted);
  if (tracked) {
    /* This frame's one wait: the work queued ahead above lands with it, and
     * the refit's copy back too (the patches' stream waited for its event),
     * so reading the meta's ring then waits for nothing. */
    const vg::cuda::RefitOnDevice ring = refit->frame->on_device ();
    why.clear ();
    /* The first try decided behind the patch, when the window chose it:
     * vgst::decide's settings (the default joiner's and matcher's). */
    std::function<void (const vg::cuda::TrackedPatchOnDevice &)> decide;
    if (cuda.decide_on_device)
      decide = [&] (const vg::cuda::TrackedPatchOnDevice & at) {
        vg::Ellipse one;
        one.axes = cv::Size2f (1.f, 1.f);
        const vg::JoinParams join;
        vg::cuda::JoinPack join_pack;
        vg::cuda::MatchPack match_pack;
        std::string refused;
        if (!vg::cuda::pack_join ({}, {one}, frame, join, join.refine, join_pack, refused))
          return;
        vg::cuda::pack_match ({}, {}, {one}, frame, vg::MatchParams (), match_pack);
        /* Both tries: the second's (with the Hough's lines) when the device
         * found them. Queued on every tracked frame: asked on a few (26 of
         * the cross clip's 139 tracked frames), its 8 KB back cost less
         * than a fallback's wait and gray (tried: queued only after a frame
         * that needed it, 12 of the clip's 29 second tries fell back). */
        for (int k = 0; k < (at.lines ? 2 : 1); ++k)
          if (!cuda.decision[k].launch (at, join_pack.settings, match_pack.settings,
                  finder.params ().max_interior_roughness, k == 1, refused))
            GST_WARNING_OBJECT (self, "the tracked ring's %s try's decision not queued on the device: %s",
                k ? "second" : "first", refused.c_str ());
      };
    cuda.tracked_ready = vg::cuda::run_tracked_patches_on_device (cuda.patches, finder, gray,
        device_gray_here (self, gray, cuda.stream), ring.fit, ring.ready,
        cuda.patch_scratch, cuda.tracked_run, cuda.tracked_plan, why, decide);
    /* Not made here (nothing is left running): the pair hook makes them
     * from the meta's ring, and says why if that fails too. */
    if (!cuda.tracked_ready)
      GST_WARNING_OBJECT (self, "the tracked ring's patches not made where it lies: %s", why.c_str ());
  }
  const bool landed = land_window (cuda, error);
  gst_cuda_context_pop (nullptr);
  return landed ? TRUE : FALSE;
}

/* vgsegmentfinder's last hook: the work queued ahead (by cuda_launch or the
 * gate's hook) and nobody asked for collected (dropped): it reads the frame's gray and mask, which may go
 * back to their pools once the frame moves on. Mostly landed already (the
 * rings' wait came after it). */
static void
cuda_done (GstVgSegmentFinder * finder_element)
{
  auto *self = GST_VG_CUDA_SEGMENT_FINDER (finder_element);
  CudaSegmentState & cuda = *self->cuda;
  const bool frame = cuda.frame_queued, gate = cuda.gate_queued;
  cuda.frame_queued = cuda.gate_queued = false;  /* this frame's: no later frame takes them */
  cuda.tracked_ready = false;
  cuda.frame_finder = nullptr;
  cuda.frame_gray.release ();
  cuda.window_gray = nullptr;
  cuda.window_whole = false;
  cuda.decide_on_device = false;
  cuda.decided_ok[0] = cuda.decided_ok[1] = false;
  if ((cuda.decision[0].pending () || cuda.decision[1].pending ()) && gst_cuda_context_push (self->context)) {
    cuda.decision[0].drop ();  /* not collected: it read the frame's gray */
    cuda.decision[1].drop ();
    gst_cuda_context_pop (nullptr);
  }
  if (!frame && !gate)
    return;
  if (!gst_cuda_context_push (self->context)) {
    /* The next launch or run lets them go (CudaFrameEdges, CudaInkExtent). */
    GST_WARNING_OBJECT (self, "could not make the CUDA context current: the frame search queued ahead is left");
    return;
  }
  if (frame)
    cuda.edges.drop_probabilistic ();
  int extent = 0;
  std::string ignored;
  if (gate)
    cuda.extent.collect (extent, ignored);
  gst_cuda_context_pop (nullptr);
}

/* vgsegmentfinder's hook: the frame gate's ink extent on the GPU. */
static gboolean
cuda_ink_extent (GstVgSegmentFinder * finder_element, VgAnalysisMeta * meta, cv::Size frame, int & extent,
    std::string & error)
{
  auto *self = GST_VG_CUDA_SEGMENT_FINDER (finder_element);
  CudaSegmentState & cuda = *self->cuda;
  cuda.gate_wanted = true;
  if (!gst_cuda_context_push (self->context)) {
    error = "could not make the CUDA context current";
    return FALSE;
  }
  bool ok;
  if (cuda.gate_queued) {  /* queued ahead by cuda_launch */
    cuda.gate_queued = false;
    ok = cuda.extent.collect (extent, error);
  } else {
    /* The frame search is asked next if the gate passes: queued first, so
     * that the gate's one wait lands both. */
    if (!cuda.frame_queued && cuda.frame_finder)
      queue_frame_search (self, *cuda.frame_finder, cuda.frame_gray);
    bool readable = true;
    ok = launch_ink_extent (self, meta, frame, readable, error) && (!readable || cuda.extent.collect (extent, error));
    if (ok && !readable)
      extent = G_MAXINT;  /* as vgsegmentfinder: a mask it cannot read does not stop the search */
  }
  gst_cuda_context_pop (nullptr);
  return ok;
}

/* vgsegmentfinder's hook: this frame's edges on the GPU (queued ahead by
 * cuda_launch or the gate's hook, or now). */
static gboolean
cuda_frame_edges (GstVgSegmentFinder * finder_element, const vg::SegmentFinder & finder, const cv::Mat & gray,
    vg::SegmentFinder::FrameEdges & out, std::string & error)
{
  auto *self = GST_VG_CUDA_SEGMENT_FINDER (finder_element);
  CudaSegmentState & cuda = *self->cuda;
  cuda.frame_wanted = true;
  const FramePlan plan = frame_plan (finder, gray);
  out.factor = plan.factor;
  if (!plan.whole) {
    /* The CPU's search reads any of the gray: a windowed one made whole first. */
    cv::Rect window;
    if (cuda.window_gray && !cuda.window_whole
        && !cuda_whole_gray (finder_element, cv::Rect (0, 0, gray.cols, gray.rows), window, error))
      return FALSE;
    out = finder.frame_edges (gray);
    return TRUE;
  }
  const int w = plan.w, h = plan.h;
  out.size = cv::Size (w, h);
  if (!gst_cuda_context_push (self->context)) {
    error = "could not make the CUDA context current";
    return FALSE;
  }
  /* The Hough (either kind: frame-hough) and the refinement on the GPU
   * too: the refined segments come back instead of the edges and the
   * gradients. The probabilistic one is cv::HoughLinesP itself, one warp. */
  const bool peaks = plan.peaks;
  /* The gray read where it lies, the edges' stream waiting for the binarizer's on the device. */
  void *stream = cuda.stream;  /* the element's (made at start) */
  bool ok = stream != nullptr;
  bool hough_ran = false;  /* a Hough ran this frame: hough_overflowed() is its */
  if (ok && cuda.frame_queued) {
    cuda.frame_queued = false;
    hough_ran = true;
    ok = cuda.edges.collect_probabilistic (error);
  } else if (ok) {
    ok = use_region (cuda, plan, error);
    hough_ran = ok;
    if (ok && peaks)
      ok = cuda.edges.run (gray.data, int (gray.step), gray.cols, gray.rows, plan.params, nullptr, nullptr, nullptr,
          error, device_gray_here (self, gray, stream), &plan.grid, &cuda.lines,
          &cuda.refined);
    else if (ok)
      ok = cuda.edges.run_probabilistic (gray.data, int (gray.step), gray.cols, gray.rows, plan.params, plan.pgrid,
          plan.theta, cuda.plines, cuda.refined, error,
          device_gray_here (self, gray, stream));
  }
  bool hough_here = true;
  if (!ok && hough_ran && cuda.edges.hough_overflowed ()) {
    /* More lines than the device keeps: the edges and gradients come down,
     * the CPU's Hough and refinement take them. */
    GST_DEBUG_OBJECT (self, "%s: this frame's Hough on the CPU", error.c_str ());
    error.clear ();
    hough_here = false;
    out.dx.create (h, w, CV_16S);
    out.dy.create (h, w, CV_16S);
    out.edges.create (h, w, CV_8U);
    ok = cuda.edges.run (gray.data, int (gray.step), gray.cols, gray.rows, plan.params, out.dx.ptr < int16_t > (),
        out.dy.ptr < int16_t > (), out.edges.data, error,
        device_gray_here (self, gray, stream));
  }
  gst_cuda_context_pop (nullptr);
  if (ok && hough_here) {
    out.edges.release ();
    out.lines.emplace ();
    out.refined.emplace ();
    const size_t n = peaks ? cuda.lines.size () : cuda.plines.size ();
    for (size_t k = 0; k < n; ++k) {
      const vg::cuda_ops::RefinedSegment & r = cuda.refined[k];
      if (peaks) {
        const vg::cuda_ops::HoughSegment & s = cuda.lines[k];
        out.lines->push_back ({s.x0, s.y0, s.x1, s.y1});
      } else {
        const vg::cuda_ops::HoughPSegment & s = cuda.plines[k];
        out.lines->push_back ({s.x0, s.y0, s.x1, s.y1});
      }
      out.refined->push_back ({cv::Vec4f (r.x0, r.y0, r.x1, r.y1), r.ok == 1});
    }
  }
  return ok;
}

/* `make (device_gray)` with the context current and the frame's gray read
 * where it lies (the patches' stream waiting for the binarizer's on the
 * device): the patches' hooks' common part. */
template <class Make>
static gboolean
on_patch_stream (GstVgCudaSegmentFinder * self, const cv::Mat & gray, std::string & error, Make make)
{
  if (!gst_cuda_context_push (self->context)) {
    error = "could not make the CUDA context current";
    return FALSE;
  }
  void *stream = self->cuda->stream;  /* the element's (made at start) */
  bool ok = stream != nullptr;
  if (!ok)
    error = "no CUDA stream";
  ok = ok && make (device_gray_here (self, gray, stream));
  gst_cuda_context_pop (nullptr);
  return ok ? TRUE : FALSE;
}

/* vgsegmentfinder's hook: every ring's patch made on the GPU. */
static gboolean
cuda_ring_patches (GstVgSegmentFinder * finder_element, const vg::SegmentFinder & finder, const cv::Mat & gray,
    std::vector<vg::SegmentFinder::RingPatch> & patches, std::string & error)
{
  auto *self = GST_VG_CUDA_SEGMENT_FINDER (finder_element);
  CudaSegmentState & cuda = *self->cuda;
  if (patches.empty ())
    return TRUE;
  return on_patch_stream (self, gray, error, [&] (const uint8_t * device_gray) {
    return vg::cuda::make_patches_on_device (cuda.patches, finder, gray, device_gray, patches, cuda.patch_scratch,
        true, error);
  });
}

/* vgsegmentfinder's hook: a tracked frame's two tries' patches made on the
 * GPU in one run (its per-pixel work and the Hough; the first try's view
 * leaves the Hough's lines out): one wait for both, used or not. */
static gboolean
cuda_ring_patch_pair (GstVgSegmentFinder * finder_element, const vg::SegmentFinder & outline_finder,
    const vg::SegmentFinder & finder, const cv::Mat & gray, std::vector<vg::SegmentFinder::RingPatch> & outline_patches,
    std::vector<vg::SegmentFinder::RingPatch> & patches, std::string & error)
{
  auto *self = GST_VG_CUDA_SEGMENT_FINDER (finder_element);
  CudaSegmentState & cuda = *self->cuda;
  if (cuda.tracked_ready) {
    /* Made by cuda_launch on the ring where the ellipse stage left it: taken
     * when the host's patch (from the ring the meta now holds) is the one
     * the device planned. */
    cuda.tracked_ready = false;
    const bool same = patches.size () == 1
        && vg::cuda::same_patches_but_hough (outline_finder, finder, outline_patches, patches)
        && vg::cuda::tracked_plan_matches (patches[0], cuda.tracked_plan);
    if (same) {
      vg::cuda::fill_patches (patches, finder.patch_side (), cuda.patch_scratch, cuda.tracked_run);
      vg::cuda::fill_patches (outline_patches, finder.patch_side (), cuda.patch_scratch, cuda.tracked_run, false);
      ++cuda.tracked_taken;
      return TRUE;
    }
    ++cuda.tracked_refused;
    GST_DEBUG_OBJECT (self, "the tracked ring's patch made on the device is not the host's (the meta's %zu "
        "patches: %s): made again (%" G_GUINT64_FORMAT " of %" G_GUINT64_FORMAT " tracked frames so far)",
        patches.size (), patches.size () == 1 ? "another plan" : "a refit that failed, or a ring gated out",
        cuda.tracked_refused, cuda.tracked_taken + cuda.tracked_refused);
  }
  if (!vg::cuda::same_patches_but_hough (outline_finder, finder, outline_patches, patches)) {
    /* Not one run's: the first try's alone; the second's made when asked. */
    patches.clear ();
    return cuda_ring_patches (finder_element, outline_finder, gray, outline_patches, error);
  }
  if (patches.empty ())
    return TRUE;
  return on_patch_stream (self, gray, error, [&] (const uint8_t * device_gray) {
    return vg::cuda::make_patch_pair_on_device (cuda.patches, outline_finder, finder, gray, device_gray,
        outline_patches, patches, cuda.patch_scratch, error);
  });
}

/* vgsegmentfinder's roughness hook: the tracked ring's decisions queued by
 * cuda_launch collected (the patch's wait landed them: no wait), its ring's
 * roughness given when the meta's one ring is the one they decided on. */
static gboolean
cuda_tracked_roughness (GstVgSegmentFinder * finder_element, const vgst::Analysis & upstream,
    std::vector<float> & roughness, std::string & error)
{
  auto *self = GST_VG_CUDA_SEGMENT_FINDER (finder_element);
  CudaSegmentState & cuda = *self->cuda;
  cuda.decided_ok[0] = cuda.decided_ok[1] = false;
  if (!cuda.decide_on_device || !cuda.decision[0].pending ())
    return FALSE;
  if (!gst_cuda_context_push (self->context)) {
    error = "could not make the CUDA context current";
    return FALSE;
  }
  bool ok = true;
  bool collected[2] = {false, false};
  for (int k = 0; k < 2 && ok; ++k)
    if (cuda.decision[k].pending ())
      ok = collected[k] = cuda.decision[k].collect (cuda.decided[k], error);
  gst_cuda_context_pop (nullptr);
  if (!ok)
    return FALSE;  /* the frame fails with `error` */
  /* The ring they decided on is the refit's (ok), which the meta then holds
   * alone; a failed refit's search gives other rings: the CPU's. */
  const int answer = cuda.decided[0].out.ok;
  if (answer != 1 || upstream.ellipses.size () != 1
      || upstream.ellipses[0].mean_radius () < vg::MatchParams ().far_ring_radius) {
    ++cuda.decisions_refused;
    GST_DEBUG_OBJECT (self, "the tracked decision on the device not taken (%s): the CPU's", answer == 0
        ? "the refit failed" : answer != 1 ? "the outlines had no room" : upstream.ellipses.size () != 1
        ? "not one ring" : "a far ring, whose figure the CPU compares");
    return FALSE;
  }
  roughness.assign (1, cuda.decided[0].out.roughness);
  cuda.decided_ok[0] = true;
  cuda.decided_ok[1] = collected[1] && cuda.decided[1].out.ok == 1;
  return TRUE;
}

/* vgsegmentfinder's decision hook: the device's decision on a try's
 * segments (the first's, or with `hough` the second's), made into
 * vgst::decide's answer (the joiner's lines unpacked on the host's
 * segments, the matcher's choice on the rules' answers), when the host's
 * segments are the device's (the same refined sides mapped by the host's
 * plan, within 1e-9 of the device's: 1e-3 px). */
static gboolean
cuda_tracked_decision (GstVgSegmentFinder * finder_element, const vgst::Analysis & upstream, const cv::Mat & gray,
    const std::vector<vg::Segment> & segments, bool hough, std::shared_ptr<const vgst::StageDecision> & decision,
    std::string & error)
{
  auto *self = GST_VG_CUDA_SEGMENT_FINDER (finder_element);
  CudaSegmentState & cuda = *self->cuda;
  const int k = hough ? 1 : 0;
  if (!cuda.decided_ok[k])
    return FALSE;
  cuda.decided_ok[k] = false;
  const vg::cuda::TrackedDecisionBack & back = cuda.decided[k];
  std::string why;
  auto refuse = [&] (const std::string & reason) {
    ++cuda.decisions_refused;
    GST_DEBUG_OBJECT (self, "the tracked %s try's decision on the device not taken (%s): the CPU's",
        hough ? "second" : "first", reason.c_str ());
    return FALSE;
  };
  if (segments.size () != size_t (back.out.segments))
    return refuse (std::to_string (segments.size ()) + " segments here, " + std::to_string (back.out.segments)
        + " there");
  constexpr float kSame = 1e-3f;
  for (size_t i = 0; i < segments.size (); ++i) {
    const vg::Segment & h = segments[i];
    const vg::cuda_ops::JoinSegment & d = back.segments[i];
    if (h.region != 0 || d.region != 0 || !(std::abs (h.a.x - d.ax) <= kSame) || !(std::abs (h.a.y - d.ay) <= kSame)
        || !(std::abs (h.b.x - d.bx) <= kSame) || !(std::abs (h.b.y - d.by) <= kSame))
      return refuse ("segment " + std::to_string (i) + " is not the device's");
  }
  auto d = std::make_shared<vgst::StageDecision> ();
  d->ellipses = upstream.ellipses;
  d->segments = segments;
  const cv::Size frame = gray.size ();
  vg::cuda::JoinPack join_pack;
  if (!vg::cuda::pack_join (segments, d->ellipses, frame, d->join, d->join.refine, join_pack, why)
      || !vg::cuda::unpack_join (join_pack, back.joined, d->joined, &why))
    return refuse (why);
  d->lines.reserve (d->joined.lines.size ());
  for (const vg::JoinedLine & l : d->joined.lines)
    d->lines.push_back (vg::JoinedLine::from_ends (l.end0 (), l.end1 (), l.region));
  vg::cuda::MatchPack match_pack;
  vg::cuda::pack_match (d->lines, d->joined.intersections, d->ellipses, frame, d->match, match_pack);
  std::vector<std::vector<vg::Detection>> ruled;
  if (!vg::cuda::unpack_match (match_pack, back.answers, ruled, &why))
    return refuse (why);
  /* A ring past far_ring_radius (cuda_tracked_roughness): the matcher reads
   * no pixel, only the rules' answers. */
  d->detections = vg::PatternMatcher (d->match).run (d->lines, d->joined.intersections, d->ellipses, gray, {}, {},
      [&ruled] { return std::move (ruled); });
  decision = std::move (d);
  ++cuda.decisions_taken;
  GST_OBJECT_LOCK (self);
  ++self->gpu_decisions;
  GST_OBJECT_UNLOCK (self);
  GST_LOG_OBJECT (self, "the tracked %s try's decision taken from the device (%" G_GUINT64_FORMAT " taken, %"
      G_GUINT64_FORMAT " refused so far)", hough ? "second" : "first", cuda.decisions_taken, cuda.decisions_refused);
  (void) error;
  return TRUE;
}

/* The plumbing's properties, and decisions-on-gpu. */
static void
gst_vg_cuda_segment_finder_get_own_property (GObject * object, guint prop_id, GValue * value, GParamSpec * pspec)
{
  auto *self = GST_VG_CUDA_SEGMENT_FINDER (object);
  if (prop_id == PROP_DECISIONS_ON_GPU) {
    GST_OBJECT_LOCK (self);
    g_value_set_uint64 (value, self->gpu_decisions);
    GST_OBJECT_UNLOCK (self);
  } else {
    gst_vg_cuda_segment_finder_get_property (object, prop_id, value, pspec);
  }
}

/* The plumbing's start, then decisions-on-gpu from 0. */
static gboolean (*plumbing_start) (GstBaseTransform * trans) = nullptr;

static gboolean
gst_vg_cuda_segment_finder_start_counting (GstBaseTransform * trans)
{
  if (!plumbing_start (trans))
    return FALSE;
  auto *self = GST_VG_CUDA_SEGMENT_FINDER (trans);
  GST_OBJECT_LOCK (self);
  self->gpu_decisions = 0;
  GST_OBJECT_UNLOCK (self);
  return TRUE;
}

static void
gst_vg_cuda_segment_finder_class_init (GstVgCudaSegmentFinderClass * klass)
{
  auto *gobject_class = G_OBJECT_CLASS (klass);
  auto *element_class = GST_ELEMENT_CLASS (klass);

  gst_vg_cuda_segment_finder_install_plumbing (gobject_class);
  gobject_class->get_property = gst_vg_cuda_segment_finder_get_own_property;
  auto *transform_class = GST_BASE_TRANSFORM_CLASS (klass);
  plumbing_start = transform_class->start;
  transform_class->start = gst_vg_cuda_segment_finder_start_counting;
  g_object_class_install_property (gobject_class, PROP_DECISIONS_ON_GPU,
      g_param_spec_uint64 ("decisions-on-gpu", "Decisions on the GPU",
          "Tracked frames whose try (the ring's ink outlines' sides, or the second try with the Hough's lines "
          "too) was joined and matched on the GPU behind the ring's patch and taken, with nothing of the gray "
          "read for it, since it started (read-only)", 0, G_MAXUINT64, 0,
          (GParamFlags) (G_PARAM_READABLE | G_PARAM_STATIC_STRINGS)));
  gst_vg_cuda_segment_finder_install_frame_on_device (GST_VG_ANALYZER_CLASS (klass));
  gst_element_class_set_static_metadata (element_class, "vguide segment finder (CUDA)",
      "Filter/Analyzer/Video",
      "vgsegmentfinder with the rings' patches (resampling, blur, gradients, Canny inside each "
      "disc, cv::HoughLinesP and the ink outlines' sides, each ported), the frame search's downscale, blur, gradients, Canny, region of interest, Hough (cv::HoughLinesP "
      "itself, or frame-hough=peaks) and refinement, its "
      "gate (the mask's largest ink region), and a tracked ring's tries decided (its roughness, "
      "the line joiner and the line rules on their segments) on the GPU: the same properties, the same "
      "segments on the analysis meta", "vguide");
}

static void
gst_vg_cuda_segment_finder_init (GstVgCudaSegmentFinder * self)
{
  self->device_id = -1;
  self->context = nullptr;
  self->cuda = nullptr;
  self->gpu_decisions = 0;
  gst_vg_segment_finder_set_frame_edges_func (GST_VG_SEGMENT_FINDER (self), cuda_frame_edges);
  gst_vg_segment_finder_set_ink_extent_func (GST_VG_SEGMENT_FINDER (self), cuda_ink_extent);
  gst_vg_segment_finder_set_launch_func (GST_VG_SEGMENT_FINDER (self), cuda_launch, cuda_done);
  gst_vg_segment_finder_set_ring_patches_func (GST_VG_SEGMENT_FINDER (self), cuda_ring_patches);
  gst_vg_segment_finder_set_ring_patch_pair_func (GST_VG_SEGMENT_FINDER (self), cuda_ring_patch_pair);
  gst_vg_segment_finder_set_gray_window_func (GST_VG_SEGMENT_FINDER (self), cuda_gray_window, cuda_whole_gray);
  gst_vg_segment_finder_set_tracked_decision_func (GST_VG_SEGMENT_FINDER (self), cuda_tracked_roughness,
      cuda_tracked_decision);
}
