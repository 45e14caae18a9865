// vgcudabinarize: stage 1 on the GPU, a drop-in for vgbinarize (the same
// properties and defaults, the same mask on the analysis meta). The frame is
// uploaded once; gray, blur, the threshold's statistics and the mask run on
// the element's own CUDA stream (cuda/cuda_binarize.h), in the GstCudaContext
// shared through the "gst.cuda.context" GstContext (pushed and popped around
// the work, never cudaSetDevice). Nothing is copied back and nothing waits
// for the GPU: the mask (the meta's) and the frame's gray stay in device
// memories marked written by the element's stream; a CUDA stage after it
// reads them there, its stream waiting for that work on the device, and a
// CPU stage gets the mask copied down once, the host waiting then. A frame
// in CUDA memory is the one wait: for its copy (its memory may go back to
// its pool with its buffer). mode=lanes
// makes vgbinarize's lane-paint mask instead (cuda/cuda_lanes.h: HSV ranges,
// ridge and gradient bits, 255 where any is set).
//
// Registered whenever the plugin was built with CUDA. Without a driver or a
// device, starting it fails with a message that says so and points to
// vgbinarize or vglandingdetector device=cpu.
#include "elements.h"
#include "gstvganalyzer.h"
#include "vgcommon.h"
#include "vgcudacommon.h"

#include "cuda_binarize.h"

#include <cuda_runtime.h>
#include "lane_plan.h"
#include "vglanecommon.h"
#include "vision/binarize.h"

#include <gst/cuda/gstcudacontext.h>
#include <gst/cuda/gstcudaloader.h>
#include <gst/cuda/gstcudamemory.h>
#include <gst/cuda/gstcudautils.h>

#include <memory>
#include <string>

GST_DEBUG_CATEGORY_STATIC (gst_vg_cuda_binarize_debug);
#define GST_CAT_DEFAULT gst_vg_cuda_binarize_debug

#define GST_TYPE_VG_CUDA_BINARIZE (gst_vg_cuda_binarize_get_type ())
G_DECLARE_FINAL_TYPE (GstVgCudaBinarize, gst_vg_cuda_binarize, GST, VG_CUDA_BINARIZE, GstVgAnalyzer)

/* The CPU stage's defaults: one source of truth. */
static constexpr vg::BinarizeParams kDefaults{};

enum {
  PROP_0,
  PROP_BINARIZE_FIRST,  /* blur-size .. invert, as vgbinarize: vgcommon.h */
  PROP_BINARIZE_LAST = PROP_BINARIZE_FIRST + vgst::kBinarizePropertyCount - 1,
  PROP_MODE,
  PROP_DEVICE_ID,
  PROP_LANE_MASK_FIRST,  /* white-s-max .. gradient-min, as vgbinarize: vglanecommon.h */
  PROP_LANE_MASK_LAST = PROP_LANE_MASK_FIRST + vgst::kLaneMaskPropertyCount - 1,
  PROP_GPU_WAITS,
  PROP_GPU_ALLOCATIONS,
};

struct _GstVgCudaBinarize {
  GstVgAnalyzer parent;

  vg::BinarizeParams settings;  /* under the object lock */
  GstVgBinarizeMode mode;
  vg::LaneMaskOptions lane_mask;
  gint device_id;
  guint64 gpu_waits;  /* since start: the gpu-waits property */
  guint64 gpu_allocations;  /* since start: the gpu-allocations property */

  GstCudaContext *context;
  std::unique_ptr<vg::cuda::CudaBinarizer> *binarizer;  /* C++ state, on the heap */
  vg::cuda::CudaLaneMasks *lanes;                       /* mode=lanes */
  vg::cuda::CudaBinarizeParams built_for;
  GstAllocator *masks;  /* the landing masks' and grays' device memories, pooled; from start to stop */
};

G_DEFINE_TYPE (GstVgCudaBinarize, gst_vg_cuda_binarize, GST_TYPE_VG_ANALYZER);
GST_ELEMENT_REGISTER_DEFINE_WITH_CODE (vgcudabinarize, "vgcudabinarize", GST_RANK_NONE,
    GST_TYPE_VG_CUDA_BINARIZE,
    GST_DEBUG_CATEGORY_INIT (gst_vg_cuda_binarize_debug, "vgcudabinarize", 0,
        "vguide binarize stage on the GPU"));

