#include "cuda_decision.h"

#include "device_buffer.cuh"
#include "kernels/decision_kernels.cuh"

#include <algorithm>

namespace vg::cuda {

namespace ops = cuda_ops;

struct CudaTrackedDecision::DeviceState {
  StreamHandle stream;  // its own, or its element's (use_stream)
  DeviceBuffer work;    // the segments, the regions, the answer's head
  HostBuffer back;      // the head and the two answers, page-locked
  cudaEvent_t done = nullptr;
  DeviceState() = default;
  DeviceState(const DeviceState&) = delete;
  DeviceState& operator=(const DeviceState&) = delete;
  ~DeviceState() {
    if (stream.handle) cudaStreamSynchronize(stream.handle);  // nothing left writing `back`
    if (done) cudaEventDestroy(done);
  }
};

namespace {

// The device block: segments [room], the join's regions [2], the rules' [2], the head.
struct Layout {
  size_t join_regions, match_regions, out, all;
  explicit Layout(size_t room) {
    join_regions = sizeof(ops::JoinSegment) * room;
    match_regions = join_regions + sizeof(ops::JoinRegion) * 2;
    out = match_regions + sizeof(ops::MatchRegion) * 2;
    all = out + sizeof(ops::TrackedDecisionOut);
  }
};
// In `back`: the head first, then the answers, then the segments.
constexpr size_t kAnswersAt = 64;
// A tracked ring's outlines give a few lines (a cross's bars 8 to 12, the
// triangles' sides 9 to 20): the first copy back takes this many lines and
// intersections (more, rare, another copy and a wait); with the Hough's
// lines, more of each.
constexpr JoinFirstCopy kFirstTry{32, 64}, kSecondTry{48, 128};
// The second try's Hough lines taken at most (more: the CPU's decision).
constexpr int kSecondTryLines = 64;
constexpr size_t kSegmentsAt = kAnswersAt + (2 * sizeof(ops::MatchAnswer) + 63) / 64 * 64;

}  // namespace

CudaTrackedDecision::CudaTrackedDecision() = default;
CudaTrackedDecision::~CudaTrackedDecision() { drop(); }

bool CudaTrackedDecision::launch(const TrackedPatchOnDevice& at, const ops::JoinSettings& join,
                                 const ops::MatchSettings& match, float max_roughness, bool hough,
                                 std::string& error) {
  drop();
  if (!at.fit || !at.plan || !at.outlines || !at.outline_count || !at.gray || at.outline_capacity <= 0 ||
      at.width <= 0 || at.height <= 0 || join.regions != 2 || match.regions != 2 ||
      (hough && (!at.lines || !at.line_count || at.line_capacity <= 0))) {
    error = "the tracked patch's answers are not on the device";
    return false;
  }
  if (!stream(error)) return false;
  DeviceState& s = *state_;
  if (static_cast<cudaStream_t>(at.stream) != s.stream.handle) {
    error = "the tracked patch is on another stream";
    return false;
  }
  const int line_room = hough ? std::min(at.line_capacity, kSecondTryLines) : 0;
  const size_t room = static_cast<size_t>(at.outline_capacity) + static_cast<size_t>(line_room);
  const Layout layout(room);
  if (s.work.bytes < layout.all) cudaStreamSynchronize(s.stream);  // an earlier frame's may still read it
  if (!reserve_all({std::pair{&s.work, layout.all}}, error)) return false;
  if (cudaError_t err = s.back.reserve(kSegmentsAt + sizeof(ops::JoinSegment) * room); err != cudaSuccess) {
    error = cuda_error("cudaMallocHost", err);
    return false;
  }
  if (!s.done) {
    count_device_allocation();
    if (cudaError_t err = cudaEventCreateWithFlags(&s.done, cudaEventDisableTiming); err != cudaSuccess) {
      (void)cudaGetLastError();
      error = cuda_error("cudaEventCreate", err);
      return false;
    }
  }
  char* work = s.work.as<char>();
  ops::TrackedDecisionWork w{};
  w.fit = at.fit;
  w.plan = at.plan;
  // The CPU's order: the Hough's lines, then the outlines' sides.
  w.refined[0] = hough ? at.lines : nullptr;
  w.count[0] = hough ? at.line_count : nullptr;
  w.capacity[0] = line_room;
  w.refined[1] = at.outlines;
  w.count[1] = at.outline_count;
  w.capacity[1] = at.outline_capacity;
  w.gray = at.gray;
  w.width = at.width;
  w.height = at.height;
  w.max_roughness = max_roughness;
  w.segments = reinterpret_cast<ops::JoinSegment*>(work);
  w.join_regions = reinterpret_cast<ops::JoinRegion*>(work + layout.join_regions);
  w.match_regions = reinterpret_cast<ops::MatchRegion*>(work + layout.match_regions);
  w.out = reinterpret_cast<ops::TrackedDecisionOut*>(work + layout.out);
  cuda_kernels::launch_tracked_decision(w, s.stream);
  // The joiner on those segments, the rules on its lines, where they lie.
  JoinInputOnDevice input;
  input.segments = w.segments;
  input.regions = w.join_regions;
  input.count = &w.out->segments;
  ops::JoinSettings settings = join;
  settings.segments = static_cast<int>(room);
  joined_ = joiner_.launch_on_device(input, settings, 1, hough ? kSecondTry : kFirstTry, at.gray, error);
  if (!joined_) {
    cudaStreamSynchronize(s.stream);
    return false;
  }
  ops::MatchAnswer* answers = reinterpret_cast<ops::MatchAnswer*>(s.back.as<char>() + kAnswersAt);
  if (!rules_.queue_joined(match, joined_->on_device(), w.match_regions, at.gray, answers, error)) {
    joined_.reset();
    return false;
  }
  cudaMemcpyAsync(s.back.ptr, w.out, sizeof(ops::TrackedDecisionOut), cudaMemcpyDeviceToHost, s.stream);
  cudaMemcpyAsync(s.back.as<char>() + kSegmentsAt, w.segments, sizeof(ops::JoinSegment) * room, cudaMemcpyDeviceToHost,
                  s.stream);
  cudaError_t err = cudaEventRecord(s.done, s.stream);
  if (err == cudaSuccess) err = cudaGetLastError();
  if (err != cudaSuccess) {
    (void)cudaGetLastError();
    error = cuda_error("tracked decision kernels", err);
    cudaStreamSynchronize(s.stream);
    joined_.reset();
    return false;
  }
  pending_ = true;
  return true;
}

bool CudaTrackedDecision::collect(TrackedDecisionBack& back, std::string& error) {
  back = TrackedDecisionBack{};
  if (!pending_ || !state_) {
    error = "no tracked decision launched";
    return false;
  }
  pending_ = false;
  DeviceState& s = *state_;
  cudaError_t err = cudaEventQuery(s.done);
  if (err == cudaErrorNotReady) {
    (void)cudaGetLastError();  // "not ready" is no error
    count_host_wait();
    err = cudaEventSynchronize(s.done);
  }
  if (err != cudaSuccess) {
    (void)cudaGetLastError();
    error = cuda_error("tracked decision kernels", err);
    return false;
  }
  std::memcpy(&back.out, s.back.ptr, sizeof(back.out));
  back.answers = reinterpret_cast<const ops::MatchAnswer*>(s.back.as<char>() + kAnswersAt);
  back.segments = reinterpret_cast<const ops::JoinSegment*>(s.back.as<char>() + kSegmentsAt);
  return joined_->collect(back.joined, error);  // landed with the event: no wait
}

void CudaTrackedDecision::drop() {
  if (pending_ && state_ && state_->done && cudaEventQuery(state_->done) == cudaErrorNotReady) {
    (void)cudaGetLastError();
    count_host_wait();
    cudaEventSynchronize(state_->done);
  }
  pending_ = false;
}

void* CudaTrackedDecision::stream(std::string& error) {
  void* handle = stage_stream(state_, shared_stream_, "vgsegmentfinder", error);
  // The joiner's and the rules' work on the same stream, in turn.
  if (handle) {
    joiner_.use_stream(handle);
    rules_.use_stream(handle);
  }
  return handle;
}

void CudaTrackedDecision::use_stream(void* stream) {
  share_stage_stream(state_, shared_stream_, stream);
  joiner_.use_stream(stream);
  rules_.use_stream(stream);
}

}  // namespace vg::cuda
