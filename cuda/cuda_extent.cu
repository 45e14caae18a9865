#include "cuda_extent.h"

#include "device_buffer.cuh"
#include "kernels/extent_kernels.cuh"
#include "kernels/label_kernels.cuh"

namespace vg::cuda {

struct CudaInkExtent::DeviceState {
  StreamHandle stream;  // its own, or its element's (use_stream)
  DeviceBuffer mask, cells, labels, boxes, extent;
  HostBuffer back;
  Downloads down{back};
  int answer = 0;  // the copy back's destination
};

CudaInkExtent::CudaInkExtent() = default;
CudaInkExtent::~CudaInkExtent() = default;

bool CudaInkExtent::run(const uint8_t* mask, int stride, int width, int height, int& extent, std::string& error,
                        const uint8_t* device_mask) {
  extent = 0;
  return launch(mask, stride, width, height, error, device_mask) && collect(extent, error);
}

bool CudaInkExtent::launch(const uint8_t* mask, int stride, int width, int height, std::string& error,
                           const uint8_t* device_mask) {
  if (pending_) {  // an earlier launch nobody collected: landed by now, or waited for
    int ignored = 0;
    std::string earlier;
    collect(ignored, earlier);
  }
  if ((!mask && !device_mask) || width <= 0 || height <= 0) {
    error = "empty mask";
    return false;
  }
  if (!start_state(state_, shared_stream_, "vgsegmentfinder", error)) return false;
  DeviceState& s = *state_;
  const size_t pixels = static_cast<size_t>(width) * height;
  const int cw = cuda_ops::extent_cells(width), ch = cuda_ops::extent_cells(height);
  const size_t cells = static_cast<size_t>(cw) * ch;
  if (!reserve_all({std::pair{&s.mask, device_mask ? 0 : pixels}, std::pair{&s.cells, cells},
                    std::pair{&s.labels, cells * sizeof(int)},
                    std::pair{&s.boxes, cells * sizeof(cuda_ops::ExtentBox)}, std::pair{&s.extent, sizeof(int)}},
                   error))
    return false;
  const uint8_t* m = device_frame(device_mask, mask, stride, width, height, s.mask, s.stream);
  cudaMemsetAsync(s.extent.ptr, 0, sizeof(int), s.stream);
  cuda_kernels::launch_extent_cells(m, width, width, height, s.cells.as<uint8_t>(), s.stream);
  cuda_kernels::launch_label(s.cells.as<uint8_t>(), s.labels.as<int>(), cw, ch, true, s.stream);
  cuda_kernels::launch_extent(s.labels.as<int>(), width, height, s.boxes.as<cuda_ops::ExtentBox>(),
                              s.extent.as<int>(), s.stream);
  s.down.add(&s.answer, s.extent.ptr, sizeof(int));
  if (!s.down.queue(s.stream, "ink extent kernels", error)) {
    s.down.forget_dropped();  // said by this launch's answer
    return false;
  }
  pending_ = true;
  return true;
}

bool CudaInkExtent::collect(int& extent, std::string& error) {
  extent = 0;
  if (!pending_) {
    error = "no ink extent launched";
    return false;
  }
  pending_ = false;
  if (!state_->down.deliver(state_->stream, "ink extent kernels", error)) return false;
  extent = state_->answer;
  return true;
}

void* CudaInkExtent::stream(std::string& error) { return stage_stream(state_, shared_stream_, "vgsegmentfinder", error); }

void CudaInkExtent::use_stream(void* stream) { share_stage_stream(state_, shared_stream_, stream); }

}  // namespace vg::cuda