static bool
same_params (const vg::cuda::CudaBinarizeParams & a, const vg::cuda::CudaBinarizeParams & b)
{
  return a.blur_size == b.blur_size && a.blur_sigma == b.blur_sigma && a.method == b.method
      && a.fixed_threshold == b.fixed_threshold && a.adaptive_block == b.adaptive_block
      && a.adaptive_c == b.adaptive_c && a.adaptive_noise_factor == b.adaptive_noise_factor
      && a.adaptive_max_offset == b.adaptive_max_offset
      && a.invert == b.invert;
}

static void
gst_vg_cuda_binarize_set_property (GObject * object, guint prop_id, const GValue * value,
    GParamSpec * pspec)
{
  auto *self = GST_VG_CUDA_BINARIZE (object);
  GST_OBJECT_LOCK (self);
  switch (prop_id) {
    case PROP_MODE: self->mode = GstVgBinarizeMode (g_value_get_enum (value)); break;
    case PROP_DEVICE_ID: self->device_id = g_value_get_int (value); break;
    default:
      if (!vgst::set_binarize_property (self->settings, PROP_BINARIZE_FIRST, prop_id, value)
          && !vgst::set_lane_mask_property (self->lane_mask, PROP_LANE_MASK_FIRST, prop_id, value))
        G_OBJECT_WARN_INVALID_PROPERTY_ID (object, prop_id, pspec);
      break;
  }
  GST_OBJECT_UNLOCK (self);
}

static void
gst_vg_cuda_binarize_get_property (GObject * object, guint prop_id, GValue * value, GParamSpec * pspec)
{
  auto *self = GST_VG_CUDA_BINARIZE (object);
  GST_OBJECT_LOCK (self);
  switch (prop_id) {
    case PROP_MODE: g_value_set_enum (value, self->mode); break;
    case PROP_DEVICE_ID: g_value_set_int (value, self->device_id); break;
    case PROP_GPU_WAITS: g_value_set_uint64 (value, self->gpu_waits); break;
    case PROP_GPU_ALLOCATIONS: g_value_set_uint64 (value, self->gpu_allocations); break;
    default:
      if (!vgst::get_binarize_property (self->settings, PROP_BINARIZE_FIRST, prop_id, value)
          && !vgst::get_lane_mask_property (self->lane_mask, PROP_LANE_MASK_FIRST, prop_id, value))
        G_OBJECT_WARN_INVALID_PROPERTY_ID (object, prop_id, pspec);
      break;
  }
  GST_OBJECT_UNLOCK (self);
}

/* ---- the shared CUDA context ---- */

static void
gst_vg_cuda_binarize_set_context (GstElement * element, GstContext * context)
{
  auto *self = GST_VG_CUDA_BINARIZE (element);
  gst_cuda_handle_set_context (element, context, self->device_id, &self->context);
  GST_ELEMENT_CLASS (gst_vg_cuda_binarize_parent_class)->set_context (element, context);
}

static gboolean
gst_vg_cuda_binarize_query (GstBaseTransform * trans, GstPadDirection direction, GstQuery * query)
{
  auto *self = GST_VG_CUDA_BINARIZE (trans);
  if (GST_QUERY_TYPE (query) == GST_QUERY_CONTEXT
      && gst_cuda_handle_context_query (GST_ELEMENT (self), query, self->context))
    return TRUE;
  return GST_BASE_TRANSFORM_CLASS (gst_vg_cuda_binarize_parent_class)->query (trans, direction, query);
}

static gboolean
gst_vg_cuda_binarize_start (GstBaseTransform * trans)
{
  auto *self = GST_VG_CUDA_BINARIZE (trans);
  GST_OBJECT_LOCK (self);
  const gint device_id = self->device_id;
  GST_OBJECT_UNLOCK (self);

  if (!vgst::cuda_start (GST_ELEMENT (self), device_id, &self->context,
          "vgbinarize or vglandingdetector device=cpu"))
    return FALSE;
  self->binarizer = new std::unique_ptr<vg::cuda::CudaBinarizer> ();
  self->lanes = new vg::cuda::CudaLaneMasks ();
  GST_OBJECT_LOCK (self);
  self->gpu_waits = 0;
  self->gpu_allocations = 0;
  GST_OBJECT_UNLOCK (self);
  /* Each frame in flight holds two (its mask and its gray). A pipelined
   * detector with a tracker after it has some twenty frames alive at once
   * (a queue of two between each two stages, a frame in each stage, the
   * tracker's and the sink's): the pool keeps what the most frames alive
   * used (it holds no more than that), so that frames alive beyond the last
   * peak do not free and allocate again. */
  self->masks = vgst::device_allocator_new (vgst::cuda_device_backend (self->context), 64);
  return TRUE;
}

