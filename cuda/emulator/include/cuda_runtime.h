// vguide's CUDA emulator (cuda/emulator/README.md): the part of the CUDA
// runtime API and of the device's built-ins that vguide's kernels and stage
// classes use, run on the CPU. Built with -Dcuda-emulator=true, this header
// stands in for the toolkit's: the .cu sources are compiled by the host's
// C++ compiler with __CUDACC__ and __CUDA_ARCH__ defined, so they take their
// device paths, and every kernel launch (VG_LAUNCH, kernels/launch.cuh) is
// queued on its stream and run later, a block at a time, each of its threads
// a fiber that switches at __syncthreads and the warp's collectives.
//
// What it models, so that tests catch what a GPU would punish:
// - streams run their work only when something waits for it (a stream or an
//   event synchronised, a wait on another stream reaching it, a copy into
//   pageable memory), so a result read before its wait is not there yet;
// - events, and streams waiting for them on the device;
// - new device and page-locked memory is filled with a pattern, not zeros;
// - a launch is checked (block size, grid, dynamic shared memory against
//   the kernel's limit) and fails as CUDA's would;
// - one device, an sm_90 with 227 KB of shared memory a block when asked.
// What it does not: timing, memory spaces (a device pointer is a host one),
// races between threads that do not synchronise (a block's threads run one
// after another between its barriers).
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <functional>
#include <tuple>
#include <type_traits>
#include <utility>

#define VG_CUDA_EMULATOR 1
#define CUDART_VERSION 12000

enum cudaError_t {
  cudaSuccess = 0,
  cudaErrorInvalidValue = 1,
  cudaErrorMemoryAllocation = 2,
  cudaErrorInitializationError = 3,
  cudaErrorInvalidConfiguration = 9,
  cudaErrorInvalidDevicePointer = 17,
  cudaErrorInvalidMemcpyDirection = 21,
  cudaErrorInvalidDeviceFunction = 98,
  cudaErrorNoDevice = 100,
  cudaErrorInvalidDevice = 101,
  cudaErrorInvalidResourceHandle = 400,
  cudaErrorNotReady = 600,
  cudaErrorLaunchOutOfResources = 701,
  cudaErrorLaunchFailure = 719,
};
typedef enum cudaError_t cudaError;

enum cudaMemcpyKind {
  cudaMemcpyHostToHost = 0,
  cudaMemcpyHostToDevice = 1,
  cudaMemcpyDeviceToHost = 2,
  cudaMemcpyDeviceToDevice = 3,
  cudaMemcpyDefault = 4,
};

enum cudaMemoryType {
  cudaMemoryTypeUnregistered = 0,
  cudaMemoryTypeHost = 1,
  cudaMemoryTypeDevice = 2,
  cudaMemoryTypeManaged = 3,
};

struct cudaPointerAttributes {
  enum cudaMemoryType type;
  int device;
  void* devicePointer;
  void* hostPointer;
};

enum cudaDeviceAttr {
  cudaDevAttrMaxThreadsPerBlock = 1,
  cudaDevAttrMaxSharedMemoryPerBlock = 8,
  cudaDevAttrWarpSize = 10,
  cudaDevAttrMultiProcessorCount = 16,
  cudaDevAttrComputeCapabilityMajor = 75,
  cudaDevAttrComputeCapabilityMinor = 76,
  cudaDevAttrMaxSharedMemoryPerBlockOptin = 97,
};

enum cudaFuncAttribute {
  cudaFuncAttributeMaxDynamicSharedMemorySize = 8,
  cudaFuncAttributePreferredSharedMemoryCarveout = 9,
};

struct cudaFuncAttributes {
  size_t sharedSizeBytes;
  size_t constSizeBytes;
  size_t localSizeBytes;
  int maxThreadsPerBlock;
  int numRegs;
  int ptxVersion;
  int binaryVersion;
  int cacheModeCA;
  int maxDynamicSharedSizeBytes;
  int preferredShmemCarveout;
};

#define cudaStreamDefault 0x00
#define cudaStreamNonBlocking 0x01
#define cudaEventDefault 0x00
#define cudaEventBlockingSync 0x01
#define cudaEventDisableTiming 0x02

typedef struct CUstream_st* cudaStream_t;
typedef struct CUevent_st* cudaEvent_t;

struct uint3 {
  unsigned int x, y, z;
};
struct dim3 {
  unsigned int x, y, z;
  constexpr dim3(unsigned int vx = 1, unsigned int vy = 1, unsigned int vz = 1) : x(vx), y(vy), z(vz) {}
  constexpr dim3(uint3 v) : x(v.x), y(v.y), z(v.z) {}
};

