// vgcudapatternmatcher: vgpatternmatcher with the far rings' figure
// comparison on the GPU (a drop-in: it derives from vgpatternmatcher, so it
// has the same properties, defaults and meta). A ring too small for lines
// has its inside compared with the drawing at every rotation (vg::match_figure:
// 113 templates of 490 samples each a ring); here the gray frame is uploaded
// once, and the samples, their normalisation and every correlation are made
// on the element's own CUDA stream (cuda/cuda_figures.h), in the
// GstCudaContext shared through "gst.cuda.context"; the correlations come
// back, and the best rotation, the figure and its heading are picked from
// them as the CPU picks them (tests/cuda/test_figure_grid.cpp). The line
// rules run on the GPU too (cuda/cuda_match.h: one thread a region, the
// rings' and the whole frame's, each finding its cross and triangles from
// its lines and intersections as the CPU does, to the bit on the grid:
// tests/cuda/test_match_grid.cpp); the far rings' choice, the fusion with
// the ring's centre and the choice among regions stay on the CPU. After
// vgcudalinejoiner, the rules read the joiner's lines where they lie on the
// GPU (cuda/kernels/handoff_ops.h: made into the rules' input there, the
// counts read there), before the meta's pending lines are read: the rules'
// one wait a frame lands the joiner's copy back too.
//
// Registered whenever the plugin was built with CUDA. Without a driver or a
// device, starting it fails with a message that says so and points to
// vgpatternmatcher.
#include "elements.h"
#include "gstvgpatternmatcher.h"
#include "vgcommon.h"
#include "vgcudacommon.h"
#include "vgcudajoined.h"

#include "cuda_figures.h"
#include "cuda_match.h"
#include "figure_plan.h"
#include "match_plan.h"

#include <gst/cuda/gstcudautils.h>

#include <vector>

GST_DEBUG_CATEGORY_STATIC (gst_vg_cuda_pattern_matcher_debug);
#define GST_CAT_DEFAULT gst_vg_cuda_pattern_matcher_debug

#define GST_TYPE_VG_CUDA_PATTERN_MATCHER (gst_vg_cuda_pattern_matcher_get_type ())
G_DECLARE_FINAL_TYPE (GstVgCudaPatternMatcher, gst_vg_cuda_pattern_matcher, GST, VG_CUDA_PATTERN_MATCHER,
    GstVgPatternMatcher)

enum {
  PROP_0,
  PROP_DEVICE_ID = 1000,  /* after vgpatternmatcher's */
};

struct CudaFigureState : vgst::CudaElementState {
  vg::cuda::CudaLineRules line_rules;
  vg::cuda::MatchPack pack;  /* kept: its vectors are reused */
  std::vector<vg::cuda_ops::MatchAnswer> answers;
  std::vector<std::vector<vg::Detection>> ruled;  /* this frame's line rules, region by region */
  vg::cuda::CudaFigures figures;
  vg::cuda::FlatFigureBank bank;
  std::vector<vg::cuda_ops::FigureRing> rings;
  std::vector<int> row_of;  /* ellipse index -> its row, or -1: not a far ring */
  std::vector<int> valid;
  std::vector<float> correlations;
  vg::cuda::FlatBlurredBank blurred_bank;  /* flattened on the first frame that compares through blur */
  std::vector<int> blurred_valid;
  std::vector<float> blurred_correlations;
  /* This frame's launch (cuda_launch), for cuda_figures: */
  std::vector<vg::Ellipse> ellipses;  /* the meta's, read before its lines */
  bool with_blurred = false;
  bool figures_launched = false;      /* collect them */
  vgst::PendingJoin *joined = nullptr;  /* the rules ran on its lines on the device */

  void share_stream () override {
    line_rules.use_stream (stream);
    figures.use_stream (stream);
  }
};

struct _GstVgCudaPatternMatcher {
  GstVgPatternMatcher parent;

  gint device_id;
  GstCudaContext *context;
  guint64 gpu_waits;  /* since start: the gpu-waits property */
  guint64 gpu_allocations;  /* since start: the gpu-allocations property */
  CudaFigureState *cuda;  /* from start to stop */
};

G_DEFINE_TYPE (GstVgCudaPatternMatcher, gst_vg_cuda_pattern_matcher, GST_TYPE_VG_PATTERN_MATCHER);
GST_ELEMENT_REGISTER_DEFINE_WITH_CODE (vgcudapatternmatcher, "vgcudapatternmatcher", GST_RANK_NONE,
    GST_TYPE_VG_CUDA_PATTERN_MATCHER,
    GST_DEBUG_CATEGORY_INIT (gst_vg_cuda_pattern_matcher_debug, "vgcudapatternmatcher", 0,
        "vguide pattern stage on the GPU"));

VG_CUDA_TWIN_PLUMBING (gst_vg_cuda_pattern_matcher, GST_VG_CUDA_PATTERN_MATCHER, CudaFigureState,
    "vgpatternmatcher");
VG_CUDA_TWIN_FRAME_ON_DEVICE (gst_vg_cuda_pattern_matcher, GST_VG_CUDA_PATTERN_MATCHER);

