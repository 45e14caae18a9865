#include "houghp_kernels.cuh"

#include "launch.cuh"

namespace vg::cuda_kernels {
namespace {

constexpr unsigned kFullWarp = 0xffffffffu;

// A warp's 32 lanes: each votes every 32nd angle; the butterfly leaves every
// lane the strongest (the smallest angle among equals, as the CPU's scan).
struct WarpLanes {
  int id;
  __host__ __device__ int lane() const { return id; }
  __host__ __device__ int lanes() const { return 32; }
  __host__ __device__ void sync() const {
#ifdef __CUDA_ARCH__
    __syncwarp();
#endif
  }
  __host__ __device__ void strongest(int& votes, int& n) const {
#ifdef __CUDA_ARCH__
    for (int o = 16; o > 0; o >>= 1) {
      const int v = __shfl_xor_sync(kFullWarp, votes, o), a = __shfl_xor_sync(kFullWarp, n, o);
      if (v > votes || (v == votes && a < n)) votes = v, n = a;
    }
#else
    (void)votes;  // the host pass: never run there
    (void)n;
#endif
  }
};

constexpr int kBlockThreads = 256;
constexpr int kOrderedInShared = 4096;  // edge pixels ordered in shared memory (16 KB); more: in global

// A block's threads for houghp_lines_batched: every thread votes; warp 0
// walks the lines (its lanes a warp's, syncing as a warp) and thread 0
// tells the block what it found. `red`: 2 ints a warp, `box`: 5 ints, both
// shared.
struct BlockLanes {
  int* red;
  int* box;
  __host__ __device__ int lane() const {
#ifdef __CUDA_ARCH__
    return static_cast<int>(threadIdx.x);
#else
    return 0;
#endif
  }
  __host__ __device__ int lanes() const {
#ifdef __CUDA_ARCH__
    return static_cast<int>(blockDim.x);
#else
    return 1;
#endif
  }
  __host__ __device__ void sync() const {
#ifdef __CUDA_ARCH__
    __syncthreads();
#endif
  }
  __host__ __device__ bool walks() const { return lane() < 32; }
  __host__ __device__ WarpLanes walker() const { return WarpLanes{lane() & 31}; }
  __host__ __device__ void publish(bool& good, int* end_x, int* end_y) const {
#ifdef __CUDA_ARCH__
    __syncthreads();  // the walk's mask and votes seen by all
    if (threadIdx.x == 0) {
      box[0] = good ? 1 : 0;
      box[1] = end_x[0], box[2] = end_x[1], box[3] = end_y[0], box[4] = end_y[1];
    }
    __syncthreads();
    good = box[0] != 0;
    end_x[0] = box[1], end_x[1] = box[2], end_y[0] = box[3], end_y[1] = box[4];
    __syncthreads();  // read before the next line's
#else
    (void)good;
    (void)end_x;
    (void)end_y;
#endif
  }
  // The block's strongest (the smallest n among equals), every thread's.
  __host__ __device__ void strongest(int& votes, int& n) const {
#ifdef __CUDA_ARCH__
    for (int o = 16; o > 0; o >>= 1) {
      const int v = __shfl_xor_sync(kFullWarp, votes, o), a = __shfl_xor_sync(kFullWarp, n, o);
      if (v > votes || (v == votes && a < n)) votes = v, n = a;
    }
    const int warp = threadIdx.x >> 5, warps = (blockDim.x + 31) >> 5;
    if ((threadIdx.x & 31) == 0) red[2 * warp] = votes, red[2 * warp + 1] = n;
    __syncthreads();
    for (int w = 0; w < warps; ++w) {
      const int v = red[2 * w], a = red[2 * w + 1];
      if (v > votes || (v == votes && a < n)) votes = v, n = a;
    }
    __syncthreads();
#else
    (void)votes;
    (void)n;
#endif
  }
  __host__ __device__ int least(int v) const {
#ifdef __CUDA_ARCH__
    for (int o = 16; o > 0; o >>= 1) v = min(v, __shfl_xor_sync(kFullWarp, v, o));
    const int warp = threadIdx.x >> 5, warps = (blockDim.x + 31) >> 5;
    if ((threadIdx.x & 31) == 0) red[2 * warp] = v;
    __syncthreads();
    for (int w = 0; w < warps; ++w) v = min(v, red[2 * w]);
    __syncthreads();
#endif
    return v;
  }
};

// The edge pixels of one image in scan order by the calling warp (its 32
// lanes, 32 pixels at a time): the mask set, the points listed; their count.
__device__ int list_edge_pixels(const uint8_t* e, long n, uint8_t* mask, int* points, int lane) {
  int total = 0;
  for (long base = 0; base < n; base += 32) {
    const long i = base + lane;
    const bool on = i < n && e[i] != 0;
    if (i < n) mask[i] = on ? 1 : 0;
    const unsigned ballot = __ballot_sync(kFullWarp, on);
    if (on) points[total + __popc(ballot & ((1u << lane) - 1u))] = static_cast<int>(i);
    total += __popc(ballot);
  }
  __syncwarp();
  return total;
}

template <bool kShared>
__global__ void houghp_batched_kernel(const uint8_t* edges, cuda_ops::HoughPGrid g, int capacity, HoughPBuffers b,
                                      HoughPBatchBuffers s) {
  VG_DYNAMIC_SHARED(int16_t, shared_votes);
  __shared__ int red[2 * (kBlockThreads / 32)];
  __shared__ int box[5];
  __shared__ int listed;
  __shared__ int ordering[kOrderedInShared];  // the points while they are ordered, where they fit
  const long n = static_cast<long>(g.width) * g.height, cells = cuda_ops::houghp_cells(g);
  auto* acc = [&] {
    if constexpr (kShared)
      return shared_votes;
    else
      return b.acc;
  }();
  for (long i = threadIdx.x; i < cells; i += blockDim.x) acc[i] = 0;
  if (threadIdx.x < 32) {
    const int total = list_edge_pixels(edges, n, b.mask, b.points, static_cast<int>(threadIdx.x));
    if (threadIdx.x == 0) listed = total;
  }
  __syncthreads();
  const int total = listed;
  // The RNG's order: one thread, a pixel after another, each a random
  // read and a write of the points: in shared memory where they fit.
  int* points = b.points;
  if (total <= kOrderedInShared) {
    for (int i = threadIdx.x; i < total; i += blockDim.x) ordering[i] = b.points[i];
    points = ordering;
  }
  __syncthreads();
  if (threadIdx.x == 0) cuda_ops::houghp_order(points, total, s.order);
  __syncthreads();
  const int found = cuda_ops::houghp_lines_batched(g, b.table, b.mask, s.order, total, acc, s.cells, s.votes, b.out,
                                                   capacity, BlockLanes{red, box});
  if (threadIdx.x == 0) b.counts[0] = found;
}

// kShared: the votes in shared memory, signed 16 bits a cell (where they
// hold every count and the accumulator fits the block's shared memory);
// else in global memory, an int a cell.
template <bool kShared>
__global__ void houghp_kernel(const uint8_t* edges, cuda_ops::HoughPGrid g, int capacity, HoughPBuffers b) {
  VG_DYNAMIC_SHARED(int16_t, shared_votes);
  const int k = blockIdx.x, lane = threadIdx.x;
  const long n = static_cast<long>(g.width) * g.height, cells = cuda_ops::houghp_cells(g);
  const uint8_t* e = edges + k * n;
  uint8_t* mask = b.mask + k * n;
  int* points = b.points + k * n;
  auto* acc = [&] {
    if constexpr (kShared)
      return shared_votes;
    else
      return b.acc + k * cells;
  }();
  for (long i = lane; i < cells; i += 32) acc[i] = 0;
  // The edge pixels in scan order, 32 at a time.
  const int total = list_edge_pixels(e, n, mask, points, lane);
  const int found = cuda_ops::houghp_lines(g, b.table, mask, points, total, acc, b.out + static_cast<long>(k) * capacity,
                                           capacity, WarpLanes{lane});
  if (lane == 0) b.counts[k] = found;
}

}  // namespace

void launch_houghp(const uint8_t* edges, int images, const cuda_ops::HoughPGrid& g, int capacity,
                   const HoughPBuffers& b, cudaStream_t stream) {
  if (images <= 0) return;
  // The votes are each pixel's read-modify-writes, one lane after another:
  // in shared memory where they fit (a ring patch's 90 x 203 cells are 36
  // KB, within the 48 KB a block gets without asking; the frame search's
  // 180 x 481 at 213 x 160 are 173 KB, within what sm_90 gives when asked).
  // The kernel's limit is one value for every instance in a context: it is
  // always set to the device's whole opt-in, so that no instance's launch
  // finds another's smaller setting. A failed query or setting leaves the
  // votes in global memory, its error cleared (or the frame's wait would
  // report it).
  const size_t shared_bytes = static_cast<size_t>(cuda_ops::houghp_cells(g)) * sizeof(int16_t);
  int device = 0, optin = 0;
  bool fits = cuda_ops::houghp_fits_int16(g) && cudaGetDevice(&device) == cudaSuccess &&
              cudaDeviceGetAttribute(&optin, cudaDevAttrMaxSharedMemoryPerBlockOptin, device) == cudaSuccess &&
              shared_bytes <= static_cast<size_t>(optin);
  if (fits && cudaFuncSetAttribute(houghp_kernel<true>, cudaFuncAttributeMaxDynamicSharedMemorySize, optin) !=
                  cudaSuccess)
    fits = false;
  if (!fits) (void)cudaGetLastError();
  if (fits)
    VG_LAUNCH(houghp_kernel<true>, images, 32, shared_bytes, stream)(edges, g, capacity, b);
  else
    VG_LAUNCH(houghp_kernel<false>, images, 32, 0, stream)(edges, g, capacity, b);
}

void launch_houghp_batched(const uint8_t* edges, const cuda_ops::HoughPGrid& g, int capacity, const HoughPBuffers& b,
                           const HoughPBatchBuffers& s, cudaStream_t stream) {
  // As launch_houghp: the votes in shared memory where they fit (beside
  // the kernel's own few hundred bytes), the limit set to the whole opt-in.
  const size_t shared_bytes = static_cast<size_t>(cuda_ops::houghp_cells(g)) * sizeof(int16_t);
  cudaFuncAttributes attributes{};  // its static shared memory
  int device = 0, optin = 0;
  bool fits = cuda_ops::houghp_fits_int16(g) && cudaGetDevice(&device) == cudaSuccess &&
              cudaDeviceGetAttribute(&optin, cudaDevAttrMaxSharedMemoryPerBlockOptin, device) == cudaSuccess &&
              cudaFuncGetAttributes(&attributes, houghp_batched_kernel<true>) == cudaSuccess &&
              shared_bytes + attributes.sharedSizeBytes <= static_cast<size_t>(optin);
  if (fits && cudaFuncSetAttribute(houghp_batched_kernel<true>, cudaFuncAttributeMaxDynamicSharedMemorySize,
                                   optin - static_cast<int>(attributes.sharedSizeBytes)) != cudaSuccess)
    fits = false;
  if (!fits) (void)cudaGetLastError();
  if (fits)
    VG_LAUNCH(houghp_batched_kernel<true>, 1, kBlockThreads, shared_bytes, stream)(edges, g, capacity, b, s);
  else
    VG_LAUNCH(houghp_batched_kernel<false>, 1, kBlockThreads, 0, stream)(edges, g, capacity, b, s);
}

}  // namespace vg::cuda_kernels
