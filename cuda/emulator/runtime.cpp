// vguide's CUDA emulator: the runtime API (include/cuda_runtime.h) on the
// emulator's memory, streams and launches (emulator.cpp).
#include <cuda_runtime.h>

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <vector>

#include "emulator_internal.h"

using vg_emu::Space;

struct CUevent_st {
  CUstream_st* stream = nullptr;  // where it was last recorded (null: never, or the legacy stream)
  uint64_t mark = 0;              // the stream's work queued before it
};

namespace {

cudaError_t fail(cudaError_t err) {
  vg_emu::set_error(err);
  return err;
}

bool device_in(const void* p, size_t bytes) { return bytes == 0 || vg_emu::space_of(p, bytes) == Space::device; }

// A copy's pointers checked against its kind (the kind a copy names must be
// what its pointers are: cudaMemcpyDefault takes them as they are).
bool copy_holds(void* dst, size_t dst_bytes, const void* src, size_t src_bytes, cudaMemcpyKind kind) {
  switch (kind) {
    case cudaMemcpyHostToDevice:
      return device_in(dst, dst_bytes) && !device_in(src, src_bytes);
    case cudaMemcpyDeviceToHost:
      return device_in(src, src_bytes) && !device_in(dst, dst_bytes);
    case cudaMemcpyDeviceToDevice:
      return device_in(dst, dst_bytes) && device_in(src, src_bytes);
    case cudaMemcpyHostToHost:
    case cudaMemcpyDefault:
      return true;
  }
  return false;
}

void copy_rows(void* dst, size_t dpitch, const void* src, size_t spitch, size_t width, size_t height) {
  for (size_t r = 0; r < height; ++r)
    std::memcpy(static_cast<char*>(dst) + r * dpitch, static_cast<const char*>(src) + r * spitch, width);
}

// The bytes the copies moved between the host and the device, and the
// copies, by direction, since the process began (vgCudaEmulatorCopies).
std::atomic<unsigned long long> g_up_bytes{0}, g_down_bytes{0}, g_ups{0}, g_downs{0};

// A 2D copy queued on a stream as CUDA queues it: from pageable memory the
// rows are taken now (staged), into pageable memory it is waited for.
cudaError_t queue_copy(void* dst, size_t dpitch, const void* src, size_t spitch, size_t width, size_t height,
                       cudaMemcpyKind kind, cudaStream_t stream) {
  if (width > dpitch || width > spitch) return fail(cudaErrorInvalidValue);
  if (height == 0 || width == 0) return cudaSuccess;
  const size_t dst_bytes = dpitch * (height - 1) + width, src_bytes = spitch * (height - 1) + width;
  if (!copy_holds(dst, dst_bytes, src, src_bytes, kind)) return fail(cudaErrorInvalidValue);
  if (!vg_emu::known_stream(stream)) return fail(cudaErrorInvalidResourceHandle);
  std::lock_guard<std::recursive_mutex> hold(vg_emu::lock());
  const Space from = vg_emu::space_of(src, src_bytes), to = vg_emu::space_of(dst, dst_bytes);
  if ((from == Space::device) != (to == Space::device)) {
    (from == Space::device ? g_down_bytes : g_up_bytes) += width * height;
    ++(from == Space::device ? g_downs : g_ups);
  }
  if (from == Space::pageable) {
    auto staged = std::make_shared<std::vector<char>>(width * height);
    copy_rows(staged->data(), width, src, spitch, width, height);
    vg_emu::enqueue(stream, [=]() { copy_rows(dst, dpitch, staged->data(), width, width, height); });
  } else {
    vg_emu::enqueue(stream, [=]() { copy_rows(dst, dpitch, src, spitch, width, height); });
  }
  if (to == Space::pageable) vg_emu::run_until(stream, vg_emu::queued(stream));
  return cudaSuccess;
}

// The legacy stream's copies: after the blocking streams' work, at once.
cudaError_t copy_now(void* dst, size_t dpitch, const void* src, size_t spitch, size_t width, size_t height,
                     cudaMemcpyKind kind) {
  return queue_copy(dst, dpitch, src, spitch, width, height, kind, nullptr);
}

}  // namespace