// The runtime API (C linkage, as cudart's).
extern "C" {
cudaError_t cudaGetDeviceCount(int* count);
cudaError_t cudaGetDevice(int* device);
cudaError_t cudaSetDevice(int device);
cudaError_t cudaDeviceGetAttribute(int* value, enum cudaDeviceAttr attr, int device);
cudaError_t cudaDeviceSynchronize(void);
cudaError_t cudaGetLastError(void);
cudaError_t cudaPeekAtLastError(void);
const char* cudaGetErrorString(cudaError_t error);
const char* cudaGetErrorName(cudaError_t error);

cudaError_t cudaMalloc(void** ptr, size_t bytes);
cudaError_t cudaFree(void* ptr);
cudaError_t cudaMallocHost(void** ptr, size_t bytes);
cudaError_t cudaFreeHost(void* ptr);
cudaError_t cudaPointerGetAttributes(struct cudaPointerAttributes* attributes, const void* ptr);

cudaError_t cudaMemcpy(void* dst, const void* src, size_t bytes, enum cudaMemcpyKind kind);
cudaError_t cudaMemcpyAsync(void* dst, const void* src, size_t bytes, enum cudaMemcpyKind kind, cudaStream_t stream);
cudaError_t cudaMemcpy2D(void* dst, size_t dpitch, const void* src, size_t spitch, size_t width, size_t height,
                         enum cudaMemcpyKind kind);
cudaError_t cudaMemcpy2DAsync(void* dst, size_t dpitch, const void* src, size_t spitch, size_t width, size_t height,
                              enum cudaMemcpyKind kind, cudaStream_t stream);
cudaError_t cudaMemset(void* ptr, int value, size_t bytes);
cudaError_t cudaMemsetAsync(void* ptr, int value, size_t bytes, cudaStream_t stream);

cudaError_t cudaStreamCreate(cudaStream_t* stream);
cudaError_t cudaStreamCreateWithFlags(cudaStream_t* stream, unsigned int flags);
cudaError_t cudaStreamDestroy(cudaStream_t stream);
cudaError_t cudaStreamSynchronize(cudaStream_t stream);
cudaError_t cudaStreamQuery(cudaStream_t stream);
cudaError_t cudaStreamWaitEvent(cudaStream_t stream, cudaEvent_t event, unsigned int flags);

cudaError_t cudaEventCreate(cudaEvent_t* event);
cudaError_t cudaEventCreateWithFlags(cudaEvent_t* event, unsigned int flags);
cudaError_t cudaEventDestroy(cudaEvent_t event);
cudaError_t cudaEventRecord(cudaEvent_t event, cudaStream_t stream);
cudaError_t cudaEventSynchronize(cudaEvent_t event);
cudaError_t cudaEventQuery(cudaEvent_t event);
cudaError_t cudaEventElapsedTime(float* ms, cudaEvent_t start, cudaEvent_t end);

cudaError_t cudaFuncGetAttributes(struct cudaFuncAttributes* attributes, const void* func);
cudaError_t cudaFuncSetAttribute(const void* func, enum cudaFuncAttribute attr, int value);
}

template <typename T>
inline cudaError_t cudaMalloc(T** ptr, size_t bytes) {
  return cudaMalloc(reinterpret_cast<void**>(ptr), bytes);
}
template <typename T>
inline cudaError_t cudaMallocHost(T** ptr, size_t bytes) {
  return cudaMallocHost(reinterpret_cast<void**>(ptr), bytes);
}
template <typename T>
inline cudaError_t cudaFuncGetAttributes(struct cudaFuncAttributes* attributes, T* func) {
  return cudaFuncGetAttributes(attributes, reinterpret_cast<const void*>(func));
}
template <typename T>
inline cudaError_t cudaFuncSetAttribute(T* func, enum cudaFuncAttribute attr, int value) {
  return cudaFuncSetAttribute(reinterpret_cast<const void*>(func), attr, value);
}

namespace vg_emu {

// The thread now running a kernel's code: its indices, and the launch's.
struct ThreadState {
  uint3 thread_idx{0, 0, 0};
  uint3 block_idx{0, 0, 0};
  dim3 block_dim{1, 1, 1};
  dim3 grid_dim{1, 1, 1};
  void* dynamic_shared = nullptr;
};
extern thread_local ThreadState t_state;

// One launch, queued: its geometry and its body (the kernel called with its
// arguments, copied at the launch as CUDA copies them).
void enqueue_launch(const void* kernel, dim3 grid, dim3 block, size_t shared, cudaStream_t stream,
                    std::function<void()> body);

// The collectives a running thread calls (they switch to the block's other
// threads until all have arrived).
void sync_block();
void sync_warp(unsigned mask);
uint64_t warp_shuffle_xor(unsigned mask, uint64_t value, int lane_mask, int width);
unsigned warp_ballot(unsigned mask, bool predicate);

template <typename Kernel>
struct Launcher {
  Kernel* kernel;
  dim3 grid, block;
  size_t shared;
  cudaStream_t stream;
  template <typename... Args>
  void operator()(Args&&... args) const {
    Kernel* k = kernel;
    auto copied = std::make_tuple(std::decay_t<Args>(std::forward<Args>(args))...);
    enqueue_launch(reinterpret_cast<const void*>(k), grid, block, shared, stream,
                   [k, copied]() { std::apply(k, copied); });
  }
};

template <typename Kernel>
inline Launcher<Kernel> launch(Kernel* kernel, dim3 grid, dim3 block, size_t shared = 0,
                               cudaStream_t stream = nullptr) {
  return Launcher<Kernel>{kernel, grid, block, shared, stream};
}

}  // namespace vg_emu