/* vgpatternmatcher's first hook, before the meta's lines are read: every
 * far ring's correlations queued on the GPU, and, when the joiner's lines
 * are still on the device (vgcudalinejoiner left them pending on the meta),
 * the line rules on them there, their answer waited for: that one wait
 * lands the joiner's copy back too, so reading the lines waits for nothing. */
static gboolean
cuda_launch (GstVgPatternMatcher * matcher, const vg::MatchParams & params, const cv::Mat & gray,
    const VgAnalysisMeta * meta, std::string & error)
{
  auto *self = GST_VG_CUDA_PATTERN_MATCHER (matcher);
  CudaFigureState & cuda = *self->cuda;
  if (cuda.figures_launched && gst_cuda_context_push (self->context)) {
    /* A frame that failed between the hooks: its figures collected (dropped). */
    std::string ignored;
    cuda.figures.collect (ignored);
    gst_cuda_context_pop (nullptr);
  }
  cuda.figures_launched = false;
  cuda.joined = nullptr;
  if (cuda.bank.count == 0)
    vg::cuda::flatten_figure_bank (cuda.bank);
  cuda.with_blurred = params.blurred_min_correlation > 0.f;
  if (cuda.with_blurred && cuda.blurred_bank.count == 0)
    vg::cuda::flatten_blurred_bank (cuda.blurred_bank);
  vgst::read_ellipses (meta, cuda.ellipses);
  const std::vector<vg::Ellipse> & ellipses = cuda.ellipses;
  /* The rings the matcher compares: those under far-ring-radius. */
  cuda.rings.clear ();
  cuda.row_of.assign (ellipses.size (), -1);
  for (size_t e = 0; e < ellipses.size (); ++e)
    if (ellipses[e].mean_radius () < params.far_ring_radius) {
      cuda.row_of[e] = int (cuda.rings.size ());
      cuda.rings.push_back (vg::cuda::figure_ring (ellipses[e]));
    }
  /* The joiner's lines where they lie: its answer in this context, for
   * these ellipses, not taken yet. */
  vgst::PendingJoin *joined = vg_analysis_meta_is_pending (meta) ? vgst::pending_join_of (meta) : nullptr;
  if (joined && (joined->context != self->context || joined->pack.frame_slot != int (ellipses.size ())
          || joined->frame->on_device ().max_lines == 0))
    joined = nullptr;
  if (cuda.rings.empty () && !joined)
    return TRUE;
  if (!gst_cuda_context_push (self->context)) {
    error = "could not make the CUDA context current";
    return FALSE;
  }
  /* The frame's gray read where it lies, the element's stream (the rules'
   * and the figures') waiting for the binarizer's work on the device. */
  void *stream = self->cuda->stream;  /* the element's, every class's (made at start) */
  const uint8_t *device_gray = vgst::device_gray_of (GST_VG_ANALYZER (self), gray, self->context, stream);
  /* The far rings' figures queued first: they need nothing from the line
   * rules, and the rules' wait then covers them (their collect finds them
   * done). */
  bool ok = true;
  if (!cuda.rings.empty ()) {
    cuda.figures_launched = true;
    ok = cuda.figures.launch (gray.data, int (gray.step), gray.cols, gray.rows, cuda.rings,
        params.min_contrast, cuda.bank, cuda.valid, cuda.correlations, error, device_gray);
    /* The blurred comparison for every far ring at once: the matcher asks
     * only for those no other rule accepts, but one launch is cheaper than
     * a launch a ring. */
    if (ok && cuda.with_blurred)
      ok = cuda.figures.launch_blurred (gray.data, int (gray.step), gray.cols, gray.rows, cuda.rings,
          params.min_contrast, cuda.blurred_bank, cuda.blurred_valid, cuda.blurred_correlations, error,
          device_gray, true);
  }
  if (ok && joined) {
    /* The regions and settings from the ellipses; the lines the joiner's. */
    static const std::vector<vg::JoinedLine> no_lines;
    static const std::vector<vg::Intersection> no_intersections;
    vg::cuda::pack_match (no_lines, no_intersections, ellipses, gray.size (), params, cuda.pack);
    ok = cuda.line_rules.run_joined (cuda.pack, joined->frame->on_device (), gray.data, int (gray.step),
        device_gray, cuda.answers, error);
    if (ok)
      cuda.joined = joined;
  }
  if (!ok && cuda.figures_launched) {  /* nothing left in flight */
    std::string ignored;
    cuda.figures.collect (ignored);
    cuda.figures_launched = false;
  }
  gst_cuda_context_pop (nullptr);
  return ok;
}

/* vgpatternmatcher's second hook, with the meta's lines read: the line
 * rules (on those lines, unless they ran on the device on the joiner's),
 * the figures collected, then the matcher's questions answered from them. */
