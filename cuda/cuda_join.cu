#include "cuda_join.h"

#include "device_buffer.cuh"
#include "kernels/line_kernels.cuh"

#include <cstring>
#include <mutex>
#include <utility>
#include <vector>

namespace vg::cuda {
namespace {

namespace ops = cuda_ops;


size_t padded4(size_t n) { return (n + 3) / 4 * 4; }

// The copy back, one block: header, seg_next[n], lines[n], crossings. The
// first copy takes the header, seg_next and the first `first.lines` lines
// (to `head`), and the first `first.crossings` intersections (to `first`).
struct OutputLayout {
  size_t seg_next, lines, head, crossings, first, all;
  OutputLayout(size_t n, const JoinFirstCopy& first_copy) {
    seg_next = sizeof(ops::JoinHeader);
    lines = seg_next + sizeof(int) * padded4(n);
    head = lines + sizeof(ops::JoinLine) * static_cast<size_t>(first_copy.lines);
    crossings = lines + sizeof(ops::JoinLine) * n;
    first = crossings + sizeof(ops::JoinCrossing) * static_cast<size_t>(first_copy.crossings);
    all = crossings + sizeof(ops::JoinCrossing) * ops::kMaxJoinCrossings;
  }
};

// `first` with its lines within the room (-1 or more: all of them).
JoinFirstCopy within(JoinFirstCopy first, size_t n) {
  if (first.lines < 0 || static_cast<size_t>(first.lines) > n) first.lines = static_cast<int>(n);
  return first;
}

}  // namespace

// A frame's own memory: the kernels' output (the answer, on the device), its
// copy back, the input's staging (written by the host while an earlier
// frame may still be in flight) and an event after the frame's work.
struct JoinSlot {
  DeviceBuffer output;
  HostBuffer back, staging;
  cudaEvent_t done = nullptr;
  bool used = false;  // `done` recorded: a frame's work is (or was) in flight on it
  JoinSlot() = default;
  JoinSlot(const JoinSlot&) = delete;
  JoinSlot& operator=(const JoinSlot&) = delete;
  ~JoinSlot() {
    if (done) cudaEventDestroy(done);
  }
};

// The slots not in flight, for the next frames (grown to the frames a
// pipeline holds at once, then reused).
struct JoinSlots {
  std::mutex lock;
  std::vector<std::unique_ptr<JoinSlot>> free;
};

struct CudaLineJoiner::DeviceState {
  StreamHandle stream;  // its own, or its element's (use_stream)
  DeviceBuffer frame, input, work;
  DeviceState() = default;
  DeviceState(const DeviceState&) = delete;
  DeviceState& operator=(const DeviceState&) = delete;
  // Its frames' work may still run (nothing read them yet): done before
  // its buffers go (cudaFree does not promise to wait for a non-blocking
  // stream). The element's stream outlives this.
  ~DeviceState() {
    if (stream.handle) cudaStreamSynchronize(stream.handle);
  }
};

CudaLineJoiner::CudaLineJoiner() = default;
CudaLineJoiner::~CudaLineJoiner() = default;

CudaJoinedFrame::CudaJoinedFrame(std::shared_ptr<JoinSlots> pool, std::unique_ptr<JoinSlot> slot, int segments,
                                 int frame_slot, JoinFirstCopy first)
    : pool_(std::move(pool)),
      slot_(std::move(slot)),
      segments_(segments),
      frame_slot_(frame_slot),
      first_(within(first, static_cast<size_t>(segments))) {}

CudaJoinedFrame::~CudaJoinedFrame() {
  if (!slot_) return;
  // Never collected: its work may still read the frame's gray and write its
  // slot, which go back to their pools (or are freed) now.
  if (slot_->used && !collected_ && cudaEventQuery(slot_->done) == cudaErrorNotReady) {
    (void)cudaGetLastError();  // the query's "not ready"
    count_host_wait();
    cudaEventSynchronize(slot_->done);
  }
  if (!pool_) return;
  const std::lock_guard<std::mutex> hold(pool_->lock);
  if (pool_->free.size() < kKeptSlots) pool_->free.push_back(std::move(slot_));
}

JoinedOnDevice CudaJoinedFrame::on_device() const {
  const OutputLayout layout(static_cast<size_t>(segments_), first_);
  const char* output = slot_->output.as<char>();
  JoinedOnDevice d;
  d.header = reinterpret_cast<const ops::JoinHeader*>(output);
  d.lines = reinterpret_cast<const ops::JoinLine*>(output + layout.lines);
  d.crossings = reinterpret_cast<const ops::JoinCrossing*>(output + layout.crossings);
  d.max_lines = segments_;
  d.frame_slot = frame_slot_;
  d.ready = slot_->done;
  return d;
}

bool CudaJoinedFrame::collect(JoinBack& back, std::string& error) {
  if (collected_) {
    back = back_;
    return true;
  }
  back = JoinBack{};
  if (segments_ == 0) {
    collected_ = true;
    return true;
  }
  const OutputLayout layout(static_cast<size_t>(segments_), first_);
  // No wait when a later wait landed it (an event query). A launch that
  // failed was said by launch(); a fault while the work ran shows in the
  // event's answer (this thread's last error may be another class's: the
  // lines are collected where they are read).
  cudaError_t err = cudaEventQuery(slot_->done);
  if (err == cudaErrorNotReady) {
    (void)cudaGetLastError();
    count_host_wait();
    err = cudaEventSynchronize(slot_->done);
  }
  if (err != cudaSuccess) {
    error = cuda_error("line joiner kernels", err);
    return false;
  }
  ops::JoinHeader header;
  std::memcpy(&header, slot_->back.ptr, sizeof(header));
  if (header.lines > first_.lines && header.lines <= segments_) {
    // More lines than the first copy took: the rest (a wait).
    count_host_wait();
    if (cudaError_t e = cudaMemcpy(slot_->back.as<char>() + layout.head, slot_->output.as<char>() + layout.head,
                                   sizeof(ops::JoinLine) * static_cast<size_t>(header.lines - first_.lines),
                                   cudaMemcpyDeviceToHost);
        e != cudaSuccess) {
      (void)cudaGetLastError();
      error = cuda_error("line joiner copy", e);
      return false;
    }
  }
  if (header.crossings > first_.crossings && header.crossings <= ops::kMaxJoinCrossings) {
    const size_t more = sizeof(ops::JoinCrossing) * static_cast<size_t>(header.crossings - first_.crossings);
    count_host_wait();
    // The page-locked block holds the first copy: grown for the rest, the
    // first kept (the slot keeps the larger block for later frames).
    if (slot_->back.bytes < layout.all) {
      HostBuffer larger;
      if (cudaError_t e = larger.reserve(std::max(layout.all, slot_->back.bytes + slot_->back.bytes / 2));
          e != cudaSuccess) {
        error = cuda_error("cudaMallocHost", e);
        return false;
      }
      std::memcpy(larger.ptr, slot_->back.ptr, layout.first);
      std::swap(larger.ptr, slot_->back.ptr);
      std::swap(larger.bytes, slot_->back.bytes);
    }
    if (cudaError_t e = cudaMemcpy(slot_->back.as<char>() + layout.first, slot_->output.as<char>() + layout.first,
                                   more, cudaMemcpyDeviceToHost);
        e != cudaSuccess) {
      (void)cudaGetLastError();
      error = cuda_error("line joiner copy", e);
      return false;
    }
  }
  const char* copied = slot_->back.as<char>();
  back_.header = header;
  back_.seg_next = reinterpret_cast<const int*>(copied + layout.seg_next);
  back_.lines = reinterpret_cast<const ops::JoinLine*>(copied + layout.lines);
  back_.crossings = reinterpret_cast<const ops::JoinCrossing*>(copied + layout.crossings);
  collected_ = true;
  back = back_;
  return true;
}

bool CudaLineJoiner::run(const JoinPack& pack, const uint8_t* gray, int stride, const uint8_t* device_gray,
                         JoinBack& back, std::string& error) {
  back = JoinBack{};
  ran_.reset();  // the last run's memory back to the pool first
  ran_ = launch(pack, gray, stride, device_gray, error);
  return ran_ && ran_->collect(back, error);
}

std::shared_ptr<CudaJoinedFrame> CudaLineJoiner::launch(const JoinPack& pack, const uint8_t* gray, int stride,
                                                        const uint8_t* device_gray, std::string& error) {
  if (pack.settings.segments != static_cast<int>(pack.segments.size()) ||
      pack.settings.regions != static_cast<int>(pack.regions.size())) {
    error = "the join's counts are not its segments' and regions'";
    return nullptr;
  }
  return launch_work(&pack, nullptr, pack.settings, pack.frame_slot, JoinFirstCopy{}, gray, stride, device_gray,
                     error);
}

std::shared_ptr<CudaJoinedFrame> CudaLineJoiner::launch_on_device(const JoinInputOnDevice& input,
                                                                  const cuda_ops::JoinSettings& settings,
                                                                  int frame_slot, JoinFirstCopy first,
                                                                  const uint8_t* device_gray, std::string& error) {
  if (!input.segments || !input.regions || !input.count || settings.segments < 0 || settings.regions <= 0 ||
      settings.segments > ops::kMaxJoinSegments || (settings.refine && !device_gray) || first.crossings < 1 ||
      first.crossings > ops::kMaxJoinCrossings) {
    error = "no segments on the device to join";
    return nullptr;
  }
  return launch_work(nullptr, &input, settings, frame_slot, first, nullptr, 0, device_gray, error);
}

std::shared_ptr<CudaJoinedFrame> CudaLineJoiner::launch_work(const JoinPack* pack, const JoinInputOnDevice* on_device,
                                                             const cuda_ops::JoinSettings& settings, int frame_slot,
                                                             JoinFirstCopy first_copy, const uint8_t* gray, int stride,
                                                             const uint8_t* device_gray, std::string& error) {
  // On the device's input, n is the room: the kernels read the count there.
  const size_t n = static_cast<size_t>(settings.segments), regions = static_cast<size_t>(settings.regions);
  const bool refine = settings.refine != 0;
  const int width = settings.width, height = settings.height;
  if (refine && !device_gray && (!gray || width <= 0 || height <= 0)) {
    error = "no frame to refine the lines on";
    return nullptr;
  }
  if (!start_state(state_, shared_stream_, "vglinejoiner", error)) return nullptr;
  if (!pool_) pool_ = std::make_shared<JoinSlots>();
  std::unique_ptr<JoinSlot> slot;
  {
    const std::lock_guard<std::mutex> hold(pool_->lock);
    if (!pool_->free.empty()) {
      slot = std::move(pool_->free.back());
      pool_->free.pop_back();
    }
  }
  if (!slot) slot = std::make_unique<JoinSlot>();
  if (slot->used) {
    // Its last frame's copies may still be in flight if nobody waited for
    // them (its buffer dropped unread): the host writes its staging next.
    cudaError_t err = cudaEventQuery(slot->done);
    if (err == cudaErrorNotReady) {
      (void)cudaGetLastError();
      count_host_wait();
      err = cudaEventSynchronize(slot->done);
    }
    if (err != cudaSuccess) {
      (void)cudaGetLastError();
      error = cuda_error("line joiner (an earlier frame)", err);
      return nullptr;
    }
  }
  if (!slot->done) {
    count_device_allocation();
    if (cudaError_t err = cudaEventCreateWithFlags(&slot->done, cudaEventDisableTiming); err != cudaSuccess) {
      (void)cudaGetLastError();
      error = cuda_error("cudaEventCreate", err);
      return nullptr;
    }
  }
  DeviceState& s = *state_;
  JoinSlot& slot_ref = *slot;
  auto made = [&] {
    return std::make_shared<CudaJoinedFrame>(pool_, std::move(slot), int(n), frame_slot, first_copy);
  };
  // Nothing to join: an empty answer (collect gives it without the device).
  if (n == 0) return made();
  // The host's input goes up from the slot's staging; the device's is read where it lies.
  const size_t segments_bytes = on_device ? 0 : sizeof(ops::JoinSegment) * n;
  const size_t regions_bytes = on_device ? 0 : sizeof(ops::JoinRegion) * regions;
  // Work: length, rank, order, index, sample_count (ints and floats), region_head,
  // lines, edge, ts and peaks.
  const size_t samples = n * ops::kMaxLineSamples;
  const size_t work_ints = 5 * padded4(n) + padded4(regions);
  const size_t work_bytes = sizeof(int) * work_ints + sizeof(ops::JoinLine) * n + sizeof(ops::EdgeLine) * n +
                            sizeof(float) * samples + sizeof(ops::EdgePeak) * samples;
  const JoinFirstCopy first = within(first_copy, n);
  const OutputLayout layout(n, first);
  const size_t frame_bytes = refine && !device_gray ? static_cast<size_t>(width) * height : 0;
  // The joiner's own buffers serve every frame in turn on its stream; an
  // earlier frame's work may still use them: done before they grow.
  if (s.frame.bytes < frame_bytes || s.input.bytes < segments_bytes + regions_bytes || s.work.bytes < work_bytes)
    cudaStreamSynchronize(s.stream);
  if (!reserve_all({std::pair{&s.frame, frame_bytes}, std::pair{&s.input, segments_bytes + regions_bytes},
                    std::pair{&s.work, work_bytes}, std::pair{&slot_ref.output, layout.all}}, error))
    return nullptr;
  if (cudaError_t err = slot_ref.staging.reserve(segments_bytes + regions_bytes); err != cudaSuccess) {
    error = cuda_error("cudaMallocHost", err);
    return nullptr;
  }
  if (cudaError_t err = slot_ref.back.reserve(layout.first); err != cudaSuccess) {
    error = cuda_error("cudaMallocHost", err);
    return nullptr;
  }
  if (pack) {
    std::memcpy(slot_ref.staging.ptr, pack->segments.data(), segments_bytes);
    std::memcpy(slot_ref.staging.as<char>() + segments_bytes, pack->regions.data(), regions_bytes);
    cudaMemcpyAsync(s.input.ptr, slot_ref.staging.ptr, segments_bytes + regions_bytes, cudaMemcpyHostToDevice,
                    s.stream);
  }
  const uint8_t* gray_on_device =
      refine ? device_frame(device_gray, gray, stride, width, height, s.frame, s.stream) : nullptr;

  char* work = s.work.as<char>();
  auto take = [&work](size_t bytes) {
    char* p = work;
    work += bytes;
    return p;
  };
  char* output = slot_ref.output.as<char>();
  ops::JoinWork w{};
  w.segments = on_device ? on_device->segments : s.input.as<ops::JoinSegment>();
  w.regions = on_device ? on_device->regions
                        : reinterpret_cast<const ops::JoinRegion*>(s.input.as<char>() + segments_bytes);
  w.segment_count = on_device ? on_device->count : nullptr;
  w.s = settings;
  w.length = reinterpret_cast<float*>(take(sizeof(float) * padded4(n)));
  w.rank = reinterpret_cast<int*>(take(sizeof(int) * padded4(n)));
  w.order = reinterpret_cast<int*>(take(sizeof(int) * padded4(n)));
  w.index = reinterpret_cast<int*>(take(sizeof(int) * padded4(n)));
  w.sample_count = reinterpret_cast<int*>(take(sizeof(int) * padded4(n)));
  w.region_head = reinterpret_cast<int*>(take(sizeof(int) * padded4(regions)));
  w.lines = reinterpret_cast<ops::JoinLine*>(take(sizeof(ops::JoinLine) * n));
  w.edge = reinterpret_cast<ops::EdgeLine*>(take(sizeof(ops::EdgeLine) * n));
  w.ts = reinterpret_cast<float*>(take(sizeof(float) * samples));
  w.peaks = reinterpret_cast<ops::EdgePeak*>(take(sizeof(ops::EdgePeak) * samples));
  w.header = reinterpret_cast<ops::JoinHeader*>(output);
  w.seg_next = reinterpret_cast<int*>(output + layout.seg_next);
  w.out_lines = reinterpret_cast<ops::JoinLine*>(output + layout.lines);
  w.crossings = reinterpret_cast<ops::JoinCrossing*>(output + layout.crossings);
  w.gray = gray_on_device;
  w.stride = width;

  cudaMemsetAsync(w.header, 0, sizeof(ops::JoinHeader), s.stream);
  cuda_kernels::launch_join(w, s.stream);
  if (layout.head == layout.crossings) {  // every line: one copy
    cudaMemcpyAsync(slot_ref.back.ptr, slot_ref.output.ptr, layout.first, cudaMemcpyDeviceToHost, s.stream);
  } else {
    cudaMemcpyAsync(slot_ref.back.ptr, slot_ref.output.ptr, layout.head, cudaMemcpyDeviceToHost, s.stream);
    cudaMemcpyAsync(slot_ref.back.as<char>() + layout.crossings, slot_ref.output.as<char>() + layout.crossings,
                    layout.first - layout.crossings, cudaMemcpyDeviceToHost, s.stream);
  }
  cudaError_t err = cudaEventRecord(slot_ref.done, s.stream);
  if (err == cudaSuccess) err = cudaGetLastError();  // a launch that failed
  if (err != cudaSuccess) {
    (void)cudaGetLastError();
    error = cuda_error("line joiner kernels", err);
    cudaStreamSynchronize(s.stream);  // nothing left running on the frame's memory
    return nullptr;
  }
  slot_ref.used = true;
  return made();
}

void* CudaLineJoiner::stream(std::string& error) { return stage_stream(state_, shared_stream_, "vglinejoiner", error); }

void CudaLineJoiner::use_stream(void* stream) { share_stage_stream(state_, shared_stream_, stream); }

}  // namespace vg::cuda