static gboolean
gst_vg_cuda_binarize_stop (GstBaseTransform * trans)
{
  auto *self = GST_VG_CUDA_BINARIZE (trans);
  /* Device memory is freed in the context it was allocated in; when that
   * context cannot be made current, it is left (freed elsewhere, it would
   * reach another context or make the device's primary one). */
  const bool pushed = self->context && gst_cuda_context_push (self->context);
  if (self->context && !pushed && (self->binarizer || self->lanes))
    GST_WARNING_OBJECT (self, "could not make the CUDA context current: its device memory is left");
  if (self->binarizer) {
    if (pushed || !self->context) {
      self->binarizer->reset ();
      delete self->binarizer;
    }
    self->binarizer = nullptr;
  }
  if (self->lanes) {
    if (pushed || !self->context)
      delete self->lanes;
    self->lanes = nullptr;
  }
  if (pushed)
    gst_cuda_context_pop (nullptr);
  /* Masks still downstream keep the allocator (and its context) alive. */
  gst_clear_object (&self->masks);
  gst_clear_object (&self->context);
  return TRUE;
}

static vg::cuda::CudaBinarizeParams
cuda_params_of (const vg::BinarizeParams & p)
{
  vg::cuda::CudaBinarizeParams c;
  c.blur_size = p.blur_size;
  c.blur_sigma = p.blur_sigma;
  c.method = p.method == vg::ThresholdMethod::Otsu ? vg::cuda::CudaThreshold::Otsu
      : p.method == vg::ThresholdMethod::Otsu3 ? vg::cuda::CudaThreshold::Otsu3
      : p.method == vg::ThresholdMethod::Fixed ? vg::cuda::CudaThreshold::Fixed
      : vg::cuda::CudaThreshold::Adaptive;
  c.fixed_threshold = p.fixed_threshold;
  c.adaptive_block = p.adaptive_block;
  c.adaptive_c = p.adaptive_c;
  c.adaptive_noise_factor = p.adaptive_noise_factor;
  c.adaptive_max_offset = p.adaptive_max_offset;
  c.invert = p.invert;
  return c;
}

/* A frame in CUDA memory keeps the binarizer's copy of it until its buffer
 * goes (back to its pool, where cudaupload writes a later frame into the
 * same memory): the release waits for that copy, not the binarizer. By
 * then the stages after it have waited for the binarizer's work, so there
 * is nothing left to wait for; without a stage after it that waits, the
 * release is where the host waits. */
struct VgFrameCopyMeta {
  GstMeta meta;
  std::shared_ptr<vg::cuda::FrameCopy> *copy;
  GstCudaContext *context;
};

static GType
vg_frame_copy_meta_api_get_type ()
{
  static GType type = 0;
  static const gchar *tags[] = {nullptr};
  if (g_once_init_enter (&type)) {
    const GType registered = gst_meta_api_type_register ("VgFrameCopyMetaAPI", tags);
    g_once_init_leave (&type, registered);
  }
  return type;
}

static gboolean
vg_frame_copy_meta_init (GstMeta * meta, gpointer, GstBuffer *)
{
  auto *m = reinterpret_cast<VgFrameCopyMeta *> (meta);
  m->copy = nullptr;
  m->context = nullptr;
  return TRUE;
}

static void
vg_frame_copy_meta_free (GstMeta * meta, GstBuffer *)
{
  auto *m = reinterpret_cast<VgFrameCopyMeta *> (meta);
  if (m->copy && m->context && gst_cuda_context_push (m->context)) {
    std::string error;
    if (!(*m->copy)->wait (error))
      GST_WARNING ("vgcudabinarize: %s (a frame's memory goes back to its pool)", error.c_str ());
    delete m->copy;  /* the last holder destroys the event: in its context */
    gst_cuda_context_pop (nullptr);
  } else if (m->copy) {
    GST_WARNING ("vgcudabinarize: could not make the CUDA context current: a frame's copy is not waited for");
    /* Left, not destroyed outside its context. */
  }
  gst_clear_object (&m->context);
}

static const GstMetaInfo *
vg_frame_copy_meta_get_info ()
{
  static const GstMetaInfo *info = nullptr;
  if (g_once_init_enter (&info)) {
    const GstMetaInfo *registered = gst_meta_register (vg_frame_copy_meta_api_get_type (), "VgFrameCopyMeta",
        sizeof (VgFrameCopyMeta), vg_frame_copy_meta_init, vg_frame_copy_meta_free, nullptr);
    g_once_init_leave (&info, registered);
  }
  return info;
}

