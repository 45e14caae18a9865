// Device memory for the host-side stage classes: a buffer that grows only (a
// pool of one, reused every frame), CUDA errors in words, frame layouts.
#pragma once

#include <cuda_runtime.h>

#include <algorithm>
#include <cstring>
#include <initializer_list>
#include <memory>
#include <string>
#include <utility>

#include "cuda_binarize.h"        // FrameLayout
#include "kernels/binarize_ops.h"  // PackedLayout

namespace vg::cuda {

// The per-frame slots a pool keeps for reuse (the join's, the refit's): more
// than a pipelined detector with a tracker has frames alive at once (about
// twenty), so that no frame frees one and the next allocates it again.
constexpr size_t kKeptSlots = 32;

inline std::string cuda_error(const char* what, cudaError_t err) {
  return std::string(what) + ": " + cudaGetErrorString(err);
}

struct DeviceBuffer {
  void* ptr = nullptr;
  size_t bytes = 0;
  DeviceBuffer() = default;
  DeviceBuffer(const DeviceBuffer&) = delete;
  DeviceBuffer& operator=(const DeviceBuffer&) = delete;
  ~DeviceBuffer() { cudaFree(ptr); }
  // Grows only: reused for every frame of the same size or smaller; it
  // grows by half at least, so contents that grow a little at a time (more
  // segments, more candidates) reallocate a few times, not every frame.
  cudaError_t reserve(size_t wanted) {
    if (wanted <= bytes) return cudaSuccess;
    size_t roomy = std::max(wanted, bytes + bytes / 2);
    cudaFree(ptr);
    ptr = nullptr;
    bytes = 0;
    count_device_allocation();
    cudaError_t err = cudaMalloc(&ptr, roomy);
    if (err == cudaErrorMemoryAllocation && roomy > wanted) {  // the room to grow does not fit: what is asked
      (void)cudaGetLastError();
      err = cudaMalloc(&ptr, roomy = wanted);
    }
    if (err == cudaSuccess)
      bytes = roomy;
    else
      (void)cudaGetLastError();  // reported here: not again by a later wait
    return err;
  }
  template <typename T>
  T* as() const { return static_cast<T*>(ptr); }
};

// Page-locked host memory, for a stage's copies back: a copy into it runs on
// the stream (a copy into pageable memory waits for it), so a stage's copies
// are one wait. Grows only, as DeviceBuffer.
struct HostBuffer {
  void* ptr = nullptr;
  size_t bytes = 0;
  HostBuffer() = default;
  HostBuffer(const HostBuffer&) = delete;
  HostBuffer& operator=(const HostBuffer&) = delete;
  ~HostBuffer() { cudaFreeHost(ptr); }
  cudaError_t reserve(size_t wanted) {
    if (wanted <= bytes) return cudaSuccess;
    size_t roomy = std::max(wanted, bytes + bytes / 2);
    cudaFreeHost(ptr);
    ptr = nullptr;
    bytes = 0;
    count_device_allocation();
    cudaError_t err = cudaMallocHost(&ptr, roomy);
    if (err == cudaErrorMemoryAllocation && roomy > wanted) {  // as DeviceBuffer's
      (void)cudaGetLastError();
      err = cudaMallocHost(&ptr, roomy = wanted);
    }
    if (err == cudaSuccess)
      bytes = roomy;
    else
      (void)cudaGetLastError();  // reported here: not again by a later wait
    return err;
  }
  template <typename T>
  T* as() const { return static_cast<T*>(ptr); }
};

// The frame's one wait: the stream's work done (and no launch failed), or
// `error` says what went wrong in `what`.
inline bool finish(cudaStream_t stream, const char* what, std::string& error);

// A stage's copies back, through page-locked memory: the copies are queued on
// the stream into one staging block and the stream is waited for once, then
// each is delivered where it belongs (cudaMemcpyAsync into pageable memory
// returns only when that copy is done, a wait of its own). Up to kMax copies
// (one more is an error at the wait).
//
// In two halves, for a stage whose collect comes after other work on the
// same stream (the element's one stream): queue() queues the copies added so
// far and records an event after them, returning at once; deliver() then
// delivers them, waiting only when that event has not passed yet (when the
// stream's later work was waited for already, e.g. the ring search's after
// the pockets', it has: no second wait, an event query). queue() may be
// called again before deliver() (the figures' sharp and blurred launches).
class Downloads {
 public:
  static constexpr int kMax = 12;
  explicit Downloads(HostBuffer& staging) : staging_(staging) {}
  Downloads(const Downloads&) = delete;
  Downloads& operator=(const Downloads&) = delete;
  ~Downloads() {
    if (event_) cudaEventDestroy(event_);
  }
  void add(void* dst, const void* src, size_t bytes) {
    if (bytes == 0) return;
    if (count_ + staged_count_ < kMax)
      items_[count_++] = {dst, src, bytes};
    else
      too_many_ = true;
  }
  // Queues the copies on `stream`, waits for it and delivers them (those
  // queued before too); false with `error` when the staging block cannot be
  // had or the stream failed. The queue is empty after, whatever the answer.
  bool wait(cudaStream_t stream, const char* what, std::string& error) {
    if (!stage(stream, what, error)) {
      dropped_.clear();  // said here, with the rest
      return false;
    }
    if (!dropped_.empty()) return report_dropped(stream, error);
    if (!finish(stream, what, error)) {
      staged_count_ = 0;
      staged_bytes_ = 0;
      return false;
    }
    deliver_staged();
    return true;
  }
  // Queues the copies added so far, and an event after them; no wait.
  bool queue(cudaStream_t stream, const char* what, std::string& error) {
    if (!stage(stream, what, error)) return false;
    if (!event_) count_device_allocation();
    cudaError_t err = event_ ? cudaSuccess : cudaEventCreateWithFlags(&event_, cudaEventDisableTiming);
    if (err == cudaSuccess) err = cudaEventRecord(event_, stream);
    // A launch of this class's that failed is said here, on the launching
    // thread: deliver() may run on another's, where the last error is
    // another class's.
    if (err == cudaSuccess) err = cudaGetLastError();
    if (err != cudaSuccess) {
      (void)cudaGetLastError();
      error = cuda_error(what, err);
      drop(stream, error);
      return false;
    }
    return true;
  }
  // What a failed queue() gave up was said by its caller: no later call
  // says it again (for a class whose failed launch is dropped, not waited).
  void forget_dropped() { dropped_.clear(); }
  // Delivers what queue() queued (and what was added after, as wait does),
  // waiting only for what has not landed yet.
  bool deliver(cudaStream_t stream, const char* what, std::string& error) {
    if (count_ > 0 || too_many_) return wait(stream, what, error);
    if (!dropped_.empty()) return report_dropped(stream, error);
    if (staged_count_ == 0) return true;
    // No wait when the event has passed (a later wait on the stream landed
    // the copies). A launch that failed was said by queue(); a fault while
    // the work ran shows in the event's answer (the last error is not read
    // here: it may be another class's, this thread's).
    cudaError_t err = cudaEventQuery(event_);
    if (err == cudaErrorNotReady) {
      (void)cudaGetLastError();  // the query's "not ready" is no error
      count_host_wait();
      err = cudaEventSynchronize(event_);
    }
    if (err != cudaSuccess) {
      error = cuda_error(what, err);
      drop(stream, error);
      dropped_.clear();  // reported here
      return false;
    }
    deliver_staged();
    return true;
  }

