/* What the CUDA elements share (built only with CUDA): the GstCudaContext
 * at start, with the errors a user can act on, and a mapped frame as the
 * CUDA stages take it. */
#pragma once

#include <gst/cuda/gstcudacontext.h>
#include <gst/video/video.h>

#include "cuda_binarize.h"
#include "vgcommon.h"
#include "vgdevicememory.h"
#include "gstvganalyzer.h"

#include <memory>

#include <gst/base/gstbasetransform.h>
#include <gst/cuda/gstcudautils.h>

namespace vgst {

/* What a CUDA element keeps from start to stop (the twin plumbing's State
 * derives from it): its one CUDA stream (issue 4: one a element), which
 * every stage class of the element queues its work on. Made at start in the
 * element's context, handed to the classes (share_stream, each class's
 * use_stream); destroyed after them (this base is destroyed last), with the
 * context current. */
struct CudaElementState {
  void *stream = nullptr;  /* a cudaStream_t */
  CudaElementState () = default;
  CudaElementState (const CudaElementState &) = delete;
  CudaElementState & operator= (const CudaElementState &) = delete;
  virtual ~CudaElementState ();
  virtual void share_stream () = 0;
};

/* Makes `state`'s stream in `context` and hands it to its classes; false
 * with `error` when the stream cannot be made. */
bool cuda_element_stream (GstCudaContext * context, CudaElementState & state, std::string & error);

/* Loads libcuda and finds (or shares, through gst.cuda.context) the device's
 * context. On failure posts an element error naming `cpu_twin` (what to use
 * instead) and returns false. */
bool cuda_start (GstElement * element, gint device_id, GstCudaContext ** context,
    const char *cpu_twin);

/* The frame as a HostFrame: packed RGB-family formats as they are, GRAY8 and
 * (when `luma_only`) the luma plane of I420/NV12. False for the rest. */
bool cuda_host_frame (GstVideoFrame * frame, bool luma_only, vg::cuda::HostFrame & out);

/* Device memory on `context`'s device for vgst::device_allocator_new: each
 * call pushes the context and pops it after. */
std::shared_ptr<DeviceBackend> cuda_device_backend (GstCudaContext * context);

/* The frame being analysed on the device, when a CUDA stage before left it
 * there in `context` (device_gray_find) and `gray` is the whole of it; else nullptr (the
 * stage uploads `gray` itself: a search region's view, or no CUDA stage
 * before). */
const uint8_t *device_gray_of (GstVgAnalyzer * analyzer, const cv::Mat & gray, GstCudaContext * context,
    void *stream);

/* For the CUDA twins after the binarizer (GstVgAnalyzer's device_map_flags
 * and host_gray): a frame in CUDA memory of `context` that carries the gray
 * a CUDA stage before it left on the device (vgcudabinarize) is mapped on
 * the device, so nothing of it is copied down unless the element reads the
 * gray on the host, and then the gray alone (its device memory, copied down
 * once for every stage that reads it); any other frame is mapped for the
 * CPU as before. */
GstMapFlags frame_on_device_flags (GstVgAnalyzer * analyzer, GstBuffer * buffer, GstCudaContext * context);
GstMemory *frame_gray_for_host (GstVgAnalyzer * analyzer, GstBuffer * buffer, GstCudaContext * context);

/* The meta's mask on the device, when a CUDA stage left it there in
 * `context`, the frame's size (`frame`) and packed; else nullptr (the stage
 * uploads the host's copy: a CPU binarize's mask, or one to rescale). */
const uint8_t *device_mask_of (const VgAnalysisMeta * meta, cv::Size frame, GstCudaContext * context,
    void *stream);
/* Both: `stream` is the reader's (the cudaStream_t its work on the image is
 * queued on, with `context` current): that work waits, on the device, for
 * the writer's (vgcudabinarize's stream: nothing waits on the host). A
 * null stream: the host waits for the writer's work. */

}  // namespace vgst

/* The plumbing of a CUDA twin that derives from its CPU element, for an
 * instance with `gint device_id; GstCudaContext *context; State *cuda;` and
 * a PROP_DEVICE_ID property: the property (the parent's others chained up),
 * the pad templates that also take CUDA memory,
 * the shared context (set_context, the context query), start (the context,
 * a fresh State, then the parent's start) and stop (the State freed in its
 * context, then the parent's stop). `prefix` names the type's functions
 * (gst_vg_cuda_lane_finder), CAST its cast macro. */
/* The two analyzer hooks above for a twin `prefix` (an instance with
 * `GstCudaContext *context`): prefix##_install_frame_on_device (class). */