static GstFlowReturn gst_vg_cuda_binarize_analyze_frame (GstVgAnalyzer * analyzer, GstVideoFrame * frame,
    VgAnalysisMeta * meta);

/* The frame, its waits for the GPU counted (gpu-waits: a landing frame
 * in system memory has none). */
static GstFlowReturn
gst_vg_cuda_binarize_analyze (GstVgAnalyzer * analyzer, GstVideoFrame * frame, VgAnalysisMeta * meta)
{
  auto *self = GST_VG_CUDA_BINARIZE (analyzer);
  const unsigned long long before = vg::cuda::host_waits ();
  const unsigned long long allocated = vg::cuda::device_allocations ();
  const GstFlowReturn r = gst_vg_cuda_binarize_analyze_frame (analyzer, frame, meta);
  const unsigned long long waits = vg::cuda::host_waits () - before;
  const unsigned long long allocations = vg::cuda::device_allocations () - allocated;
  GST_OBJECT_LOCK (self);
  self->gpu_waits += waits;
  self->gpu_allocations += allocations;
  GST_OBJECT_UNLOCK (self);
  return r;
}

static GstFlowReturn
gst_vg_cuda_binarize_analyze_frame (GstVgAnalyzer * analyzer, GstVideoFrame * frame, VgAnalysisMeta * meta)
{
  auto *self = GST_VG_CUDA_BINARIZE (analyzer);
  GST_OBJECT_LOCK (self);
  const vg::BinarizeParams settings = self->settings;
  const GstVgBinarizeMode mode = self->mode;
  const vg::LaneMaskOptions lane_mask = self->lane_mask;
  GST_OBJECT_UNLOCK (self);
  const bool lanes = mode == GST_VG_BINARIZE_MODE_LANES;

  vg::cuda::HostFrame host;
  cv::Mat bgr;
  /* The landing mask reads the luma plane of I420/NV12 as it is; lane paint
   * needs the colours, so those frames go up converted to BGR. */
  if (!vgst::cuda_host_frame (frame, !lanes, host)) {
    bgr = vgst::frame_bgr (frame, bgr);
    host = {vg::cuda::FrameLayout::BGR, bgr.cols, bgr.rows, bgr.data, int (bgr.step)};
  }
  const vg::FrameView view = vgst::frame_view (frame);
  const gsize size = gsize (view.width) * gsize (view.height);
  GstBuffer *mask = nullptr;
  std::string error;
  bool ok = gst_cuda_context_push (self->context);
  if (!ok) {
    error = "could not make the CUDA context current";
  } else if (lanes) {
    mask = gst_buffer_new_allocate (nullptr, size, nullptr);
    vgst::BufferMap map (mask, GST_MAP_WRITE);
    ok = map.ok () && self->lanes->frame_mask (host, vg::cuda::lane_mask_params (lane_mask), map.data (),
        view.width, error);
    if (!map.ok ()) error = "could not map the mask";
    gst_cuda_context_pop (nullptr);
  } else {
    const vg::cuda::CudaBinarizeParams wanted = cuda_params_of (settings);
    if (!*self->binarizer || !same_params (wanted, self->built_for)) {
      *self->binarizer = std::make_unique<vg::cuda::CudaBinarizer> (wanted);
      self->built_for = wanted;
    }
    /* A frame in CUDA memory (cudaupload, a decoder) was mapped on the
     * device: it is read there, nothing goes up. From GStreamer 1.24 on, the
     * element that wrote it may have left that work queued on its own
     * stream: it is waited for first (1.22's memory is written when it
     * arrives). */
    const bool on_device = gst_vg_analyzer_frame_on_device (analyzer);
#if GST_CHECK_VERSION(1, 24, 0)
    if (on_device)
      for (guint i = 0; i < gst_buffer_n_memory (frame->buffer); ++i)
        gst_cuda_memory_sync (GST_CUDA_MEMORY_CAST (gst_buffer_peek_memory (frame->buffer, i)));
#endif
    /* A tracker's search region: the mask only there, as vgbinarize makes
     * it (the gray stays the whole frame's, for the CUDA stages after). */
    const cv::Rect region = gst_vg_analyzer_search_region (meta, cv::Size (view.width, view.height));
    vg::cuda::BinarizeRegion in_region{region.x, region.y, region.width, region.height};
    const vg::cuda::BinarizeRegion *search =
        region.area () < view.width * view.height ? &in_region : nullptr;
    std::shared_ptr<vg::cuda::FrameCopy> copy;
    ok = on_device ? (*self->binarizer)->run_device (host, error, search, &copy)
        : (*self->binarizer)->run (host, error, search);
    if (ok && copy) {
      /* The frame's copy waited for when its buffer goes, not here (a
       * buffer that cannot take the meta: here). */
      auto *m = gst_buffer_is_writable (frame->buffer)
          ? reinterpret_cast<VgFrameCopyMeta *> (gst_buffer_add_meta (frame->buffer, vg_frame_copy_meta_get_info (),
                  nullptr))
          : nullptr;
      if (m) {
        m->copy = new std::shared_ptr<vg::cuda::FrameCopy> (std::move (copy));
        m->context = static_cast<GstCudaContext *> (gst_object_ref (self->context));
      } else {
        ok = copy->wait (error);
      }
    }
    if (ok) {
      /* The mask stays on the GPU, in a device memory of the mask's buffer: a
       * CPU stage that reads it gets it copied down then, once; a CUDA stage
       * reads it where it is. With it, the frame's gray, for the CUDA stages
       * after this one (the frame goes up once a chain); the gray is only a
       * saving: without it they upload it. */
      GstMemory *memory = vgst::device_memory_acquire (self->masks, size, error);
      GstMemory *gray = nullptr;
      if (memory && !vgst::device_gray_present (frame->buffer, view.width, view.height, self->context)) {
        std::string gray_error;
        gray = vgst::device_memory_acquire (self->masks, size, gray_error);
        if (!gray)
          GST_WARNING_OBJECT (self, "the frame's gray stays on the CPU: %s", gray_error.c_str ());
      }
      ok = memory && (*self->binarizer)->copy_out (vgst::device_memory_pointer (memory),
          gray ? vgst::device_memory_pointer (gray) : nullptr, error);
      /* Nothing here waits for the GPU: the memories are marked written by
       * the work queued on the binarizer's stream, and their readers wait
       * for it (a CUDA stage's stream on the device, a CPU stage's copy down
       * on the host). */
      void *stream = ok ? (*self->binarizer)->stream (error) : nullptr;
      const bool copied = ok;
      ok = ok && stream && vgst::device_memory_written (memory, stream, error)
          && (!gray || vgst::device_memory_written (gray, stream, error));
      /* Unmarked, the memories would go back to the pool with their copies
       * still queued: wait for them here. */
      if (copied && !ok) {
        std::string ignored;
        void *own = (*self->binarizer)->stream (ignored);
        if (own)
          cudaStreamSynchronize (static_cast<cudaStream_t> (own));
      }
      if (memory) {
        mask = gst_buffer_new ();
        gst_buffer_append_memory (mask, memory);
      }
      if (ok && gray)
        vgst::device_gray_attach (frame->buffer, gray, view.width, view.height, self->context);
      else if (gray)
        gst_memory_unref (gray);
    }
    /* The level is asked for (a wait for the GPU, in the context) only when it is logged. */
    if (ok && gst_debug_category_get_threshold (GST_CAT_DEFAULT) >= GST_LEVEL_LOG)
      GST_LOG_OBJECT (self, "level %d", (*self->binarizer)->threshold ());
    gst_cuda_context_pop (nullptr);
  }
  if (!ok) {
    if (mask) gst_buffer_unref (mask);
    GST_ELEMENT_ERROR (self, LIBRARY, FAILED, ("%s: %s", GST_ELEMENT_NAME (self), error.c_str ()), (nullptr));
    return GST_FLOW_ERROR;
  }
  if (!vg_analysis_meta_set_mask (meta, mask, view.width, view.height, view.width))
    GST_WARNING_OBJECT (self, "the frame has a mask already (two binarize stages?): kept it");
  gst_buffer_unref (mask);
  vg_analysis_meta_mark_stage (meta, VG_STAGE_BINARIZE);
  return GST_FLOW_OK;
}

