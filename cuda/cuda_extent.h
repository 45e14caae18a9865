// The segment finder's frame gate on the GPU (vg::ink_extent, which
// SegmentFinder::frame_search_wanted compares with frame-min-extent): the
// mask read where it lies (on the device when a CUDA binarize left it there;
// else uploaded), pooled into 4 x 4 cells, the cells labelled by union-find
// (8-connected), each region's box and extent (kernels/extent_ops.h); the
// largest extent, one int, is the one copy back. Plain C++ to use.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "cuda_binarize.h"  // device_missing

namespace vg::cuda {

class CudaInkExtent {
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
  CudaInkExtent();
  ~CudaInkExtent();
  CudaInkExtent(const CudaInkExtent&) = delete;
  CudaInkExtent& operator=(const CudaInkExtent&) = delete;

  // `extent`: vg::ink_extent(mask) (no early stop). `device_mask`: the mask
  // already on the device (width*height bytes, rows packed), read where it
  // is instead of uploading `mask` (rows `stride` bytes apart). False with
  // `error` without a device (naming vgsegmentfinder) or on a CUDA error.
  bool run(const uint8_t* mask, int stride, int width, int height, int& extent, std::string& error,
           const uint8_t* device_mask = nullptr);
  // run in two halves: launch queues it all, its copy back too, and waits
  // for nothing (a device mask must stay as it is until collected; a host
  // one is copied before this returns); collect gives the extent, waiting
  // only if it has not landed (a later wait on the stream landed it: none).
  bool launch(const uint8_t* mask, int stride, int width, int height, std::string& error,
              const uint8_t* device_mask = nullptr);
  bool collect(int& extent, std::string& error);
  // A launch not collected yet.
  bool pending() const { return pending_; }

 private:
  struct DeviceState;
  std::unique_ptr<DeviceState> state_;
  void* shared_stream_ = nullptr;  // use_stream's
  bool pending_ = false;
};

}  // namespace vg::cuda
