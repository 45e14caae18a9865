#include "cuda_binarize.h"

#include <cuda_runtime.h>

#include "device_buffer.cuh"
#include "kernels/binarize_kernels.cuh"

namespace vg::cuda {

std::string device_missing() {
  int count = 0;
  const cudaError_t err = cudaGetDeviceCount(&count);
  if (err != cudaSuccess) return cudaGetErrorString(err);
  if (count == 0) return "no device found";
  return {};
}

namespace {
thread_local unsigned long long g_host_waits = 0;
}
unsigned long long host_waits() { return g_host_waits; }
void count_host_wait() { ++g_host_waits; }

namespace {
thread_local unsigned long long g_device_allocations = 0;
}
unsigned long long device_allocations() { return g_device_allocations; }
void count_device_allocation() { ++g_device_allocations; }

std::string device_problem() {
  const std::string missing = device_missing();
  return missing.empty() ? missing : "no CUDA device (" + missing + "): use vgbinarize or device=cpu";
}

// The copy's event (re-recorded frame after frame: a wait on a later
// record covers the earlier copies, queued before it on the same stream).
class BinarizerFrameCopy : public FrameCopy {
 public:
  explicit BinarizerFrameCopy(cudaEvent_t event) : event_(event) {}
  ~BinarizerFrameCopy() override { cudaEventDestroy(event_); }
  bool wait(std::string& error) override {
    cudaError_t err = cudaEventQuery(event_);
    if (err == cudaErrorNotReady) {
      (void)cudaGetLastError();
      count_host_wait();
      err = cudaEventSynchronize(event_);
    }
    if (err != cudaSuccess) {
      error = cuda_error("frame copy", err);
      return false;
    }
    return true;
  }
  cudaEvent_t event() const { return event_; }

