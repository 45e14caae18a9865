// vguide's CUDA emulator: the driver API that libgstcuda loads from
// libcuda.so.1 (gst_cuda_load_library: every symbol of its table must be
// there). The emulator's library is libcuda.so.1, so the plugin's
// GstCudaContexts, GstCudaMemory and their copies work on the emulator's
// memory and streams. Contexts are a push/pop stack a thread; GL, texture
// and module calls say "not supported".
#include <cuda_runtime.h>

#include <cstring>
#include <vector>

#include "emulator_internal.h"

using vg_emu::Space;

namespace {

typedef int CUresult;
typedef int CUdevice;
typedef unsigned long long CUdeviceptr;
struct CUctx_st {
  CUdevice device;
};
typedef CUctx_st* CUcontext;

constexpr CUresult kSuccess = 0, kInvalidValue = 1, kOutOfMemory = 2, kNoDevice = 100, kInvalidDevice = 101,
                   kInvalidContext = 201, kNotSupported = 801;

// CUDA_MEMCPY2D (cuda.h's layout).
struct Memcpy2D {
  size_t srcXInBytes, srcY;
  int srcMemoryType;
  const void* srcHost;
  CUdeviceptr srcDevice;
  void* srcArray;
  size_t srcPitch;
  size_t dstXInBytes, dstY;
  int dstMemoryType;
  void* dstHost;
  CUdeviceptr dstDevice;
  void* dstArray;
  size_t dstPitch;
  size_t WidthInBytes, Height;
};
constexpr int kMemoryHost = 1, kMemoryDevice = 2, kMemoryArray = 3, kMemoryUnified = 4;

thread_local std::vector<CUcontext> t_contexts;

CUresult from_runtime(cudaError_t err) {
  switch (err) {
    case cudaSuccess: return kSuccess;
    case cudaErrorMemoryAllocation: return kOutOfMemory;
    case cudaErrorNoDevice: return kNoDevice;
    default: return kInvalidValue;
  }
}

// A copy's side as the runtime's pointer and whether it is the device's.
bool side(int type, const void* host, CUdeviceptr device, size_t x, size_t y, size_t pitch, const char*& at,
          bool& on_device) {
  const char* base = nullptr;
  if (type == kMemoryHost) {
    base = static_cast<const char*>(host);
    on_device = false;
  } else if (type == kMemoryDevice || type == kMemoryUnified) {
    base = reinterpret_cast<const char*>(device);
    on_device = true;
  } else {
    return false;  // arrays: not emulated
  }
  at = base + y * pitch + x;
  return true;
}

CUresult copy2d(const Memcpy2D* c, CUstream_st* stream) {
  const char *src = nullptr, *dst = nullptr;
  bool src_dev = false, dst_dev = false;
  if (!c || c->srcMemoryType == kMemoryArray || c->dstMemoryType == kMemoryArray) return kNotSupported;
  if (!side(c->srcMemoryType, c->srcHost, c->srcDevice, c->srcXInBytes, c->srcY, c->srcPitch, src, src_dev) ||
      !side(c->dstMemoryType, c->dstHost, c->dstDevice, c->dstXInBytes, c->dstY, c->dstPitch, dst, dst_dev))
    return kInvalidValue;
  const cudaMemcpyKind kind = src_dev ? (dst_dev ? cudaMemcpyDeviceToDevice : cudaMemcpyDeviceToHost)
                                      : (dst_dev ? cudaMemcpyHostToDevice : cudaMemcpyHostToHost);
  const size_t spitch = c->Height > 1 ? c->srcPitch : c->WidthInBytes;
  const size_t dpitch = c->Height > 1 ? c->dstPitch : c->WidthInBytes;
  return from_runtime(cudaMemcpy2DAsync(const_cast<char*>(dst), dpitch, src, spitch, c->WidthInBytes, c->Height, kind,
                                        stream));
}

}  // namespace