extern "C" {

cudaError_t cudaGetDeviceCount(int* count) {
  *count = vg_emu::devices();
  return *count > 0 ? cudaSuccess : fail(cudaErrorNoDevice);
}

cudaError_t cudaGetDevice(int* device) {
  *device = 0;
  return vg_emu::devices() > 0 ? cudaSuccess : fail(cudaErrorNoDevice);
}

cudaError_t cudaSetDevice(int device) {
  return device >= 0 && device < vg_emu::devices() ? cudaSuccess : fail(cudaErrorInvalidDevice);
}

cudaError_t cudaDeviceGetAttribute(int* value, cudaDeviceAttr attr, int device) {
  if (device < 0 || device >= vg_emu::devices()) return fail(cudaErrorInvalidDevice);
  switch (attr) {
    case cudaDevAttrMaxThreadsPerBlock: *value = 1024; break;
    case cudaDevAttrMaxSharedMemoryPerBlock: *value = 48 * 1024; break;
    case cudaDevAttrWarpSize: *value = 32; break;
    case cudaDevAttrMultiProcessorCount: *value = 132; break;
    case cudaDevAttrComputeCapabilityMajor: *value = 9; break;
    case cudaDevAttrComputeCapabilityMinor: *value = 0; break;
    case cudaDevAttrMaxSharedMemoryPerBlockOptin: *value = vg_emu::optin_shared(); break;
    default: return fail(cudaErrorInvalidValue);
  }
  return cudaSuccess;
}

cudaError_t cudaDeviceSynchronize(void) {
  vg_emu::run_all();
  return cudaSuccess;
}

cudaError_t cudaGetLastError(void) { return vg_emu::take_error(); }
cudaError_t cudaPeekAtLastError(void) { return vg_emu::peek_error(); }

const char* cudaGetErrorName(cudaError_t error) {
  switch (error) {
    case cudaSuccess: return "cudaSuccess";
    case cudaErrorInvalidValue: return "cudaErrorInvalidValue";
    case cudaErrorMemoryAllocation: return "cudaErrorMemoryAllocation";
    case cudaErrorInitializationError: return "cudaErrorInitializationError";
    case cudaErrorInvalidConfiguration: return "cudaErrorInvalidConfiguration";
    case cudaErrorInvalidDevicePointer: return "cudaErrorInvalidDevicePointer";
    case cudaErrorInvalidMemcpyDirection: return "cudaErrorInvalidMemcpyDirection";
    case cudaErrorInvalidDeviceFunction: return "cudaErrorInvalidDeviceFunction";
    case cudaErrorNoDevice: return "cudaErrorNoDevice";
    case cudaErrorInvalidDevice: return "cudaErrorInvalidDevice";
    case cudaErrorInvalidResourceHandle: return "cudaErrorInvalidResourceHandle";
    case cudaErrorNotReady: return "cudaErrorNotReady";
    case cudaErrorLaunchOutOfResources: return "cudaErrorLaunchOutOfResources";
    case cudaErrorLaunchFailure: return "cudaErrorLaunchFailure";
  }
  return "cudaErrorUnknown";
}

const char* cudaGetErrorString(cudaError_t error) {
  switch (error) {
    case cudaSuccess: return "no error";
    case cudaErrorInvalidValue: return "invalid argument";
    case cudaErrorMemoryAllocation: return "out of memory";
    case cudaErrorInitializationError: return "initialization error";
    case cudaErrorInvalidConfiguration: return "invalid configuration argument";
    case cudaErrorInvalidDevicePointer: return "invalid device pointer";
    case cudaErrorInvalidMemcpyDirection: return "invalid copy direction for memcpy";
    case cudaErrorInvalidDeviceFunction: return "invalid device function";
    case cudaErrorNoDevice: return "no CUDA-capable device is detected (the CUDA emulator, VG_CUDA_EMULATOR_DEVICES=0)";
    case cudaErrorInvalidDevice: return "invalid device ordinal";
    case cudaErrorInvalidResourceHandle: return "invalid resource handle";
    case cudaErrorNotReady: return "device not ready";
    case cudaErrorLaunchOutOfResources: return "too many resources requested for launch";
    case cudaErrorLaunchFailure: return "unspecified launch failure";
  }
  return "unknown error";
}

cudaError_t cudaMalloc(void** ptr, size_t bytes) {
  *ptr = nullptr;
  if (vg_emu::devices() <= 0) return fail(cudaErrorNoDevice);
  *ptr = vg_emu::allocate(bytes, Space::device);
  return *ptr ? cudaSuccess : fail(cudaErrorMemoryAllocation);
}

cudaError_t cudaFree(void* ptr) {
  if (!ptr) return cudaSuccess;
  vg_emu::run_all();  // cudaFree waits for the device
  return vg_emu::release(ptr, Space::device) ? cudaSuccess : fail(cudaErrorInvalidDevicePointer);
}

cudaError_t cudaMallocHost(void** ptr, size_t bytes) {
  *ptr = nullptr;
  if (vg_emu::devices() <= 0) return fail(cudaErrorNoDevice);
  *ptr = vg_emu::allocate(bytes, Space::pinned);
  return *ptr ? cudaSuccess : fail(cudaErrorMemoryAllocation);
}

cudaError_t cudaFreeHost(void* ptr) {
  if (!ptr) return cudaSuccess;
  vg_emu::run_all();
  return vg_emu::release(ptr, Space::pinned) ? cudaSuccess : fail(cudaErrorInvalidValue);
}

cudaError_t cudaPointerGetAttributes(cudaPointerAttributes* attributes, const void* ptr) {
  const Space s = vg_emu::space_of(ptr, 1);
  attributes->type = s == Space::device ? cudaMemoryTypeDevice
                     : s == Space::pinned ? cudaMemoryTypeHost
                                          : cudaMemoryTypeUnregistered;
  attributes->device = 0;
  attributes->devicePointer = s == Space::pageable ? nullptr : const_cast<void*>(ptr);
  attributes->hostPointer = s == Space::pageable ? nullptr : const_cast<void*>(ptr);
  return cudaSuccess;
}

cudaError_t cudaMemcpy(void* dst, const void* src, size_t bytes, cudaMemcpyKind kind) {
  return copy_now(dst, bytes, src, bytes, bytes, 1, kind);
}

cudaError_t cudaMemcpyAsync(void* dst, const void* src, size_t bytes, cudaMemcpyKind kind, cudaStream_t stream) {
  return queue_copy(dst, bytes, src, bytes, bytes, 1, kind, stream);
}

cudaError_t cudaMemcpy2D(void* dst, size_t dpitch, const void* src, size_t spitch, size_t width, size_t height,
                         cudaMemcpyKind kind) {
  return copy_now(dst, dpitch, src, spitch, width, height, kind);
}

cudaError_t cudaMemcpy2DAsync(void* dst, size_t dpitch, const void* src, size_t spitch, size_t width, size_t height,
                              cudaMemcpyKind kind, cudaStream_t stream) {
  return queue_copy(dst, dpitch, src, spitch, width, height, kind, stream);
}

cudaError_t cudaMemsetAsync(void* ptr, int value, size_t bytes, cudaStream_t stream) {
  if (!device_in(ptr, bytes)) return fail(cudaErrorInvalidValue);
  if (!vg_emu::known_stream(stream)) return fail(cudaErrorInvalidResourceHandle);
  vg_emu::enqueue(stream, [=]() { std::memset(ptr, value, bytes); });
  return cudaSuccess;
}

cudaError_t cudaMemset(void* ptr, int value, size_t bytes) { return cudaMemsetAsync(ptr, value, bytes, nullptr); }

cudaError_t cudaStreamCreate(cudaStream_t* stream) { return cudaStreamCreateWithFlags(stream, cudaStreamDefault); }

cudaError_t cudaStreamCreateWithFlags(cudaStream_t* stream, unsigned int flags) {
  if (vg_emu::devices() <= 0) return fail(cudaErrorNoDevice);
  *stream = vg_emu::new_stream((flags & cudaStreamNonBlocking) == 0);
  return cudaSuccess;
}

cudaError_t cudaStreamDestroy(cudaStream_t stream) {
  if (!stream || !vg_emu::known_stream(stream)) return fail(cudaErrorInvalidResourceHandle);
  vg_emu::destroy_stream(stream);
  return cudaSuccess;
}

cudaError_t cudaStreamSynchronize(cudaStream_t stream) {
  if (!vg_emu::known_stream(stream)) return fail(cudaErrorInvalidResourceHandle);
  if (!stream) return cudaDeviceSynchronize();
  vg_emu::run_until(stream, vg_emu::queued(stream));
  return cudaSuccess;
}

cudaError_t cudaStreamQuery(cudaStream_t stream) {
  if (!vg_emu::known_stream(stream)) return fail(cudaErrorInvalidResourceHandle);
  std::lock_guard<std::recursive_mutex> hold(vg_emu::lock());
  return vg_emu::reached(stream, vg_emu::queued(stream)) ? cudaSuccess : fail(cudaErrorNotReady);
}

cudaError_t cudaStreamWaitEvent(cudaStream_t stream, cudaEvent_t event, unsigned int) {
  if (!event || !vg_emu::known_stream(stream)) return fail(cudaErrorInvalidResourceHandle);
  std::lock_guard<std::recursive_mutex> hold(vg_emu::lock());
  CUstream_st* on = event->stream;  // the event as it is now, not as a later record makes it
  const uint64_t mark = event->mark;
  vg_emu::enqueue(stream, [on, mark]() { vg_emu::run_until(on, mark); });
  return cudaSuccess;
}

cudaError_t cudaEventCreate(cudaEvent_t* event) { return cudaEventCreateWithFlags(event, cudaEventDefault); }

cudaError_t cudaEventCreateWithFlags(cudaEvent_t* event, unsigned int) {
  if (vg_emu::devices() <= 0) return fail(cudaErrorNoDevice);
  *event = new CUevent_st;
  return cudaSuccess;
}

cudaError_t cudaEventDestroy(cudaEvent_t event) {
  if (!event) return fail(cudaErrorInvalidResourceHandle);
  delete event;
  return cudaSuccess;
}

cudaError_t cudaEventRecord(cudaEvent_t event, cudaStream_t stream) {
  if (!event || !vg_emu::known_stream(stream)) return fail(cudaErrorInvalidResourceHandle);
  std::lock_guard<std::recursive_mutex> hold(vg_emu::lock());
  event->stream = stream;
  event->mark = vg_emu::queued(stream);
  return cudaSuccess;
}

cudaError_t cudaEventSynchronize(cudaEvent_t event) {
  if (!event) return fail(cudaErrorInvalidResourceHandle);
  vg_emu::run_until(event->stream, event->mark);
  return cudaSuccess;
}

cudaError_t cudaEventQuery(cudaEvent_t event) {
  if (!event) return fail(cudaErrorInvalidResourceHandle);
  std::lock_guard<std::recursive_mutex> hold(vg_emu::lock());
  return vg_emu::reached(event->stream, event->mark) ? cudaSuccess : fail(cudaErrorNotReady);
}

cudaError_t cudaEventElapsedTime(float* ms, cudaEvent_t start, cudaEvent_t end) {
  if (!start || !end) return fail(cudaErrorInvalidResourceHandle);
  *ms = 0.f;  // the emulator keeps no time
  return cudaSuccess;
}

cudaError_t cudaFuncGetAttributes(cudaFuncAttributes* attributes, const void* func) {
  std::memset(attributes, 0, sizeof *attributes);
  attributes->maxThreadsPerBlock = 1024;
  attributes->numRegs = 32;
  attributes->ptxVersion = attributes->binaryVersion = 90;
  attributes->maxDynamicSharedSizeBytes = vg_emu::max_dynamic_shared(func);
  return cudaSuccess;
}

cudaError_t cudaFuncSetAttribute(const void* func, cudaFuncAttribute attr, int value) {
  if (attr == cudaFuncAttributeMaxDynamicSharedMemorySize) {
    const cudaError_t err = vg_emu::set_max_dynamic_shared(func, value);
    return err == cudaSuccess ? err : fail(err);
  }
  return cudaSuccess;
}

// vguide's own, not CUDA's: what the copies moved since the process began
// (any pointer may be null). A test finds it with dlsym on libcuda.so.1:
// a real driver has none.
void vgCudaEmulatorCopies(unsigned long long* to_device_bytes, unsigned long long* to_host_bytes,
                          unsigned long long* to_device_copies, unsigned long long* to_host_copies) {
  if (to_device_bytes) *to_device_bytes = g_up_bytes.load();
  if (to_host_bytes) *to_host_bytes = g_down_bytes.load();
  if (to_device_copies) *to_device_copies = g_ups.load();
  if (to_host_copies) *to_host_copies = g_downs.load();
}

}  // extern "C"

namespace {
// Every process that loads the emulator says so once: its CUDA work ran on
// the CPU, and whatever it timed is no GPU's.
struct Banner {
  Banner() {
    if (!std::getenv("VG_CUDA_EMULATOR_QUIET"))
      std::fprintf(stderr, "vguide CUDA emulator: the CUDA stages run on the CPU (cuda/emulator/README.md); "
                           "their times are not a GPU's\n");
  }
} banner;
}  // namespace