#ifdef __CUDACC__
// The device's side: the qualifiers, the indices and the built-ins.
#define __global__
#define __device__
#define __host__
#define __forceinline__ inline
#define __noinline__
// A block runs alone (its threads fibers of one host thread, one block at a
// time, the emulator's lock held), so a block's shared memory is a static.
#define __shared__ static
#define __constant__ static
#define __launch_bounds__(...)
#define VG_DYNAMIC_SHARED(type, name) type* name = static_cast<type*>(::vg_emu::t_state.dynamic_shared)

#define threadIdx (::vg_emu::t_state.thread_idx)
#define blockIdx (::vg_emu::t_state.block_idx)
#define blockDim (::vg_emu::t_state.block_dim)
#define gridDim (::vg_emu::t_state.grid_dim)
#define warpSize 32

inline void __syncthreads() { ::vg_emu::sync_block(); }
inline void __syncwarp(unsigned mask = 0xffffffffu) { ::vg_emu::sync_warp(mask); }
inline void __threadfence_block() {}
inline void __threadfence() {}

template <typename T>
inline T __shfl_xor_sync(unsigned mask, T value, int lane_mask, int width = 32) {
  static_assert(sizeof(T) <= sizeof(uint64_t) && std::is_trivially_copyable<T>::value, "a register's value");
  uint64_t in = 0;
  std::memcpy(&in, &value, sizeof(T));
  const uint64_t out = ::vg_emu::warp_shuffle_xor(mask, in, lane_mask, width);
  T result;
  std::memcpy(&result, &out, sizeof(T));
  return result;
}
inline unsigned __ballot_sync(unsigned mask, int predicate) { return ::vg_emu::warp_ballot(mask, predicate != 0); }
inline int __popc(unsigned v) { return __builtin_popcount(v); }
inline int __popcll(unsigned long long v) { return __builtin_popcountll(v); }

// Atomics: a thread runs alone between its block's barriers, so each
// read-modify-write is whole.
template <typename T, typename U>
inline T atomicAdd(T* a, U v) {
  const T old = *a;
  *a = static_cast<T>(old + static_cast<T>(v));
  return old;
}
template <typename T, typename U>
inline T atomicSub(T* a, U v) {
  const T old = *a;
  *a = static_cast<T>(old - static_cast<T>(v));
  return old;
}
template <typename T, typename U>
inline T atomicMin(T* a, U v) {
  const T old = *a;
  if (static_cast<T>(v) < old) *a = static_cast<T>(v);
  return old;
}
template <typename T, typename U>
inline T atomicMax(T* a, U v) {
  const T old = *a;
  if (static_cast<T>(v) > old) *a = static_cast<T>(v);
  return old;
}
template <typename T, typename U>
inline T atomicOr(T* a, U v) {
  const T old = *a;
  *a = static_cast<T>(old | static_cast<T>(v));
  return old;
}
template <typename T, typename U>
inline T atomicAnd(T* a, U v) {
  const T old = *a;
  *a = static_cast<T>(old & static_cast<T>(v));
  return old;
}
template <typename T, typename U>
inline T atomicExch(T* a, U v) {
  const T old = *a;
  *a = static_cast<T>(v);
  return old;
}
template <typename T, typename U, typename V>
inline T atomicCAS(T* a, U compare, V v) {
  const T old = *a;
  if (old == static_cast<T>(compare)) *a = static_cast<T>(v);
  return old;
}

// Conversions in the default rounding (to nearest, ties to even).
inline int __float2int_rn(float v) { return static_cast<int>(std::nearbyint(v)); }
inline int __double2int_rn(double v) { return static_cast<int>(std::nearbyint(v)); }
inline int __float2int_rd(float v) { return static_cast<int>(std::floor(v)); }
inline int __float2int_rz(float v) { return static_cast<int>(v); }
inline int __float_as_int(float v) {
  int i;
  std::memcpy(&i, &v, sizeof i);
  return i;
}
inline float __int_as_float(int i) {
  float v;
  std::memcpy(&v, &i, sizeof v);
  return v;
}
template <typename T>
inline T __ldg(const T* p) {
  return *p;
}

// The device's min and max, in the global namespace as CUDA's.
#define VG_EMU_MINMAX(T)                              \
  inline T min(T a, T b) { return b < a ? b : a; }    \
  inline T max(T a, T b) { return a < b ? b : a; }
VG_EMU_MINMAX(int)
VG_EMU_MINMAX(unsigned int)
VG_EMU_MINMAX(long)
VG_EMU_MINMAX(unsigned long)
VG_EMU_MINMAX(long long)
VG_EMU_MINMAX(unsigned long long)
#undef VG_EMU_MINMAX
inline float min(float a, float b) { return std::fmin(a, b); }
inline float max(float a, float b) { return std::fmax(a, b); }
inline double min(double a, double b) { return std::fmin(a, b); }
inline double max(double a, double b) { return std::fmax(a, b); }
#endif  // __CUDACC__