extern "C" {

CUresult cuInit(unsigned int) { return vg_emu::devices() > 0 ? kSuccess : kNoDevice; }

CUresult cuDriverGetVersion(int* version) {
  *version = 12000;
  return kSuccess;
}

CUresult cuGetErrorName(CUresult error, const char** name) {
  switch (error) {
    case kSuccess: *name = "CUDA_SUCCESS"; break;
    case kInvalidValue: *name = "CUDA_ERROR_INVALID_VALUE"; break;
    case kOutOfMemory: *name = "CUDA_ERROR_OUT_OF_MEMORY"; break;
    case kNoDevice: *name = "CUDA_ERROR_NO_DEVICE"; break;
    case kInvalidDevice: *name = "CUDA_ERROR_INVALID_DEVICE"; break;
    case kInvalidContext: *name = "CUDA_ERROR_INVALID_CONTEXT"; break;
    case kNotSupported: *name = "CUDA_ERROR_NOT_SUPPORTED"; break;
    default: *name = "CUDA_ERROR_UNKNOWN"; break;
  }
  return kSuccess;
}

CUresult cuGetErrorString(CUresult error, const char** text) {
  switch (error) {
    case kSuccess: *text = "no error"; break;
    case kInvalidValue: *text = "invalid argument"; break;
    case kOutOfMemory: *text = "out of memory"; break;
    case kNoDevice: *text = "no CUDA-capable device is detected (the CUDA emulator, VG_CUDA_EMULATOR_DEVICES=0)"; break;
    case kInvalidDevice: *text = "invalid device ordinal"; break;
    case kInvalidContext: *text = "invalid device context"; break;
    case kNotSupported: *text = "operation not supported (by vguide's CUDA emulator)"; break;
    default: *text = "unknown error"; break;
  }
  return kSuccess;
}

CUresult cuDeviceGetCount(int* count) {
  *count = vg_emu::devices();
  return kSuccess;
}

CUresult cuDeviceGet(CUdevice* device, int ordinal) {
  if (ordinal < 0 || ordinal >= vg_emu::devices()) return kInvalidDevice;
  *device = ordinal;
  return kSuccess;
}

CUresult cuDeviceGetName(char* name, int length, CUdevice device) {
  if (device < 0 || device >= vg_emu::devices() || length <= 0) return kInvalidValue;
  std::strncpy(name, "vguide CUDA emulator", static_cast<size_t>(length) - 1);
  name[length - 1] = '\0';
  return kSuccess;
}

CUresult cuDeviceGetAttribute(int* value, int attribute, CUdevice device) {
  if (device < 0 || device >= vg_emu::devices()) return kInvalidDevice;
  switch (attribute) {
    case 1: *value = 1024; break;           // max threads per block
    case 8: *value = 48 * 1024; break;      // shared memory per block
    case 10: *value = 32; break;            // warp size
    case 11: *value = 2147483647; break;    // max pitch
    case 14: *value = 512; break;           // texture alignment
    case 16: *value = 132; break;           // multiprocessors
    case 41: *value = 1; break;             // unified addressing
    case 51: *value = 32; break;            // texture pitch alignment
    case 75: *value = 9; break;             // compute capability
    case 76: *value = 0; break;
    case 97: *value = vg_emu::optin_shared(); break;
    default: *value = 0; break;
  }
  return kSuccess;
}

CUresult cuDeviceCanAccessPeer(int* can, CUdevice, CUdevice) {
  *can = 0;
  return kSuccess;
}

CUresult cuCtxCreate_v2(CUcontext* context, unsigned int, CUdevice device) {
  if (device < 0 || device >= vg_emu::devices()) return kInvalidDevice;
  *context = new CUctx_st{device};
  t_contexts.push_back(*context);  // made current, as cuCtxCreate's
  return kSuccess;
}

CUresult cuCtxDestroy_v2(CUcontext context) {
  if (!context) return kInvalidContext;
  vg_emu::run_all();
  for (auto it = t_contexts.begin(); it != t_contexts.end();)
    it = *it == context ? t_contexts.erase(it) : it + 1;
  delete context;
  return kSuccess;
}

CUresult cuCtxPushCurrent_v2(CUcontext context) {
  if (!context) return kInvalidContext;
  t_contexts.push_back(context);
  return kSuccess;
}

CUresult cuCtxPopCurrent_v2(CUcontext* context) {
  if (t_contexts.empty()) return kInvalidContext;
  if (context) *context = t_contexts.back();
  t_contexts.pop_back();
  return kSuccess;
}

CUresult cuCtxEnablePeerAccess(CUcontext, unsigned int) { return kNotSupported; }
CUresult cuCtxDisablePeerAccess(CUcontext) { return kNotSupported; }

CUresult cuMemAlloc_v2(CUdeviceptr* ptr, size_t bytes) {
  void* p = nullptr;
  const CUresult r = from_runtime(cudaMalloc(&p, bytes));
  *ptr = reinterpret_cast<CUdeviceptr>(p);
  return r;
}

CUresult cuMemAllocPitch_v2(CUdeviceptr* ptr, size_t* pitch, size_t width, size_t height, unsigned int) {
  *pitch = (width + 255) / 256 * 256;
  return cuMemAlloc_v2(ptr, *pitch * height);
}

CUresult cuMemFree_v2(CUdeviceptr ptr) { return from_runtime(cudaFree(reinterpret_cast<void*>(ptr))); }
CUresult cuMemAllocHost_v2(void** ptr, size_t bytes) { return from_runtime(cudaMallocHost(ptr, bytes)); }
CUresult cuMemFreeHost(void* ptr) { return from_runtime(cudaFreeHost(ptr)); }

CUresult cuMemcpy2D_v2(const Memcpy2D* copy) { return copy2d(copy, nullptr); }
CUresult cuMemcpy2DAsync_v2(const Memcpy2D* copy, CUstream_st* stream) { return copy2d(copy, stream); }

CUresult cuStreamCreate(CUstream_st** stream, unsigned int flags) {
  return from_runtime(cudaStreamCreateWithFlags(stream, flags));
}
CUresult cuStreamDestroy(CUstream_st* stream) { return from_runtime(cudaStreamDestroy(stream)); }
CUresult cuStreamDestroy_v2(CUstream_st* stream) { return cuStreamDestroy(stream); }
CUresult cuStreamSynchronize(CUstream_st* stream) { return from_runtime(cudaStreamSynchronize(stream)); }

// Not emulated: GL interop, textures, modules and their launches.
CUresult cuGLGetDevices_v2(unsigned int*, CUdevice*, unsigned int, int) { return kNotSupported; }
CUresult cuGraphicsGLRegisterBuffer(void**, unsigned int, unsigned int) { return kNotSupported; }
CUresult cuGraphicsGLRegisterImage(void**, unsigned int, unsigned int, unsigned int) { return kNotSupported; }
CUresult cuGraphicsMapResources(unsigned int, void**, CUstream_st*) { return kNotSupported; }
CUresult cuGraphicsUnmapResources(unsigned int, void**, CUstream_st*) { return kNotSupported; }
CUresult cuGraphicsResourceGetMappedPointer_v2(CUdeviceptr*, size_t*, void*) { return kNotSupported; }
CUresult cuGraphicsResourceSetMapFlags_v2(void*, unsigned int) { return kNotSupported; }
CUresult cuGraphicsSubResourceGetMappedArray(void**, void*, unsigned int, unsigned int) { return kNotSupported; }
CUresult cuGraphicsUnregisterResource(void*) { return kNotSupported; }
CUresult cuTexObjectCreate(unsigned long long*, const void*, const void*, const void*) { return kNotSupported; }
CUresult cuTexObjectDestroy(unsigned long long) { return kNotSupported; }
CUresult cuModuleLoadData(void**, const void*) { return kNotSupported; }
CUresult cuModuleUnload(void*) { return kNotSupported; }
CUresult cuModuleGetFunction(void**, void*, const char*) { return kNotSupported; }
CUresult cuLaunchKernel(void*, unsigned int, unsigned int, unsigned int, unsigned int, unsigned int, unsigned int,
                        unsigned int, CUstream_st*, void**, void**) {
  return kNotSupported;
}

}  // extern "C"
