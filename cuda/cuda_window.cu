#include "cuda_window.h"

#include "device_buffer.cuh"

namespace vg::cuda {

namespace {

// The rectangle (x, y, w, h) of `device` (rows `pitch` bytes apart) queued
// for copying into the same place of `host` on `stream`.
cudaError_t copy_rect(uint8_t* host, const uint8_t* device, size_t pitch, int x, int y, int w, int h,
                      cudaStream_t stream) {
  if (w <= 0 || h <= 0) return cudaSuccess;
  const size_t offset = static_cast<size_t>(y) * pitch + x;
  return cudaMemcpy2DAsync(host + offset, pitch, device + offset, pitch, w, h, cudaMemcpyDeviceToHost, stream);
}

}  // namespace

struct CudaGrayWindow::DeviceState {
  StreamHandle stream;  // its own, or its element's (use_stream)
  HostBuffer image;     // the frame's size, rows packed
  cudaEvent_t landed = nullptr;  // after the window's copy
  const uint8_t* device_gray = nullptr;  // the launched frame's
  int width = 0, height = 0;
  int x = 0, y = 0, w = 0, h = 0;  // the launched window
  ~DeviceState() {
    if (landed) cudaEventDestroy(landed);
  }
};

CudaGrayWindow::CudaGrayWindow() = default;
CudaGrayWindow::~CudaGrayWindow() = default;

bool CudaGrayWindow::launch(const uint8_t* device_gray, int width, int height, int x, int y, int w, int h,
                            std::string& error) {
  pending_ = false;
  if (!device_gray || width <= 0 || height <= 0 || w < 0 || h < 0 || x < 0 || y < 0 || x + w > width ||
      y + h > height) {
    error = "gray window off the frame";
    return false;
  }
  if (!start_state(state_, shared_stream_, "vgsegmentfinder", error)) return false;
  DeviceState& s = *state_;
  cudaError_t err = s.image.reserve(static_cast<size_t>(width) * height);
  if (err == cudaSuccess && !s.landed) {
    count_device_allocation();
    err = cudaEventCreateWithFlags(&s.landed, cudaEventDisableTiming);
  }
  if (err == cudaSuccess) err = copy_rect(s.image.as<uint8_t>(), device_gray, size_t(width), x, y, w, h, s.stream);
  if (err == cudaSuccess) err = cudaEventRecord(s.landed, s.stream);
  if (err != cudaSuccess) {
    (void)cudaGetLastError();
    error = cuda_error("gray window copy", err);
    return false;
  }
  s.device_gray = device_gray;
  s.width = width, s.height = height;
  s.x = x, s.y = y, s.w = w, s.h = h;
  bytes_down_ += static_cast<unsigned long long>(w) * h;
  pending_ = true;
  return true;
}

bool CudaGrayWindow::land(std::string& error) {
  if (!state_ || !state_->landed || !state_->device_gray) {
    error = "no gray window launched";
    return false;
  }
  if (!pending_) return true;
  cudaError_t err = cudaEventQuery(state_->landed);
  if (err == cudaErrorNotReady) {
    (void)cudaGetLastError();  // "not ready" is no error
    count_host_wait();
    err = cudaEventSynchronize(state_->landed);
  }
  pending_ = false;
  if (err != cudaSuccess) {
    error = cuda_error("gray window copy", err);
    return false;
  }
  return true;
}

bool CudaGrayWindow::complete(std::string& error) {
  if (!land(error)) return false;
  DeviceState& s = *state_;
  // The rows above and below the window, then the window's rows left and
  // right of it: queued, then one wait.
  auto rows = [&](int x, int y, int w, int h) {
    if (w > 0 && h > 0) bytes_down_ += static_cast<unsigned long long>(w) * h;
    return copy_rect(s.image.as<uint8_t>(), s.device_gray, size_t(s.width), x, y, w, h, s.stream);
  };
  cudaError_t err = rows(0, 0, s.width, s.y);
  if (err == cudaSuccess) err = rows(0, s.y + s.h, s.width, s.height - s.y - s.h);
  if (err == cudaSuccess) err = rows(0, s.y, s.x, s.h);
  if (err == cudaSuccess) err = rows(s.x + s.w, s.y, s.width - s.x - s.w, s.h);
  if (err != cudaSuccess) {
    (void)cudaGetLastError();
    error = cuda_error("gray copy", err);
    return false;
  }
  s.x = s.y = 0, s.w = s.width, s.h = s.height;
  return finish(s.stream, "gray copy", error);
}

bool CudaGrayWindow::cover(int x, int y, int w, int h, std::string& error) {
  if (!land(error)) return false;
  DeviceState& s = *state_;
  if (s.w > 0 && s.h > 0) return complete(error);
  if (w < 0 || h < 0 || x < 0 || y < 0 || x + w > s.width || y + h > s.height) {
    error = "gray window off the frame";
    return false;
  }
  if (cudaError_t err = copy_rect(s.image.as<uint8_t>(), s.device_gray, size_t(s.width), x, y, w, h, s.stream);
      err != cudaSuccess) {
    (void)cudaGetLastError();
    error = cuda_error("gray copy", err);
    return false;
  }
  bytes_down_ += static_cast<unsigned long long>(w) * h;
  s.x = x, s.y = y, s.w = w, s.h = h;
  return finish(s.stream, "gray copy", error);
}

void CudaGrayWindow::window(int& x, int& y, int& w, int& h) const {
  x = y = w = h = 0;
  if (state_) x = state_->x, y = state_->y, w = state_->w, h = state_->h;
}

bool CudaGrayWindow::whole() const {
  return state_ && state_->w == state_->width && state_->h == state_->height && state_->width > 0;
}

const uint8_t* CudaGrayWindow::host() const { return state_ ? state_->image.as<uint8_t>() : nullptr; }

void* CudaGrayWindow::stream(std::string& error) { return stage_stream(state_, shared_stream_, "vgsegmentfinder", error); }

void CudaGrayWindow::use_stream(void* stream) { share_stage_stream(state_, shared_stream_, stream); }

}  // namespace vg::cuda