static gboolean
cuda_figures (GstVgPatternMatcher * matcher, const vg::MatchParams & params, const cv::Mat & gray,
    const std::vector<vg::Ellipse> & ellipses, const std::vector<vg::JoinedLine> & lines,
    const std::vector<vg::Intersection> & intersections, vg::FigureFunc & figure, vg::FigureFunc & blurred,
    vg::RulesFunc & rules, std::string & error)
{
  auto *self = GST_VG_CUDA_PATTERN_MATCHER (matcher);
  CudaFigureState & cuda = *self->cuda;
  /* The device's rules stand when the meta's lines are what they read
   * (its resolve took the device's answer, not the CPU's join). */
  const bool ruled = cuda.joined && cuda.joined->from_device;
  if (cuda.joined && !ruled)
    GST_INFO_OBJECT (self, "the joiner's lines were the CPU's this frame: the line rules run on them");
  bool ok = true;
  std::string figure_error;
  bool figures_ok = true;
  if (!ruled || cuda.figures_launched) {
    if (!gst_cuda_context_push (self->context)) {
      error = "could not make the CUDA context current";
      return FALSE;
    }
    if (!ruled) {
      /* The line rules for every region (the rings' and the whole frame's) in one launch. */
      void *stream = self->cuda->stream;
      const uint8_t *device_gray = vgst::device_gray_of (GST_VG_ANALYZER (self), gray, self->context, stream);
      vg::cuda::pack_match (lines, intersections, ellipses, gray.size (), params, cuda.pack);
      ok = cuda.line_rules.run (cuda.pack, gray.data, int (gray.step), device_gray, cuda.answers, error);
    }
    /* Collected whatever the rules' answer (nothing left in flight). */
    if (cuda.figures_launched)
      figures_ok = cuda.figures.collect (figure_error);
    cuda.figures_launched = false;
    gst_cuda_context_pop (nullptr);
  }
  if (!ok)
    return FALSE;
  if (!figures_ok) {
    error = figure_error;
    return FALSE;
  }
  std::string why;
  if (vg::cuda::unpack_match (cuda.pack, cuda.answers.data (), cuda.ruled, &why,
          ruled ? int (intersections.size ()) : -1))
    rules = [&cuda] { return std::move (cuda.ruled); };  /* asked once a frame */
  else  /* left empty: the CPU's rules this frame */
    GST_WARNING_OBJECT (self, "the line rules on the CPU this frame: the device's answer: %s", why.c_str ());
  /* The matcher's ring -> its row of correlations; -1 (and an error) for a
   * ring that is not a far ring: vg::PatternMatcher compares only those. */
  const std::vector<vg::Ellipse> *rings = &ellipses;
  auto row_of = [self, &cuda, rings] (const vg::Ellipse & ring) {
    const long e = long (&ring - rings->data ());
    const int row = e >= 0 && size_t (e) < cuda.row_of.size ()? cuda.row_of[size_t (e)] : -1;
    if (row < 0)
      GST_ERROR_OBJECT (self, "asked for a ring that is not a far ring: no figure");
    return row;
  };
  figure = [&cuda, row_of] (const vg::Ellipse & ring, bool cross, bool triangles)
      -> std::optional<vg::FigureMatch> {
    const int row = row_of (ring);
    if (row < 0)
      return std::nullopt;
    return vg::cuda::figure_from_row (ring, cuda.valid[size_t (row)] != 0,
        cuda.correlations.data () + size_t (row) * size_t (cuda.bank.count), cross, triangles);
  };
  if (!cuda.with_blurred)
    return TRUE;
  blurred = [&cuda, row_of] (const vg::Ellipse & ring, bool cross, bool triangles)
      -> std::optional<vg::FigureMatch> {
    const int row = row_of (ring);
    if (row < 0)
      return std::nullopt;
    return vg::cuda::blurred_figure_from_row (ring, cuda.blurred_valid[size_t (row)] != 0,
        cuda.blurred_correlations.data () + size_t (row) * size_t (cuda.blurred_bank.count), cuda.blurred_bank,
        cross, triangles);
  };
  return TRUE;
}

static void
gst_vg_cuda_pattern_matcher_class_init (GstVgCudaPatternMatcherClass * klass)
{
  auto *gobject_class = G_OBJECT_CLASS (klass);
  auto *element_class = GST_ELEMENT_CLASS (klass);

  gst_vg_cuda_pattern_matcher_install_plumbing (gobject_class);
  gst_vg_cuda_pattern_matcher_install_frame_on_device (GST_VG_ANALYZER_CLASS (klass));
  gst_element_class_set_static_metadata (element_class, "vguide pattern matcher (CUDA)",
      "Filter/Analyzer/Video",
      "vgpatternmatcher with the line rules (every region's cross and triangles) and the far rings' "
      "figure comparisons (every rotation of both drawings, sharp and seen through blur) on the GPU, "
      "on vgcudalinejoiner's lines where they lie (one wait a frame for both): "
      "the same properties, the same detections on the analysis meta", "vguide");
}

static void
gst_vg_cuda_pattern_matcher_init (GstVgCudaPatternMatcher * self)
{
  self->device_id = -1;
  self->context = nullptr;
  self->cuda = nullptr;
  gst_vg_pattern_matcher_set_launch_func (GST_VG_PATTERN_MATCHER (self), cuda_launch);
  gst_vg_pattern_matcher_set_figure_func (GST_VG_PATTERN_MATCHER (self), cuda_figures);
}