 private:
  struct Item {
    void* dst;
    const void* src;
    size_t bytes;
  };
  struct Staged {
    void* dst;
    size_t offset, bytes;
  };
  static size_t rounded(size_t bytes) { return (bytes + 15) / 16 * 16; }
  // The queued copies given up (a failure): nothing left running on the
  // buffers, and the next wait or delivery says so instead of delivering less.
  void drop(cudaStream_t stream, const std::string& why) {
    cudaStreamSynchronize(stream);
    if (staged_count_ > 0) dropped_ = why;
    staged_count_ = 0;
    staged_bytes_ = 0;
  }
  bool report_dropped(cudaStream_t stream, std::string& error) {
    error = "copies back dropped: " + dropped_;
    dropped_.clear();
    cudaStreamSynchronize(stream);
    staged_count_ = 0;
    staged_bytes_ = 0;
    return false;
  }
  // The added copies queued into the staging block after those queued
  // before (which a growth of the block first waits for and delivers).
  bool stage(cudaStream_t stream, const char* what, std::string& error) {
    const int count = count_;
    const bool too_many = too_many_;
    count_ = 0;
    too_many_ = false;
    if (too_many) {
      error = std::string(what) + ": more than " + std::to_string(kMax) + " copies back queued";
      drop(stream, error);
      return false;
    }
    size_t more = 0;
    for (int i = 0; i < count; ++i) more += rounded(items_[i].bytes);
    // Grown to hold these with those queued before (the next frame's both
    // fit then, with no wait).
    const size_t need = staged_bytes_ + more;
    if (need > staging_.bytes) {
      if (staged_count_ > 0) {  // copies in flight into the block: land them first
        if (!finish(stream, what, error)) {
          drop(stream, error);
          return false;
        }
        deliver_staged();
      }
      if (cudaError_t err = staging_.reserve(need); err != cudaSuccess) {
        error = cuda_error("cudaMallocHost", err);
        cudaStreamSynchronize(stream);  // nothing left running on buffers the caller reuses
        return false;
      }
    }
    for (int i = 0; i < count; ++i) {
      cudaMemcpyAsync(staging_.as<char>() + staged_bytes_, items_[i].src, items_[i].bytes, cudaMemcpyDeviceToHost,
                      stream);
      staged_[staged_count_++] = {items_[i].dst, staged_bytes_, items_[i].bytes};
      staged_bytes_ += rounded(items_[i].bytes);
    }
    return true;
  }
  void deliver_staged() {
    for (int i = 0; i < staged_count_; ++i)
      std::memcpy(staged_[i].dst, staging_.as<char>() + staged_[i].offset, staged_[i].bytes);
    staged_count_ = 0;
    staged_bytes_ = 0;
  }
  HostBuffer& staging_;
  Item items_[kMax]{};
  Staged staged_[kMax]{};
  int count_ = 0, staged_count_ = 0;
  size_t staged_bytes_ = 0;
  bool too_many_ = false;
  std::string dropped_;          // why queued copies were given up, until reported
  cudaEvent_t event_ = nullptr;  // made at the first queue()
};

// Every buffer grown to at least its bytes; false with `error` at the first
// that cannot be.
inline bool reserve_all(std::initializer_list<std::pair<DeviceBuffer*, size_t>> wanted, std::string& error) {
  for (const auto& [buffer, bytes] : wanted)
    if (cudaError_t err = buffer->reserve(bytes); err != cudaSuccess) {
      error = cuda_error("cudaMalloc", err);
      return false;
    }
  return true;
}

// A stage's stream: its own (made by start_state, destroyed with it), or its
// element's one stream, shared by the element's stages (not destroyed here:
// the element's outlives them).
struct StreamHandle {
  cudaStream_t handle = nullptr;
  bool owned = false;
  StreamHandle() = default;
  StreamHandle(const StreamHandle&) = delete;
  StreamHandle& operator=(const StreamHandle&) = delete;
  ~StreamHandle() {
    if (handle && owned) cudaStreamDestroy(handle);
  }
  operator cudaStream_t() const { return handle; }
  // From now on `shared` (not null): the stage's own stream, if it had one,
  // is drained and destroyed.
  void share(cudaStream_t shared) {
    if (handle && owned) {
      cudaStreamSynchronize(handle);
      cudaStreamDestroy(handle);
    }
    handle = shared;
    owned = false;
  }
};

// A stage's device state, made at its first use: a CUDA device must answer
// (else `error` says why and names `cpu_twin`, the element to use instead),
// and the state's stream (`State::stream`, a StreamHandle) is `shared` (the
// element's, when it gave one: use_stream) or a non-blocking one of its own.
template <class State>
bool start_state(std::unique_ptr<State>& state, void* shared, const std::string& cpu_twin, std::string& error) {
  if (state) return true;
  const std::string missing = device_missing();
  if (!missing.empty()) {
    error = "no CUDA device (" + missing + "): use " + cpu_twin;
    return false;
  }
  auto fresh = std::make_unique<State>();
  if (shared) {
    fresh->stream.share(static_cast<cudaStream_t>(shared));
  } else {
    count_device_allocation();
    if (cudaError_t err = cudaStreamCreateWithFlags(&fresh->stream.handle, cudaStreamNonBlocking);
        err != cudaSuccess) {
      error = cuda_error("cudaStreamCreate", err);
      return false;
    }
    fresh->stream.owned = true;
  }
  state = std::move(fresh);
  return true;
}

// A stage class's stream() and use_stream(), on its state and its
// use_stream'd stream (`shared`).
template <class State>
void* stage_stream(std::unique_ptr<State>& state, void* shared, const char* cpu_twin, std::string& error) {
  return start_state(state, shared, cpu_twin, error) ? static_cast<void*>(state->stream.handle) : nullptr;
}
template <class State>
void share_stage_stream(std::unique_ptr<State>& state, void*& shared, void* stream) {
  shared = stream;
  if (state && stream) state->stream.share(static_cast<cudaStream_t>(stream));
}

// The gray frame where the kernels read it: `device_gray` when a stage before
// left it on the device (width*height bytes, rows packed), else `gray` (rows
// `stride` bytes apart) uploaded into `upload`, which holds width*height
// bytes, on `stream`.
inline const uint8_t* device_frame(const uint8_t* device_gray, const uint8_t* gray, int stride, int width, int height,
                                   DeviceBuffer& upload, cudaStream_t stream) {
  if (device_gray) return device_gray;
  cudaMemcpy2DAsync(upload.ptr, width, gray, stride, width, height, cudaMemcpyHostToDevice, stream);
  return upload.as<uint8_t>();
}

// The frame's one wait: the stream's work done (and no launch failed), or
// `error` says what went wrong in `what`.
inline bool finish(cudaStream_t stream, const char* what, std::string& error) {
  count_host_wait();
  cudaError_t err = cudaStreamSynchronize(stream);
  if (err == cudaSuccess) err = cudaGetLastError();
  if (err == cudaSuccess) return true;
  error = cuda_error(what, err);
  return false;
}

inline cuda_ops::PackedLayout packed_layout(FrameLayout layout) {
  switch (layout) {
    case FrameLayout::Gray8: return {1, 0};
    case FrameLayout::RGB: return {3, 0};
    case FrameLayout::BGR: return {3, 2};
    case FrameLayout::RGBA: return {4, 0};
    case FrameLayout::BGRA: return {4, 2};
  }
  return {1, 0};
}

}  // namespace vg::cuda