 private:
  cudaEvent_t event_;
};

struct CudaBinarizer::DeviceState {
  StreamHandle stream;  // its own, or its element's (use_stream)
  DeviceBuffer frame, gray, rows, blurred, mean, mask, hist, threshold;
  DeviceBuffer region_gray, region_mask;  // a search region's blurred gray, packed, and its mask
  DeviceBuffer frame_offset;              // the last whole frame's adaptive offset (0: none yet)
  bool frame_offset_set = false;          // frame_offset zeroed
  HostBuffer level;                   // the level's copy back, page-locked: queued, not waited for
  HostBuffer fixed;                   // the fixed level's copy up, page-locked (one value a binarizer)
  bool level_pending = false;         // the last frame's level is still on its way
  std::shared_ptr<BinarizerFrameCopy> input_copied;  // a device frame's copy done (its memory is then free to reuse)
  int width = 0, height = 0;
  const uint8_t* gray_ptr = nullptr;  // the last frame's gray: `frame` itself for a gray frame, else `gray`
  ~DeviceState() {
    // Nothing was waited for: the last frame's work may still be queued on
    // the buffers freed below (cudaFree's device-wide wait is not promised
    // for a non-blocking stream).
    if (stream) cudaStreamSynchronize(stream);
  }
};


CudaBinarizer::CudaBinarizer(CudaBinarizeParams params) : params_(params) {}
CudaBinarizer::~CudaBinarizer() = default;

const uint8_t* CudaBinarizer::device_mask() const { return state_ ? state_->mask.as<uint8_t>() : nullptr; }

bool CudaBinarizer::run(const HostFrame& frame, std::string& error, const BinarizeRegion* region) {
  return run_frame(frame, false, region, error);
}

bool CudaBinarizer::run_device(const HostFrame& frame, std::string& error, const BinarizeRegion* region,
                               std::shared_ptr<FrameCopy>* copy) {
  return run_frame(frame, true, region, error, copy);
}

bool CudaBinarizer::run_frame(const HostFrame& frame, bool on_device, const BinarizeRegion* region,
                              std::string& error, std::shared_ptr<FrameCopy>* copy) {
  cuda_ops::GaussianTaps taps;
  const int side = params_.blur_size > 1 ? (params_.blur_size | 1) : 1;
  if (!cuda_ops::gaussian_taps(side, params_.blur_sigma, taps)) {
    error = "blur-size " + std::to_string(params_.blur_size) + " is wider than the CUDA kernels take (31)";
    return false;
  }
  if (params_.method == CudaThreshold::Adaptive && (params_.adaptive_block < 3 || params_.adaptive_block > 255)) {
    error = "adaptive-block " + std::to_string(params_.adaptive_block) + " is outside 3..255";
    return false;
  }
  if (frame.width <= 0 || frame.height <= 0 || !frame.data) {
    error = "empty frame";
    return false;
  }
  // A region that is the whole frame is the whole frame.
  if (region && region->x == 0 && region->y == 0 && region->width == frame.width && region->height == frame.height)
    region = nullptr;
  if (region && (region->x < 0 || region->y < 0 || region->width <= 0 || region->height <= 0 ||
                 region->x + region->width > frame.width || region->y + region->height > frame.height)) {
    error = "the search region is not inside the frame";
    return false;
  }
  if (!start_state(state_, shared_stream_, "vgbinarize or device=cpu", error)) return false;
  DeviceState& s = *state_;
  const cuda_ops::PackedLayout layout = packed_layout(frame.layout);
  const size_t row_bytes = static_cast<size_t>(frame.width) * layout.channels;
  const size_t pixels = static_cast<size_t>(frame.width) * frame.height;
  // A frame of another size may grow (free and allocate) the buffers the
  // last frame's queued work still uses.
  if (s.width != frame.width || s.height != frame.height) cudaStreamSynchronize(s.stream);
  if (!reserve_all({std::pair{&s.frame, row_bytes * frame.height}, std::pair{&s.gray, pixels},
                               std::pair{&s.rows, pixels * sizeof(float)}, std::pair{&s.blurred, pixels}, std::pair{&s.mean, pixels},
                               std::pair{&s.mask, pixels}, std::pair{&s.hist, 256 * sizeof(unsigned int)},
                               std::pair{&s.threshold, sizeof(int)}, std::pair{&s.frame_offset, sizeof(double)}}, error))
    return false;
  const size_t region_pixels = region ? static_cast<size_t>(region->width) * region->height : 0;
  if (region && !reserve_all({std::pair{&s.region_gray, region_pixels}, std::pair{&s.region_mask, region_pixels}},
                             error))
    return false;
  cudaError_t host_err = s.level.reserve(sizeof(int));
  if (host_err == cudaSuccess) host_err = s.fixed.reserve(sizeof(int));
  if (cudaError_t err = host_err; err != cudaSuccess) {
    error = cuda_error("cudaMallocHost", err);
    return false;
  }
  // A frame in page-locked memory (a GstCudaMemory of another context
  // mapped for the CPU gives its staging copy) is copied truly
  // asynchronously: its copy is waited for, as a device frame's.
  cudaPointerAttributes where{};
  const bool pinned = !on_device && cudaPointerGetAttributes(&where, frame.data) == cudaSuccess &&
                      where.type == cudaMemoryTypeHost;
  (void)cudaGetLastError();  // an unregistered pointer's query may set it
  const bool wait_copy = on_device || pinned;
  if (wait_copy && !s.input_copied) {
    count_device_allocation();
    cudaEvent_t event = nullptr;
    if (cudaError_t err = cudaEventCreateWithFlags(&event, cudaEventDisableTiming); err != cudaSuccess) {
      error = cuda_error("cudaEventCreate", err);
      return false;
    }
    s.input_copied = std::make_shared<BinarizerFrameCopy>(event);
  }
  s.width = frame.width;
  s.height = frame.height;

  cudaMemcpy2DAsync(s.frame.ptr, row_bytes, frame.data, frame.stride, row_bytes, frame.height,
                    on_device ? cudaMemcpyDeviceToDevice : cudaMemcpyHostToDevice, s.stream);
  // (From pageable host memory the copy has taken the frame's bytes when it
  // returns; a device frame's copy is waited for below.)
  if (wait_copy) cudaEventRecord(s.input_copied->event(), s.stream);
  // A gray frame needs no conversion: blur it where it landed.
  const uint8_t* gray = s.frame.as<uint8_t>();
  if (layout.channels != 1) {
    cuda_kernels::launch_gray(s.frame.as<uint8_t>(), static_cast<int>(row_bytes), layout, s.gray.as<uint8_t>(),
                              frame.width, frame.height, s.stream);
    gray = s.gray.as<uint8_t>();
  }
  s.gray_ptr = gray;
  if (!s.frame_offset_set) {
    cudaMemsetAsync(s.frame_offset.ptr, 0, sizeof(double), s.stream);  // 0.0: none yet
    s.frame_offset_set = true;
  }
  const uint8_t* blurred = gray;
  if (taps.count > 1) {
    cuda_kernels::launch_blur(gray, s.rows.as<float>(), s.blurred.as<uint8_t>(), frame.width, frame.height, taps,
                              s.stream);
    blurred = s.blurred.as<uint8_t>();
  } else {
    cudaMemcpyAsync(s.blurred.ptr, gray, pixels, cudaMemcpyDeviceToDevice, s.stream);
  }
  // A region: the steps after the blur on its part of the blurred frame,
  // packed, as an image of its own (vgbinarize blurs gray(region), a view,
  // which OpenCV's filter reads past the view's edges as the whole frame's
  // blur does; its mean and histogram are then the region's alone).
  const int width = region ? region->width : frame.width, height = region ? region->height : frame.height;
  const int count = static_cast<int>(static_cast<size_t>(width) * height);
  uint8_t* mask_out = region ? s.region_mask.as<uint8_t>() : s.mask.as<uint8_t>();
  if (region) {
    cudaMemcpy2DAsync(s.region_gray.ptr, width, blurred + static_cast<size_t>(region->y) * frame.width + region->x,
                      frame.width, width, height, cudaMemcpyDeviceToDevice, s.stream);
    blurred = s.region_gray.as<uint8_t>();
  }
  // (float and int are the same size: the blur's rows buffer serves the box mean too.)
  static_assert(sizeof(float) == sizeof(int), "rows buffer shared by the blur and the box mean");
  switch (params_.method) {
    case CudaThreshold::Otsu:
      cudaMemsetAsync(s.hist.ptr, 0, 256 * sizeof(unsigned int), s.stream);
      cuda_kernels::launch_histogram(blurred, count, s.hist.as<unsigned int>(), s.stream);
      cuda_kernels::launch_otsu(s.hist.as<unsigned int>(), count, s.threshold.as<int>(), s.stream);
      cuda_kernels::launch_threshold(blurred, count, s.threshold.as<int>(), params_.invert, mask_out,
                                     s.stream);
      break;
    case CudaThreshold::Otsu3:
      cudaMemsetAsync(s.hist.ptr, 0, 256 * sizeof(unsigned int), s.stream);
      cuda_kernels::launch_histogram(blurred, count, s.hist.as<unsigned int>(), s.stream);
      cuda_kernels::launch_otsu3(s.hist.as<unsigned int>(), params_.invert, s.threshold.as<int>(), s.stream);
      cuda_kernels::launch_threshold(blurred, count, s.threshold.as<int>(), params_.invert, mask_out,
                                     s.stream);
      break;
    case CudaThreshold::Fixed: {
      // The mask is ink at or below the level, as cv::threshold(..., THRESH_BINARY_INV).
      // From page-locked memory, which holds the one level of this binarizer's parameters.
      *s.fixed.as<int>() = params_.fixed_threshold;
      cudaMemcpyAsync(s.threshold.ptr, s.fixed.ptr, sizeof(int), cudaMemcpyHostToDevice, s.stream);
      cuda_kernels::launch_threshold(blurred, count, s.threshold.as<int>(), params_.invert, mask_out,
                                     s.stream);
      break;
    }
    case CudaThreshold::Adaptive: {
      const int block = params_.adaptive_block | 1;
      cuda_kernels::launch_box_mean(blurred, static_cast<int*>(s.rows.ptr), s.mean.as<uint8_t>(), width, height,
                                    block, s.stream);
      cudaMemsetAsync(s.hist.ptr, 0, 256 * sizeof(unsigned int), s.stream);
      cuda_kernels::launch_noise_histogram(blurred, s.mean.as<uint8_t>(), width, height, s.hist.as<unsigned int>(),
                                           s.stream);
      // A region's offset is at least the last whole frame's (vgbinarize's
      // rule), read where it lies; a whole frame's is kept for the regions.
      cuda_kernels::launch_adaptive_offset(s.hist.as<unsigned int>(), cuda_ops::noise_sample_count(width, height),
                                           params_.adaptive_c, params_.adaptive_noise_factor,
                                           params_.adaptive_max_offset,
                                           region ? s.frame_offset.as<double>() : nullptr,
                                           region ? nullptr : s.frame_offset.as<double>(), s.threshold.as<int>(),
                                           s.stream);
      cuda_kernels::launch_adaptive_threshold(blurred, s.mean.as<uint8_t>(), count, s.threshold.as<int>(),
                                              params_.invert, mask_out, s.stream);
      break;
    }
  }
  // A region's mask into its place in the frame's, empty elsewhere.
  if (region) {
    cudaMemsetAsync(s.mask.ptr, 0, pixels, s.stream);
    cudaMemcpy2DAsync(s.mask.as<uint8_t>() + static_cast<size_t>(region->y) * frame.width + region->x, frame.width,
                      s.region_mask.ptr, width, width, height, cudaMemcpyDeviceToDevice, s.stream);
  }
  // The only copy back per frame: four bytes, the level (the mask stays on
  // the device), queued and not waited for: threshold() waits when asked.
  cudaMemcpyAsync(s.level.ptr, s.threshold.ptr, sizeof(int), cudaMemcpyDeviceToHost, s.stream);
  s.level_pending = true;
  // No wait for the kernels: the next stage's stream waits for them on the
  // device. A launch that failed says so now; a fault while running, at
  // the next wait.
  if (cudaError_t err = cudaGetLastError(); err != cudaSuccess) {
    error = cuda_error("binarize kernels", err);
    cudaStreamSynchronize(s.stream);  // nothing left running on buffers the next frame reuses
    s.level_pending = false;
    return false;
  }
  // A device frame's memory goes back to its pool with its buffer, which
  // may be before the next stage waits, and a page-locked frame's bytes may
  // be rewritten once this returns: its copy (the stream's first step) is
  // waited for, the kernels are not.
  if (wait_copy && on_device && copy) {
    *copy = s.input_copied;  // the caller waits for it before the memory is reused
  } else if (wait_copy && !s.input_copied->wait(error)) {
    return false;
  }
  return true;
}

int CudaBinarizer::threshold() const {
  if (state_ && state_->level_pending) {
    state_->level_pending = false;
    std::string error;
    if (!finish(state_->stream, "binarize level", error)) return -1;
    threshold_ = *state_->level.as<int>();
    // Otsu3's level is the mask's; the threshold reported is the CPU's (its lower one).
    if (params_.method == CudaThreshold::Otsu3) threshold_ = params_.invert ? threshold_ : threshold_ + 1;
  }
  return threshold_;
}

namespace {
bool download(const DeviceBuffer& buffer, int width, int height, cudaStream_t stream, uint8_t* out, int stride,
              std::string& error) {
  if (!buffer.ptr) {
    error = "no frame binarized yet";
    return false;
  }
  cudaMemcpy2DAsync(out, stride, buffer.ptr, width, width, height, cudaMemcpyDeviceToHost, stream);
  return finish(stream, "download", error);
}
}  // namespace

bool CudaBinarizer::download_mask(uint8_t* mask, int stride, std::string& error) const {
  if (!state_) return error = "no frame binarized yet", false;
  return download(state_->mask, state_->width, state_->height, state_->stream, mask, stride, error);
}

bool CudaBinarizer::copy_out(void* mask, void* gray, std::string& error) const {
  if (!state_ || !state_->mask.ptr || !state_->gray_ptr) return error = "no frame binarized yet", false;
  // On the device, on the stream that made them: they never leave the GPU.
  // Queued, not waited for (the caller marks the memories written on the stream).
  const size_t bytes = static_cast<size_t>(state_->width) * state_->height;
  cudaMemcpyAsync(mask, state_->mask.ptr, bytes, cudaMemcpyDeviceToDevice, state_->stream);
  if (gray) cudaMemcpyAsync(gray, state_->gray_ptr, bytes, cudaMemcpyDeviceToDevice, state_->stream);
  if (cudaError_t err = cudaGetLastError(); err != cudaSuccess) {
    error = cuda_error("mask copy", err);
    cudaStreamSynchronize(state_->stream);
    return false;
  }
  return true;
}

bool CudaBinarizer::download_blurred(uint8_t* blurred, int stride, std::string& error) const {
  if (!state_) return error = "no frame binarized yet", false;
  return download(state_->blurred, state_->width, state_->height, state_->stream, blurred, stride, error);
}

void* CudaBinarizer::stream(std::string& error) { return stage_stream(state_, shared_stream_, "vgbinarize or device=cpu", error); }

void CudaBinarizer::use_stream(void* stream) { share_stage_stream(state_, shared_stream_, stream); }

}  // namespace vg::cuda
