// vguide's CUDA emulator: the runtime API of include/cuda_runtime.h, and the
// kernels' execution (see that header and README.md). One lock covers all
// of it: the streams' work runs on whichever host thread waits for it, one
// launch at a time.
#include <cuda_runtime.h>

#include <sys/mman.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <unordered_map>
#include <vector>

#include "emulator_internal.h"

#if !defined(__x86_64__)
#include <ucontext.h>
#endif

namespace vg_emu {

thread_local ThreadState t_state;

namespace {

// New device and page-locked memory, and shared memory, is filled with this
// (VG_CUDA_EMULATOR_FILL, a byte, to try another).
unsigned char fresh_byte() {
  static const int byte = [] {
    const char* given = std::getenv("VG_CUDA_EMULATOR_FILL");
    return given ? static_cast<int>(std::strtol(given, nullptr, 0)) & 0xff : 0xA5;
  }();
  return static_cast<unsigned char>(byte);
}
constexpr int kMaxThreads = 1024;
constexpr size_t kDefaultDynamicShared = 48 * 1024;
constexpr int kOptinShared = 232448;              // an H100's 227 KB a block
constexpr size_t kFiberStack = 256 * 1024;

[[noreturn]] void fatal(const std::string& what) {
  std::fprintf(stderr, "vguide CUDA emulator: %s\n", what.c_str());
  std::fflush(stderr);
  std::abort();
}

}  // namespace

std::recursive_mutex& lock() {
  static std::recursive_mutex m;
  return m;
}

// ---- memory -------------------------------------------------------------

namespace {
struct Allocation {
  size_t bytes;
  Space space;
};
std::map<uintptr_t, Allocation>& allocations() {
  static std::map<uintptr_t, Allocation> m;
  return m;
}
}  // namespace

void* allocate(size_t bytes, Space space) {
  std::lock_guard<std::recursive_mutex> hold(lock());
  const size_t rounded = std::max<size_t>(256, (bytes + 255) / 256 * 256);
  void* p = std::aligned_alloc(256, rounded);
  if (!p) return nullptr;
  std::memset(p, fresh_byte(), rounded);
  allocations()[reinterpret_cast<uintptr_t>(p)] = {bytes, space};
  return p;
}

bool release(void* p, Space space) {
  std::lock_guard<std::recursive_mutex> hold(lock());
  auto it = allocations().find(reinterpret_cast<uintptr_t>(p));
  if (it == allocations().end() || it->second.space != space) return false;
  allocations().erase(it);
  std::free(p);
  return true;
}

Space space_of(const void* p, size_t bytes) {
  std::lock_guard<std::recursive_mutex> hold(lock());
  const uintptr_t a = reinterpret_cast<uintptr_t>(p);
  auto it = allocations().upper_bound(a);
  if (it == allocations().begin()) return Space::pageable;
  --it;
  if (a + bytes > it->first + it->second.bytes) return Space::pageable;
  return it->second.space;
}

// ---- streams and events ---------------------------------------------------

}  // namespace vg_emu

struct CUstream_st {
  std::deque<std::function<void()>> work;
  uint64_t queued = 0, done = 0;
  bool blocking = true;    // synchronises with the legacy default stream
  bool destroyed = false;  // kept: events recorded on it may still be asked
};

struct CUevent_st {
  CUstream_st* stream = nullptr;  // where it was last recorded
  uint64_t mark = 0;              // the stream's work before it
};

