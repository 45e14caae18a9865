#include "vgcudacommon.h"

#include "vgcommon.h"

#include <gst/cuda/gstcudaloader.h>
#include <gst/cuda/gstcudamemory.h>
#include <gst/cuda/gstcudautils.h>

#include <cuda_runtime.h>

namespace vgst {

bool
cuda_start (GstElement * element, gint device_id, GstCudaContext ** context, const char *cpu_twin)
{
  if (!gst_cuda_load_library ()) {
    GST_ELEMENT_ERROR (element, LIBRARY, INIT,
        ("%s: no CUDA driver (libcuda could not be loaded): use %s", GST_ELEMENT_NAME (element),
            cpu_twin), (nullptr));
    return false;
  }
  if (!gst_cuda_ensure_element_context (element, device_id, context)) {
    GST_ELEMENT_ERROR (element, LIBRARY, INIT,
        ("%s: no CUDA device %d answers: use %s", GST_ELEMENT_NAME (element), device_id,
            cpu_twin), (nullptr));
    return false;
  }
  return true;
}

bool
cuda_host_frame (GstVideoFrame * frame, bool luma_only, vg::cuda::HostFrame & out)
{
  const vg::FrameView view = frame_view (frame);
  out.width = view.width;
  out.height = view.height;
  out.data = view.planes[0];
  out.stride = view.strides[0];
  switch (view.layout) {
    case vg::PixelLayout::Gray8: out.layout = vg::cuda::FrameLayout::Gray8; return true;
    case vg::PixelLayout::I420: case vg::PixelLayout::NV12:
      out.layout = vg::cuda::FrameLayout::Gray8;  /* the luma plane */
      return luma_only;
    case vg::PixelLayout::RGB: out.layout = vg::cuda::FrameLayout::RGB; return true;
    case vg::PixelLayout::BGR: out.layout = vg::cuda::FrameLayout::BGR; return true;
    case vg::PixelLayout::RGBA: case vg::PixelLayout::RGBx:
      out.layout = vg::cuda::FrameLayout::RGBA; return true;
    case vg::PixelLayout::BGRA: case vg::PixelLayout::BGRx:
      out.layout = vg::cuda::FrameLayout::BGRA; return true;
  }
  return false;
}

namespace {

class CudaBackend : public DeviceBackend {
 public:
  explicit CudaBackend (GstCudaContext * context) : context_ (GST_CUDA_CONTEXT (gst_object_ref (context))) {}
  ~CudaBackend () override { gst_object_unref (context_); }

  void *alloc (size_t bytes, std::string & error) override {
    void *p = nullptr;
    if (!gst_cuda_context_push (context_)) {
      error = "could not make the CUDA context current";
      return nullptr;
    }
    vg::cuda::count_device_allocation ();
    if (cudaError_t err = cudaMalloc (&p, bytes); err != cudaSuccess) {
      error = std::string ("cudaMalloc: ") + cudaGetErrorString (err);
      p = nullptr;
    }
    gst_cuda_context_pop (nullptr);
    return p;
  }

  void free (void *device) override {
    /* Freed in the context it was allocated in; when that cannot be made
     * current, left (freed elsewhere, it would reach another context). */
    if (!gst_cuda_context_push (context_)) {
      GST_WARNING ("could not make the CUDA context current: a device memory is left");
      return;
    }
    cudaFree (device);
    gst_cuda_context_pop (nullptr);
  }

  bool download (void *host, const void *device, size_t bytes, std::string & error) override {
    if (!gst_cuda_context_push (context_)) {
      error = "could not make the CUDA context current";
      return false;
    }
    const cudaError_t err = cudaMemcpy (host, device, bytes, cudaMemcpyDeviceToHost);
    gst_cuda_context_pop (nullptr);
    if (err != cudaSuccess) {
      error = std::string ("cudaMemcpy: ") + cudaGetErrorString (err);
      return false;
    }
    return true;
  }

  /* A fence is an event (no timing: the cheapest to record and wait for). */
  void *fence_new (std::string & error) override {
    cudaEvent_t event = nullptr;
    vg::cuda::count_device_allocation ();
    if (!in_context ("cudaEventCreate", error, [&] { return cudaEventCreateWithFlags (&event, cudaEventDisableTiming); }))
      return nullptr;
    return event;
  }

  void fence_free (void *fence) override {
    std::string error;
    if (!in_context ("cudaEventDestroy", error, [&] { return cudaEventDestroy (static_cast<cudaEvent_t> (fence)); }))
      GST_WARNING ("%s", error.c_str ());
  }

  bool fence_record (void *fence, void *stream, std::string & error) override {
    return in_context ("cudaEventRecord", error, [&] {
      return cudaEventRecord (static_cast<cudaEvent_t> (fence), static_cast<cudaStream_t> (stream));
    });
  }

  bool fence_wait (void *fence, void *stream, std::string & error) override {
    return in_context ("cudaStreamWaitEvent", error, [&] {
      return cudaStreamWaitEvent (static_cast<cudaStream_t> (stream), static_cast<cudaEvent_t> (fence), 0);
    });
  }

