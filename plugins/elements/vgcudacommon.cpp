#include "vgcudacommon.h"

#include "vgcommon.h"

#include <gst/cuda/gstcudaloader.h>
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

  gconstpointer owner () const override { return context_; }

 private:
  GstCudaContext *context_;
};

}  // namespace

std::shared_ptr<DeviceBackend>
cuda_device_backend (GstCudaContext * context)
{
  return std::make_shared<CudaBackend> (context);
}

const uint8_t *
device_gray_of (GstVgAnalyzer * analyzer, const cv::Mat & gray, GstCudaContext * context)
{
  /* A search region's view is smaller than the frame: no gray of its size. */
  GstBuffer *buffer = gst_vg_analyzer_current_buffer (analyzer);
  return buffer ? static_cast<const uint8_t *> (device_gray_find (buffer, gray.cols, gray.rows, context)) : nullptr;
}

const uint8_t *
device_mask_of (const VgAnalysisMeta * meta, cv::Size frame, GstCudaContext * context)
{
  GstBuffer *buffer = nullptr;
  gint width = 0, height = 0, stride = 0;
  if (!vg_analysis_meta_get_mask (meta, &buffer, &width, &height, &stride, nullptr, nullptr) || !buffer
      || width != frame.width || height != frame.height || stride != width || gst_buffer_n_memory (buffer) != 1
      || gst_buffer_get_size (buffer) < gsize (width) * gsize (height))
    return nullptr;
  return static_cast<const uint8_t *> (device_memory_pointer_in (gst_buffer_peek_memory (buffer, 0), context));
}

}  // namespace vgst
