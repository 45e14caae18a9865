#include "cuda_window.h"

#include "device_buffer.cuh"

namespace vg::cuda {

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
  if (!device_gray || width <= 0 || height <= 0 || w <= 0 || h <= 0 || x < 0 || y < 0 || x + w > width ||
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
  const size_t offset = static_cast<size_t>(y) * width + x;
  if (err == cudaSuccess)
    err = cudaMemcpy2DAsync(s.image.as<uint8_t>() + offset, width, device_gray + offset, width, w, h,
                            cudaMemcpyDeviceToHost, s.stream);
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
  uint8_t* host = s.image.as<uint8_t>();
  const size_t pitch = static_cast<size_t>(s.width);
  auto rows = [&](int x, int y, int w, int h) {
    if (w <= 0 || h <= 0) return cudaSuccess;
    const size_t offset = static_cast<size_t>(y) * pitch + x;
    bytes_down_ += static_cast<unsigned long long>(w) * h;
    return cudaMemcpy2DAsync(host + offset, pitch, s.device_gray + offset, pitch, w, h, cudaMemcpyDeviceToHost,
                             s.stream);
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

const uint8_t* CudaGrayWindow::host() const { return state_ ? state_->image.as<uint8_t>() : nullptr; }

void* CudaGrayWindow::stream(std::string& error) { return stage_stream(state_, shared_stream_, "vgsegmentfinder", error); }

void CudaGrayWindow::use_stream(void* stream) { share_stage_stream(state_, shared_stream_, stream); }

}  // namespace vg::cuda