  bool fence_sync (void *fence, std::string & error) override {
    return in_context ("cudaEventSynchronize", error, [&] {
      const auto event = static_cast<cudaEvent_t> (fence);
      cudaError_t err = cudaEventQuery (event);
      if (err == cudaErrorNotReady) {  /* still running: a host wait */
        (void) cudaGetLastError ();
        vg::cuda::count_host_wait ();
        err = cudaEventSynchronize (event);
      }
      return err;
    });
  }

  gconstpointer owner () const override { return context_; }

 private:
  /* `call` with the context current; false with `error` naming `what`. */
  template <class Call>
  bool in_context (const char *what, std::string & error, Call call) {
    if (!gst_cuda_context_push (context_)) {
      error = "could not make the CUDA context current";
      return false;
    }
    const cudaError_t err = call ();
    gst_cuda_context_pop (nullptr);
    if (err != cudaSuccess) {
      error = std::string (what) + ": " + cudaGetErrorString (err);
      return false;
    }
    return true;
  }

  GstCudaContext *context_;
};

}  // namespace

CudaElementState::~CudaElementState ()
{
  /* The stages (the derived state's members) are gone: nothing else queues
   * on it. The twin plumbing's stop deletes the state with the context current. */
  if (stream)
    cudaStreamDestroy (static_cast<cudaStream_t> (stream));
}

bool
cuda_element_stream (GstCudaContext * context, CudaElementState & state, std::string & error)
{
  if (!gst_cuda_context_push (context)) {
    error = "could not make the CUDA context current";
    return false;
  }
  cudaStream_t stream = nullptr;
  vg::cuda::count_device_allocation ();
  const cudaError_t err = cudaStreamCreateWithFlags (&stream, cudaStreamNonBlocking);
  gst_cuda_context_pop (nullptr);
  if (err != cudaSuccess) {
    error = std::string ("cudaStreamCreate: ") + cudaGetErrorString (err);
    return false;
  }
  state.stream = stream;
  state.share_stream ();
  return true;
}

std::shared_ptr<DeviceBackend>
cuda_device_backend (GstCudaContext * context)
{
  return std::make_shared<CudaBackend> (context);
}

namespace {

/* A reader's stream could not be made to wait: the stage uploads its own copy. */
const uint8_t *
not_waited (const char *what, const std::string & error)
{
  GST_WARNING ("the %s is read from the host this frame: %s", what, error.c_str ());
  return nullptr;
}

}  // namespace

const uint8_t *
device_gray_of (GstVgAnalyzer * analyzer, const cv::Mat & gray, GstCudaContext * context, void *stream)
{
  /* A search region's view is smaller than the frame: no gray of its size. */
  GstBuffer *buffer = gst_vg_analyzer_current_buffer (analyzer);
  if (!buffer)
    return nullptr;
  if (!stream)
    return static_cast<const uint8_t *> (device_gray_find (buffer, gray.cols, gray.rows, context));
  std::string error;
  const void *p = device_gray_find_on (buffer, gray.cols, gray.rows, context, stream, error);
  return p || error.empty () ? static_cast<const uint8_t *> (p) : not_waited ("frame's gray", error);
}

GstMapFlags
frame_on_device_flags (GstVgAnalyzer * analyzer, GstBuffer * buffer, GstCudaContext * context)
{
  const guint n = gst_buffer_n_memory (buffer);
  if (!context || n == 0)
    return GstMapFlags (0);
  for (guint i = 0; i < n; ++i) {
    GstMemory *memory = gst_buffer_peek_memory (buffer, i);
    if (!gst_is_cuda_memory (memory) || GST_CUDA_MEMORY_CAST (memory)->context != context)
      return GstMapFlags (0);
  }
  const GstVideoInfo & info = GST_VIDEO_FILTER (analyzer)->in_info;
  return device_gray_present (buffer, GST_VIDEO_INFO_WIDTH (&info), GST_VIDEO_INFO_HEIGHT (&info), context)
      ? GstMapFlags (GST_MAP_CUDA) : GstMapFlags (0);
}

GstMemory *
frame_gray_for_host (GstVgAnalyzer * analyzer, GstBuffer * buffer, GstCudaContext * context)
{
  const GstVideoInfo & info = GST_VIDEO_FILTER (analyzer)->in_info;
  return device_gray_memory (buffer, GST_VIDEO_INFO_WIDTH (&info), GST_VIDEO_INFO_HEIGHT (&info), context);
}

const uint8_t *
device_mask_of (const VgAnalysisMeta * meta, cv::Size frame, GstCudaContext * context, void *stream)
{
  GstBuffer *buffer = nullptr;
  gint width = 0, height = 0, stride = 0;
  if (!vg_analysis_meta_get_mask (meta, &buffer, &width, &height, &stride, nullptr, nullptr) || !buffer
      || width != frame.width || height != frame.height || stride != width || gst_buffer_n_memory (buffer) != 1
      || gst_buffer_get_size (buffer) < gsize (width) * gsize (height))
    return nullptr;
  GstMemory *memory = gst_buffer_peek_memory (buffer, 0);
  if (!stream)
    return static_cast<const uint8_t *> (device_memory_pointer_in (memory, context));
  std::string error;
  const void *p = device_memory_pointer_on (memory, context, stream, error);
  return p || error.empty () ? static_cast<const uint8_t *> (p) : not_waited ("mask", error);
}

}  // namespace vgst
