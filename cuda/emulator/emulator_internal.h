// The emulator's own interface, between its runtime API (runtime.cpp), its
// driver API (driver.cpp, for libgstcuda) and its execution (emulator.cpp).
#pragma once

#include <cuda_runtime.h>

#include <cstdint>
#include <functional>
#include <mutex>

namespace vg_emu {

std::recursive_mutex& lock();

// Memory: a device pointer is a host one; the emulator knows which
// allocations are the device's and which are page-locked.
enum class Space { pageable, device, pinned };
void* allocate(size_t bytes, Space space);
bool release(void* p, Space space);
Space space_of(const void* p, size_t bytes);  // pageable unless [p, p + bytes) lies in one allocation

// Streams: work queued, run when waited for. A null stream is the legacy
// default stream (its work runs at once, after the blocking streams').
CUstream_st* new_stream(bool blocking);
void destroy_stream(CUstream_st* s);
bool known_stream(CUstream_st* s);
void enqueue(CUstream_st* s, std::function<void()> work);
uint64_t queued(CUstream_st* s);
bool reached(CUstream_st* s, uint64_t mark);
void run_until(CUstream_st* s, uint64_t mark);
void run_all();

void set_error(cudaError_t err);
cudaError_t take_error();
cudaError_t peek_error();

void note_synchronising_kernel(const void* kernel);
cudaError_t set_max_dynamic_shared(const void* kernel, int bytes);
int max_dynamic_shared(const void* kernel);
int optin_shared();
int devices();  // 1, or VG_CUDA_EMULATOR_DEVICES
long emulated_launches();

}  // namespace vg_emu