#define VG_CUDA_TWIN_FRAME_ON_DEVICE(prefix, CAST)                                               \
  static GstMapFlags prefix##_device_map_flags (GstVgAnalyzer * analyzer, GstBuffer * buffer)  \
  {                                                                                            \
    return vgst::frame_on_device_flags (analyzer, buffer, CAST (analyzer)->context);           \
  }                                                                                            \
  static GstMemory *prefix##_host_gray (GstVgAnalyzer * analyzer, GstBuffer * buffer)          \
  {                                                                                            \
    return vgst::frame_gray_for_host (analyzer, buffer, CAST (analyzer)->context);             \
  }                                                                                            \
  static void prefix##_install_frame_on_device (GstVgAnalyzerClass * klass)                     \
  {                                                                                            \
    klass->device_map_flags = GST_DEBUG_FUNCPTR (prefix##_device_map_flags);                    \
    klass->host_gray = GST_DEBUG_FUNCPTR (prefix##_host_gray);                                  \
  }

/* The gpu-allocations property's blurb (every CUDA element's). */
#define VG_GPU_ALLOCATIONS_BLURB                                                                 \
  "How often this element has asked CUDA for device or page-locked memory, an event or a "      \
  "stream while analysing frames since it started; its buffers grow only and are kept, so "     \
  "after the first frames (the frame's size reached, the frames in flight held) it stays "      \
  "put (read-only, default 0)"

#define VG_CUDA_TWIN_PLUMBING(prefix, CAST, State, cpu_twin)                                     \
  static void prefix##_set_property (GObject * object, guint prop_id, const GValue * value,     \
      GParamSpec * pspec)                                                                     \
  {                                                                                            \
    auto *self = CAST (object);                                                                \
    if (prop_id != PROP_DEVICE_ID) {                                                           \
      G_OBJECT_CLASS (prefix##_parent_class)->set_property (object, prop_id, value, pspec);   \
      return;                                                                                  \
    }                                                                                          \
    GST_OBJECT_LOCK (self);                                                                    \
    self->device_id = g_value_get_int (value);                                                 \
    GST_OBJECT_UNLOCK (self);                                                                  \
  }                                                                                            \
  static void prefix##_get_property (GObject * object, guint prop_id, GValue * value,           \
      GParamSpec * pspec)                                                                     \
  {                                                                                            \
    auto *self = CAST (object);                                                                \
    if (prop_id == PROP_DEVICE_ID + 1 || prop_id == PROP_DEVICE_ID + 2) {                      \
      GST_OBJECT_LOCK (self);                                                                  \
      g_value_set_uint64 (value, prop_id == PROP_DEVICE_ID + 1 ? self->gpu_waits               \
          : self->gpu_allocations);                                                            \
      GST_OBJECT_UNLOCK (self);                                                                \
      return;                                                                                  \
    }                                                                                          \
    if (prop_id != PROP_DEVICE_ID) {                                                           \
      G_OBJECT_CLASS (prefix##_parent_class)->get_property (object, prop_id, value, pspec);   \
      return;                                                                                  \
    }                                                                                          \
    GST_OBJECT_LOCK (self);                                                                    \
    g_value_set_int (value, self->device_id);                                                  \
    GST_OBJECT_UNLOCK (self);                                                                  \
  }                                                                                            \
  static void prefix##_set_context (GstElement * element, GstContext * context)                 \
  {                                                                                            \
    auto *self = CAST (element);                                                               \
    gst_cuda_handle_set_context (element, context, self->device_id, &self->context);           \
    GST_ELEMENT_CLASS (prefix##_parent_class)->set_context (element, context);                 \
  }                                                                                            \
  static gboolean prefix##_query (GstBaseTransform * trans, GstPadDirection direction,          \
      GstQuery * query)                                                                       \
  {                                                                                            \
    auto *self = CAST (trans);                                                                 \
    if (GST_QUERY_TYPE (query) == GST_QUERY_CONTEXT                                            \
        && gst_cuda_handle_context_query (GST_ELEMENT (self), query, self->context))           \
      return TRUE;                                                                             \
    return GST_BASE_TRANSFORM_CLASS (prefix##_parent_class)->query (trans, direction, query);  \
  }                                                                                            \
  static gboolean prefix##_start (GstBaseTransform * trans)                                     \
  {                                                                                            \
    auto *self = CAST (trans);                                                                 \
    GST_OBJECT_LOCK (self);                                                                    \
    const gint device_id = self->device_id;                                                    \
    GST_OBJECT_UNLOCK (self);                                                                  \
    if (!vgst::cuda_start (GST_ELEMENT (self), device_id, &self->context, cpu_twin))           \
      return FALSE;                                                                            \
    auto *parent = GST_BASE_TRANSFORM_CLASS (prefix##_parent_class);                           \
    if (parent->start && !parent->start (trans)) {  /* no stop follows a failed start */      \
      gst_clear_object (&self->context);                                                       \
      return FALSE;                                                                            \
    }                                                                                          \
    delete self->cuda;                                                                         \
    self->cuda = new State ();                                                                 \
    GST_OBJECT_LOCK (self);                                                                    \
    self->gpu_waits = 0;                                                                       \
    self->gpu_allocations = 0;                                                                 \
    GST_OBJECT_UNLOCK (self);                                                                  \
    std::string stream_error;                                                                  \
    if (!vgst::cuda_element_stream (self->context, *self->cuda, stream_error)) {               \
      GST_ELEMENT_ERROR (self, RESOURCE, FAILED, ("%s: %s", GST_ELEMENT_NAME (self),           \
          stream_error.c_str ()), (nullptr));                                                  \
      delete self->cuda;  /* nothing of it on the device yet */                                \
      self->cuda = nullptr;                                                                    \
      if (parent->stop)                                                                        \
        parent->stop (trans);                                                                  \
      gst_clear_object (&self->context);                                                       \
      return FALSE;                                                                            \
    }                                                                                          \
    return TRUE;                                                                               \
  }                                                                                            \
  static gboolean prefix##_stop (GstBaseTransform * trans)                                      \
  {                                                                                            \
    auto *self = CAST (trans);                                                                 \
    if (self->cuda) {                                                                          \
      /* Device memory is freed in the context it was allocated in; when     \
       * that context cannot be made current, it is left (freed elsewhere,   \
       * it would reach another context or make the device's primary one). */ \
      if (!self->context) {                                                                    \
        delete self->cuda;                                                                     \
      } else if (gst_cuda_context_push (self->context)) {                                      \
        delete self->cuda;                                                                     \
        gst_cuda_context_pop (nullptr);                                                        \
      } else {                                                                                 \
        GST_WARNING_OBJECT (self, "could not make the CUDA context current: its device memory is left"); \
      }                                                                                        \
      self->cuda = nullptr;                                                                    \
    }                                                                                          \
    gst_clear_object (&self->context);                                                         \
    auto *parent = GST_BASE_TRANSFORM_CLASS (prefix##_parent_class);                           \
    return parent->stop ? parent->stop (trans) : TRUE;                                         \
  }                                                                                            \
  /* The frame's analysis, its waits for the GPU and its allocations counted (this           \
   * thread's). */                                                                             \
  static GstFlowReturn prefix##_analyze (GstVgAnalyzer * analyzer, GstVideoFrame * frame,      \
      VgAnalysisMeta * meta)                                                                   \
  {                                                                                            \
    auto *self = CAST (analyzer);                                                              \
    const unsigned long long before = vg::cuda::host_waits ();                                 \
    const unsigned long long allocated = vg::cuda::device_allocations ();                      \
    const GstFlowReturn r = GST_VG_ANALYZER_CLASS (prefix##_parent_class)->analyze (analyzer,  \
        frame, meta);                                                                          \
    const unsigned long long waits = vg::cuda::host_waits () - before;                         \
    const unsigned long long allocations = vg::cuda::device_allocations () - allocated;        \
    GST_OBJECT_LOCK (self);                                                                    \
    self->gpu_waits += waits;                                                                  \
    self->gpu_allocations += allocations;                                                      \
    GST_OBJECT_UNLOCK (self);                                                                  \
    return r;                                                                                  \
  }                                                                                            \
  static void prefix##_install_plumbing (GObjectClass * gobject_class)                          \
  {                                                                                            \
    gobject_class->set_property = prefix##_set_property;                                       \
    gobject_class->get_property = prefix##_get_property;                                       \
    g_object_class_install_property (gobject_class, PROP_DEVICE_ID + 1,                        \
        g_param_spec_uint64 ("gpu-waits", "GPU waits",                                         \
            "How often this element has waited for the GPU since it started (its host waits: " \
            "a stream or an event synchronised with work still running)", 0, G_MAXUINT64, 0,  \
            GParamFlags (G_PARAM_READABLE | G_PARAM_STATIC_STRINGS)));                         \
    g_object_class_install_property (gobject_class, PROP_DEVICE_ID + 2,                        \
        g_param_spec_uint64 ("gpu-allocations", "GPU allocations", VG_GPU_ALLOCATIONS_BLURB,  \
            0, G_MAXUINT64, 0, GParamFlags (G_PARAM_READABLE | G_PARAM_STATIC_STRINGS)));      \
    GST_VG_ANALYZER_CLASS (gobject_class)->analyze = GST_DEBUG_FUNCPTR (prefix##_analyze);    \
    g_object_class_install_property (gobject_class, PROP_DEVICE_ID,                            \
        vgst::param_int ("device-id", "Device id",                                             \
            "The CUDA device to use (-1 = the first, or the one a shared gst.cuda.context "   \
            "names)", -1, G_MAXINT - 1, -1));                                                  \
    GST_ELEMENT_CLASS (gobject_class)->set_context = GST_DEBUG_FUNCPTR (prefix##_set_context); \
    gst_vg_analyzer_class_add_device_templates (GST_ELEMENT_CLASS (gobject_class));            \
    GST_BASE_TRANSFORM_CLASS (gobject_class)->start = GST_DEBUG_FUNCPTR (prefix##_start);      \
    GST_BASE_TRANSFORM_CLASS (gobject_class)->stop = GST_DEBUG_FUNCPTR (prefix##_stop);        \
    GST_BASE_TRANSFORM_CLASS (gobject_class)->query = GST_DEBUG_FUNCPTR (prefix##_query);      \
  }
