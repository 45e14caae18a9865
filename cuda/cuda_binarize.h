// The binarize stage on the GPU (Otsu's, Otsu3, a fixed and the adaptive threshold,
// as vg::Binarizer): the frame is uploaded once, gray, blur, the threshold's
// statistics and the mask run on one CUDA stream, and the mask stays in device
// memory until asked for. Plain C++: no CUDA header needed to use it.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

namespace vg::cuda {

// Empty when a CUDA device answers; else what is wrong, in words a user can act on.
std::string device_problem();
// The same without the advice: empty, or why no device answers (the driver's words).
std::string device_missing();

// How often this thread has waited for the GPU (a stream's or an event's
// synchronisation that found work still running: the stages' host waits),
// counted by every class here; an element reads it before and after its
// frame (its gpu-waits property).
unsigned long long host_waits();
void count_host_wait();  // one more (for the callers that wait)

// How often this thread has asked CUDA for memory or a resource: device or
// page-locked memory (cudaMalloc, cudaMallocHost), an event or a stream,
// counted where the classes here and the elements ask. Their buffers grow
// only and are kept, so after a stream's first frames (the frame's size
// reached, the frames in flight held) it stays put; an element reads it
// before and after its frame (its gpu-allocations property).
unsigned long long device_allocations();
void count_device_allocation();  // one more (for the callers that allocate)

enum class FrameLayout { Gray8, RGB, BGR, RGBA, BGRA };  // Gray8 also stands for the luma plane of I420/NV12

struct HostFrame {
  FrameLayout layout = FrameLayout::Gray8;
  int width = 0, height = 0;
  const uint8_t* data = nullptr;
  int stride = 0;  // bytes per row
};

enum class CudaThreshold { Otsu, Otsu3, Fixed, Adaptive };  // as vg::ThresholdMethod

// As vg::BinarizeParams, field by field, with its defaults.
struct CudaBinarizeParams {
  int blur_size = 3;        // Gaussian kernel side (odd, up to 31; 0 or 1 = no blur)
  double blur_sigma = 0.0;  // 0 = derived from the size, as OpenCV does
  CudaThreshold method = CudaThreshold::Adaptive;
  int fixed_threshold = 128;
  int adaptive_block = 31;             // odd, up to 255
  double adaptive_c = 10.0;            // least offset below the local mean
  double adaptive_noise_factor = 3.0;  // the offset grows to this x the median |pixel - mean|
  double adaptive_max_offset = 40.0;   // ...but no further
  bool invert = false;      // light ink on a dark pad
};

// A tracker's search region, as vgbinarize binarizes it: the mask only
// there (empty elsewhere), the region binarized as an image of its own (its
// borders replicated, its own histogram); with the adaptive method, the
// offset at least the last whole frame's and the noise factor 0 (a region
// around the pad is mostly the pad, whose deviations are no grain), when a
// whole frame gave one.
struct BinarizeRegion {
  int x = 0, y = 0, width = 0, height = 0;
};

// A device frame's copy queued on a binarizer's stream (run_device): once
// it has run, the frame's memory may be reused. Holding one keeps its event
// alive after the binarizer; wait, and let the last one go, with the
// binarizer's CUDA context current.
class FrameCopy {
 public:
  virtual ~FrameCopy() = default;
  // The host waits for the copy (counted as a wait when it had not run).
  virtual bool wait(std::string& error) = 0;
};

class CudaBinarizer {
 public:
  // The CUDA stream this stage's work is queued on (a cudaStream_t), made
  // now if need be (with the context current); nullptr with `error`
  // without a device. A stage reading another's device image makes it
  // wait for that image's writes (vgst::device_memory_pointer_on).
  void* stream(std::string& error);
  // From now on this stage's work goes on `stream` (its element's one
  // stream, shared by the element's stages; it outlives this stage) instead
  // of a stream of its own.
  void use_stream(void* stream);
  explicit CudaBinarizer(CudaBinarizeParams params = {});
  ~CudaBinarizer();
  CudaBinarizer(const CudaBinarizer&) = delete;
  CudaBinarizer& operator=(const CudaBinarizer&) = delete;

  // Binarizes one frame; the device buffers are allocated on the first frame
  // (and again only when the size grows), then reused. Returns false with
  // `error` set (no CUDA device, bad parameters, a CUDA failure); never throws.
  // The work is queued on stream() and not waited for (a host frame's bytes
  // are taken before it returns): the results below wait for it, and a CUDA
  // stage after this one orders its own work after it on the device.
  // With `region` (inside the frame), the mask only there (BinarizeRegion);
  // the gray is still the whole frame's.
  bool run(const HostFrame& frame, std::string& error, const BinarizeRegion* region = nullptr);
  // The same for a frame already in device memory (`frame.data` a device
  // pointer in the current context, e.g. a GstCudaMemory mapped with
  // GST_MAP_CUDA): copied on the device, nothing goes up. The frame's memory
  // is free to reuse once its copy (the stream's first step) has run: the
  // host waits for it before returning, or, with `copy`, not at all, and
  // `*copy` is that copy, for the caller to wait for before the memory can
  // be reused (when the frame's buffer goes back to its pool).
  bool run_device(const HostFrame& frame, std::string& error, const BinarizeRegion* region = nullptr,
                  std::shared_ptr<FrameCopy>* copy = nullptr);

  // The last frame's results. The mask is width*height bytes, 255 = ink.
  bool download_mask(uint8_t* mask, int stride, std::string& error) const;
  // The mask into `mask` and, when not null, the last frame's gray image
  // (before the blur) into `gray`: width*height bytes of device memory each,
  // rows packed, copied on the device (for a mask that stays there,
  // vgst::device_memory_acquire, and the gray the CUDA stages after this one
  // read, vgst::device_gray_attach). Queued on stream(), not waited for: mark
  // the memories written there (vgst::device_memory_written).
  bool copy_out(void* mask, void* gray, std::string& error) const;
  // The last frame's blurred gray (the whole frame's, with a region too).
  bool download_blurred(uint8_t* blurred, int stride, std::string& error) const;
  // Otsu's, Otsu3's lower or the fixed level; for Adaptive, the offset below
  // the mean used. Waits for the frame's work the first time it is asked
  // (-1 when that work failed).
  int threshold() const;
  // The mask on the device, written by the work queued on stream() (another
  // stream waits for it first); valid until the next run.
  const uint8_t* device_mask() const;

 private:
  bool run_frame(const HostFrame& frame, bool on_device, const BinarizeRegion* region, std::string& error,
                 std::shared_ptr<FrameCopy>* copy = nullptr);
  struct DeviceState;
  CudaBinarizeParams params_;
  std::unique_ptr<DeviceState> state_;
  void* shared_stream_ = nullptr;  // use_stream's
  mutable int threshold_ = -1;
};

}  // namespace vg::cuda