namespace vg_emu {

namespace {
std::vector<CUstream_st*>& streams() {
  static std::vector<CUstream_st*> s;
  return s;
}
thread_local cudaError_t t_last_error = cudaSuccess;
}  // namespace

void set_error(cudaError_t err) {
  if (err != cudaSuccess) t_last_error = err;
}

cudaError_t take_error() {
  const cudaError_t err = t_last_error;
  t_last_error = cudaSuccess;
  return err;
}

cudaError_t peek_error() { return t_last_error; }

void run_until(CUstream_st* s, uint64_t mark) {
  std::lock_guard<std::recursive_mutex> hold(lock());
  while (s && s->done < mark && !s->work.empty()) {
    std::function<void()> next = std::move(s->work.front());
    s->work.pop_front();
    next();
    ++s->done;
  }
}

void run_all() {
  std::lock_guard<std::recursive_mutex> hold(lock());
  for (CUstream_st* s : streams()) run_until(s, s->queued);
}

CUstream_st* new_stream(bool blocking) {
  std::lock_guard<std::recursive_mutex> hold(lock());
  auto* s = new CUstream_st;
  s->blocking = blocking;
  streams().push_back(s);
  return s;
}

void destroy_stream(CUstream_st* s) {
  std::lock_guard<std::recursive_mutex> hold(lock());
  run_until(s, s->queued);  // its work still runs, as CUDA's
  s->destroyed = true;
}

bool known_stream(CUstream_st* s) {
  if (!s) return true;
  std::lock_guard<std::recursive_mutex> hold(lock());
  return std::find(streams().begin(), streams().end(), s) != streams().end() && !s->destroyed;
}

// VG_CUDA_EMULATOR_EAGER=1: every stream's work runs as it is queued (a
// device infinitely faster than the host): a test that passes so and fails
// without it reads a result before its wait.
bool eager() {
  static const bool on = [] {
    const char* given = std::getenv("VG_CUDA_EMULATOR_EAGER");
    return given && std::strcmp(given, "0") != 0;
  }();
  return on;
}

void enqueue(CUstream_st* s, std::function<void()> work) {
  std::lock_guard<std::recursive_mutex> hold(lock());
  if (!s) {
    // The legacy default stream: after the blocking streams' work, at once.
    for (CUstream_st* other : streams())
      if (other->blocking) run_until(other, other->queued);
    work();
    return;
  }
  s->work.push_back(std::move(work));
  ++s->queued;
  if (eager()) run_until(s, s->queued);
}

uint64_t queued(CUstream_st* s) { return s ? s->queued : 0; }
bool reached(CUstream_st* s, uint64_t mark) { return !s || s->done >= mark; }

// ---- fibers ---------------------------------------------------------------

namespace {

#if defined(__x86_64__)
extern "C" void vg_emu_switch(void** save_sp, void* load_sp);
asm(R"(
  .text
  .p2align 4
  .globl vg_emu_switch
  .hidden vg_emu_switch
  .type vg_emu_switch, @function
vg_emu_switch:
  pushq %rbp
  pushq %rbx
  pushq %r12
  pushq %r13
  pushq %r14
  pushq %r15
  subq $8, %rsp
  stmxcsr (%rsp)
  fnstcw 4(%rsp)
  movq %rsp, (%rdi)
  movq %rsi, %rsp
  ldmxcsr (%rsp)
  fldcw 4(%rsp)
  addq $8, %rsp
  popq %r15
  popq %r14
  popq %r13
  popq %r12
  popq %rbx
  popq %rbp
  ret
  .size vg_emu_switch, .-vg_emu_switch
)");
#endif

enum class Wait { none, block, warp, done };

struct Fiber {
  uint3 idx{0, 0, 0};
  int linear = 0;
  Wait wait = Wait::none;
  char* stack = nullptr;  // its top
#if defined(__x86_64__)
  void* sp = nullptr;
#else
  ucontext_t context;
#endif
};

struct Block {
  std::vector<Fiber> fibers;
  std::vector<uint64_t> slots;  // a warp's exchanged values, a lane each
  std::function<void()>* body = nullptr;
  int current = -1;
  bool synced = false;  // a collective was called
#if defined(__x86_64__)
  void* scheduler_sp = nullptr;
#else
  ucontext_t scheduler;
#endif
};

thread_local Block* t_block = nullptr;
thread_local bool t_plain = false;          // threads run one after another, no fibers
thread_local const void* t_kernel = nullptr;

// Stacks, kept between launches: each with a guard page below it.
struct Stacks {
  std::vector<char*> bases;
  char* top(size_t k) {
    while (bases.size() <= k) {
      const long page = sysconf(_SC_PAGESIZE);
      void* m = mmap(nullptr, kFiberStack + page, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS | MAP_NORESERVE,
                     -1, 0);
      if (m == MAP_FAILED) fatal("no memory for a block's threads' stacks");
      mprotect(m, page, PROT_NONE);
      bases.push_back(static_cast<char*>(m) + page);
    }
    return bases[k] + kFiberStack;
  }
};
Stacks& stacks() {
  static Stacks s;
  return s;
}

void fiber_main();

void to_scheduler(Block& b, Fiber& f) {
#if defined(__x86_64__)
  vg_emu_switch(&f.sp, b.scheduler_sp);
#else
  swapcontext(&f.context, &b.scheduler);
#endif
}

void fiber_main() {
  Block& b = *t_block;
  (*b.body)();
  Fiber& f = b.fibers[b.current];
  f.wait = Wait::done;
  to_scheduler(b, f);
  fatal("a finished thread was resumed");
}

#if !defined(__x86_64__)
void fiber_entry() { fiber_main(); }
#endif

void start_fiber(Fiber& f, char* top) {
#if defined(__x86_64__)
  // The frame vg_emu_switch pops: MXCSR and the x87 control word, six
  // registers, and fiber_main as the return address, the stack aligned as
  // a call's.
  uintptr_t sp = reinterpret_cast<uintptr_t>(top) & ~uintptr_t(15);
  sp -= 8;  // fiber_main's frame sees a call's alignment
  auto* frame = reinterpret_cast<uint64_t*>(sp) - 8;
  uint32_t mxcsr;
  uint16_t fpcw;
  asm volatile("stmxcsr %0" : "=m"(mxcsr));
  asm volatile("fnstcw %0" : "=m"(fpcw));
  std::memset(frame, 0, 8 * sizeof(uint64_t));
  std::memcpy(reinterpret_cast<char*>(frame), &mxcsr, 4);
  std::memcpy(reinterpret_cast<char*>(frame) + 4, &fpcw, 2);
  frame[7] = reinterpret_cast<uint64_t>(&fiber_main);
  f.sp = frame;
#else
  getcontext(&f.context);
  f.context.uc_stack.ss_sp = top - kFiberStack;
  f.context.uc_stack.ss_size = kFiberStack;
  f.context.uc_link = nullptr;
  makecontext(&f.context, fiber_entry, 0);
#endif
}

void resume(Block& b, int k) {
  b.current = k;
  Fiber& f = b.fibers[k];
  t_state.thread_idx = f.idx;
#if defined(__x86_64__)
  vg_emu_switch(&b.scheduler_sp, f.sp);
#else
  swapcontext(&b.scheduler, &f.context);
#endif
}


// One block's threads as fibers, until all have returned.
void run_fibers(std::function<void()>& body, const dim3& block_dim) {
  Block b;
  const int n = static_cast<int>(block_dim.x * block_dim.y * block_dim.z);
  b.fibers.resize(n);
  b.slots.assign(n, 0);
  b.body = &body;
  int k = 0;
  for (unsigned z = 0; z < block_dim.z; ++z)
    for (unsigned y = 0; y < block_dim.y; ++y)
      for (unsigned x = 0; x < block_dim.x; ++x, ++k) {
        b.fibers[k].idx = {x, y, z};
        b.fibers[k].linear = k;
        start_fiber(b.fibers[k], stacks().top(k));
      }
  Block* outer = t_block;
  t_block = &b;
  const int warps = (n + 31) / 32;
  for (;;) {
    bool ran = false, left = false;
    for (int i = 0; i < n; ++i) {
      if (b.fibers[i].wait == Wait::none) {
        resume(b, i);
        ran = true;
      }
      left = left || b.fibers[i].wait != Wait::done;
    }
    if (!left) break;
    if (ran) continue;
    // Nobody can run: release a warp whose live threads all wait at a
    // warp's collective, else the block if all wait at its barrier.
    bool released = false;
    for (int w = 0; w < warps; ++w) {
      bool all = true, any = false;
      for (int i = w * 32; i < std::min(n, w * 32 + 32); ++i) {
        if (b.fibers[i].wait == Wait::done) continue;
        any = true;
        all = all && b.fibers[i].wait == Wait::warp;
      }
      if (any && all) {
        for (int i = w * 32; i < std::min(n, w * 32 + 32); ++i)
          if (b.fibers[i].wait == Wait::warp) b.fibers[i].wait = Wait::none;
        released = true;
      }
    }
    if (released) continue;
    bool all_block = true;
    for (const Fiber& f : b.fibers) all_block = all_block && (f.wait == Wait::done || f.wait == Wait::block);
    if (!all_block) fatal("a block's threads wait at different barriers (a warp's and the block's): a kernel that deadlocks on a GPU");
    for (Fiber& f : b.fibers)
      if (f.wait == Wait::block) f.wait = Wait::none;
  }
  t_block = outer;
  if (b.synced) note_synchronising_kernel(t_kernel);
}

Fiber& current_fiber(const char* what) {
  if (t_plain)
    fatal(std::string(what) + " in a kernel that had never synchronised in its first launches (kernel at " +
          std::to_string(reinterpret_cast<uintptr_t>(t_kernel)) + "): mark it in the emulator");
  if (!t_block) fatal(std::string(what) + " outside a kernel");
  t_block->synced = true;
  return t_block->fibers[t_block->current];
}

void wait_at(Wait w, const char* what) {
  Fiber& f = current_fiber(what);
  f.wait = w;
  to_scheduler(*t_block, f);
  t_state.thread_idx = f.idx;
}

struct KernelInfo {
  int launches = 0;
  bool synchronises = false;
  size_t max_dynamic_shared = kDefaultDynamicShared;
};
std::unordered_map<const void*, KernelInfo>& kernels() {
  static std::unordered_map<const void*, KernelInfo> k;
  return k;
}

}  // namespace

void note_synchronising_kernel(const void* kernel) { kernels()[kernel].synchronises = true; }

void sync_block() { wait_at(Wait::block, "__syncthreads"); }
void sync_warp(unsigned) { wait_at(Wait::warp, "__syncwarp"); }

uint64_t warp_shuffle_xor(unsigned, uint64_t value, int lane_mask, int width) {
  Fiber& f = current_fiber("__shfl_xor_sync");
  Block& b = *t_block;
  b.slots[f.linear] = value;
  wait_at(Wait::warp, "__shfl_xor_sync");
  const int lane = f.linear % 32, base = f.linear - lane;
  const int segment = lane / width * width;
  const int partner = segment + (((lane - segment) ^ lane_mask) % width);
  const int from = base + partner;
  const uint64_t out = from < static_cast<int>(b.fibers.size()) ? b.slots[from] : value;
  wait_at(Wait::warp, "__shfl_xor_sync");
  return out;
}

unsigned warp_ballot(unsigned mask, bool predicate) {
  Fiber& f = current_fiber("__ballot_sync");
  Block& b = *t_block;
  b.slots[f.linear] = predicate ? 1 : 0;
  wait_at(Wait::warp, "__ballot_sync");
  const int base = f.linear - f.linear % 32;
  unsigned bits = 0;
  for (int lane = 0; lane < 32 && base + lane < static_cast<int>(b.fibers.size()); ++lane)
    if ((mask >> lane & 1u) && b.fibers[base + lane].wait != Wait::done && b.slots[base + lane] != 0) bits |= 1u << lane;
  wait_at(Wait::warp, "__ballot_sync");
  return bits;
}

// ---- launches ---------------------------------------------------------------

namespace {
long launches_run = 0;
}

long emulated_launches() { return launches_run; }

void enqueue_launch(const void* kernel, dim3 grid, dim3 block, size_t shared, cudaStream_t stream,
                    std::function<void()> body) {
  std::lock_guard<std::recursive_mutex> hold(lock());
  const unsigned long threads = static_cast<unsigned long>(block.x) * block.y * block.z;
  if (threads == 0 || threads > kMaxThreads || block.z > 64 || grid.x == 0 || grid.y == 0 || grid.z == 0 ||
      grid.y > 65535 || grid.z > 65535) {
    set_error(cudaErrorInvalidConfiguration);
    return;
  }
  if (shared > kernels()[kernel].max_dynamic_shared) {
    set_error(cudaErrorInvalidValue);  // more dynamic shared memory than the kernel may have
    return;
  }
  if (!known_stream(stream)) {
    set_error(cudaErrorInvalidResourceHandle);
    return;
  }
  enqueue(stream, [kernel, grid, block, shared, body = std::move(body)]() mutable {
    KernelInfo& info = kernels()[kernel];
    const bool plain = !info.synchronises && info.launches >= 2;
    ++info.launches;
    ++launches_run;
    std::vector<unsigned char> dynamic(shared, fresh_byte());
    const ThreadState outer = t_state;
    const void* outer_kernel = t_kernel;
    const bool outer_plain = t_plain;
    t_kernel = kernel;
    t_plain = plain;
    t_state.block_dim = block;
    t_state.grid_dim = grid;
    t_state.dynamic_shared = dynamic.empty() ? nullptr : dynamic.data();
    for (unsigned bz = 0; bz < grid.z; ++bz)
      for (unsigned by = 0; by < grid.y; ++by)
        for (unsigned bx = 0; bx < grid.x; ++bx) {
          t_state.block_idx = {bx, by, bz};
          if (plain) {
            for (unsigned z = 0; z < block.z; ++z)
              for (unsigned y = 0; y < block.y; ++y)
                for (unsigned x = 0; x < block.x; ++x) {
                  t_state.thread_idx = {x, y, z};
                  body();
                }
          } else {
            run_fibers(body, block);
          }
        }
    t_state = outer;
    t_kernel = outer_kernel;
    t_plain = outer_plain;
  });
}

cudaError_t set_max_dynamic_shared(const void* kernel, int bytes) {
  std::lock_guard<std::recursive_mutex> hold(lock());
  if (bytes < 0 || bytes > kOptinShared) return cudaErrorInvalidValue;
  kernels()[kernel].max_dynamic_shared = static_cast<size_t>(bytes);
  return cudaSuccess;
}

int max_dynamic_shared(const void* kernel) {
  std::lock_guard<std::recursive_mutex> hold(lock());
  return static_cast<int>(kernels()[kernel].max_dynamic_shared);
}

int optin_shared() { return kOptinShared; }

int devices() {
  const char* given = std::getenv("VG_CUDA_EMULATOR_DEVICES");
  return given ? std::atoi(given) : 1;
}

}  // namespace vg_emu