/* A landing frame in CUDA memory of this element's context is mapped on the
 * device (its planes are then device pointers: the binarizer reads them
 * there). Lane frames need the CPU's colour conversion for I420/NV12, and
 * memory of another context is not ours to read: those are mapped for the
 * CPU (GstCudaMemory copies them down). */
static GstMapFlags
gst_vg_cuda_binarize_device_map_flags (GstVgAnalyzer * analyzer, GstBuffer * buffer)
{
  auto *self = GST_VG_CUDA_BINARIZE (analyzer);
  GST_OBJECT_LOCK (self);
  const bool lanes = self->mode == GST_VG_BINARIZE_MODE_LANES;
  GST_OBJECT_UNLOCK (self);
  const guint n = gst_buffer_n_memory (buffer);
  if (lanes || !self->context || n == 0)
    return GstMapFlags (0);
  for (guint i = 0; i < n; ++i) {
    GstMemory *memory = gst_buffer_peek_memory (buffer, i);
    if (!gst_is_cuda_memory (memory) || GST_CUDA_MEMORY_CAST (memory)->context != self->context)
      return GstMapFlags (0);
  }
  return GstMapFlags (GST_MAP_CUDA);
}

static void
gst_vg_cuda_binarize_class_init (GstVgCudaBinarizeClass * klass)
{
  auto *gobject_class = G_OBJECT_CLASS (klass);
  auto *element_class = GST_ELEMENT_CLASS (klass);
  auto *trans_class = GST_BASE_TRANSFORM_CLASS (klass);
  auto *analyzer_class = GST_VG_ANALYZER_CLASS (klass);

  gobject_class->set_property = gst_vg_cuda_binarize_set_property;
  gobject_class->get_property = gst_vg_cuda_binarize_get_property;

  /* vgbinarize's properties (the widest blur on the GPU is 31 px). */
  vgst::install_binarize_properties (gobject_class, PROP_BINARIZE_FIRST, 31, "");
  g_object_class_install_property (gobject_class, PROP_MODE,
      vgst::param_enum ("mode", "Mode",
          "What the mask is of: landing-pattern ink, or lane paint (the HSV ranges below), as "
          "vgbinarize", GST_TYPE_VG_BINARIZE_MODE, GST_VG_BINARIZE_MODE_LANDING));
  vgst::install_lane_mask_properties (gobject_class, PROP_LANE_MASK_FIRST, "mode=lanes: ");
  g_object_class_install_property (gobject_class, PROP_DEVICE_ID,
      vgst::param_int ("device-id", "Device id",
          "The CUDA device to use (-1 = the first, or the one a shared gst.cuda.context names)",
          -1, G_MAXINT - 1, -1));
  g_object_class_install_property (gobject_class, PROP_GPU_WAITS,
      g_param_spec_uint64 ("gpu-waits", "GPU waits",
          "How often this element has waited for the GPU since it started (its host waits: a stream "
          "or an event synchronised with work still running)", 0, G_MAXUINT64, 0,
          GParamFlags (G_PARAM_READABLE | G_PARAM_STATIC_STRINGS)));
  g_object_class_install_property (gobject_class, PROP_GPU_ALLOCATIONS,
      g_param_spec_uint64 ("gpu-allocations", "GPU allocations", VG_GPU_ALLOCATIONS_BLURB, 0, G_MAXUINT64, 0,
          GParamFlags (G_PARAM_READABLE | G_PARAM_STATIC_STRINGS)));

  element_class->set_context = GST_DEBUG_FUNCPTR (gst_vg_cuda_binarize_set_context);
  gst_element_class_set_static_metadata (element_class, "vguide binarize (CUDA)",
      "Filter/Analyzer/Video",
      "Landing stage 1 on the GPU: grayscale, blur and threshold; the mask on the analysis "
      "meta, as vgbinarize", "vguide");

  trans_class->start = GST_DEBUG_FUNCPTR (gst_vg_cuda_binarize_start);
  trans_class->stop = GST_DEBUG_FUNCPTR (gst_vg_cuda_binarize_stop);
  trans_class->query = GST_DEBUG_FUNCPTR (gst_vg_cuda_binarize_query);
  analyzer_class->analyze = GST_DEBUG_FUNCPTR (gst_vg_cuda_binarize_analyze);
  analyzer_class->device_map_flags = GST_DEBUG_FUNCPTR (gst_vg_cuda_binarize_device_map_flags);
  gst_vg_analyzer_class_add_device_templates (element_class);
}

static void
gst_vg_cuda_binarize_init (GstVgCudaBinarize * self)
{
  self->settings = kDefaults;
  self->mode = GST_VG_BINARIZE_MODE_LANDING;
  self->lane_mask = vg::LaneMaskOptions ();
  self->lanes = nullptr;
  self->device_id = -1;
  self->context = nullptr;
  self->binarizer = nullptr;
  self->masks = nullptr;
}
