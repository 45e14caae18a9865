#include "cuda_rings.h"

#include <algorithm>

#include "device_buffer.cuh"
#include "kernels/arc_kernels.cuh"
#include "kernels/label_kernels.cuh"
#include "kernels/refit_kernels.cuh"
#include "kernels/ring_kernels.cuh"

#include <cstring>
#include <mutex>

namespace vg::cuda {

namespace {
constexpr int kCapacity = 4096;
constexpr int kFirstCopy = 256;  // candidates copied back with the count; more need a second copy
constexpr int kArcComponents = 512;  // components on the frame's edge with arcs
constexpr int kArcGroups = kArcComponents * cuda_ops::kArcsPerComponent;
constexpr int kFirstArcs = 32;  // fitted arcs copied back with the counts
}

struct CudaRings::DeviceState {
  StreamHandle stream;  // its own, or its element's (use_stream)
  DeviceBuffer mask, ink, paper, own, touches, filled, candidate_of, candidates, deviation, count;
  DeviceBuffer arc_slot, arc_roots, arc_keys, arc_groups, arc_fitted, arc_counts;
  DeviceBuffer refit_rays, refit_hits;  // a tracked frame's refit
  HostBuffer back;  // the copies back, page-locked
  HostBuffer refit_up;  // the rays, page-locked
  // The host's side of the copy back, kept: no allocation a frame.
  std::vector<cuda_ops::RingCandidate> all;
  std::vector<int> deviation_host;
};

CudaRings::CudaRings() = default;
CudaRings::~CudaRings() = default;

// A refit frame's memory: its rays' staging, the rays, hits and fit on the
// device, the fit's copy back, and the event after it.
struct RefitSlot {
  DeviceBuffer rays, hits, fit;
  HostBuffer up, back;
  cudaEvent_t done = nullptr;
  bool used = false;  // `done` recorded: a frame's work is (or was) in flight on it
  RefitSlot() = default;
  RefitSlot(const RefitSlot&) = delete;
  RefitSlot& operator=(const RefitSlot&) = delete;
  ~RefitSlot() {
    if (done) cudaEventDestroy(done);
  }
};

// The slots not in flight (grown to the frames a pipeline holds at once).
struct RefitSlots {
  std::mutex lock;
  std::vector<std::unique_ptr<RefitSlot>> free;
};

namespace {
// The slot's last work done (its frame went unread, or a later frame reuses
// it); a wait only when it has not landed.
cudaError_t settle(RefitSlot& slot) {
  if (!slot.used) return cudaSuccess;
  cudaError_t err = cudaEventQuery(slot.done);
  if (err == cudaErrorNotReady) {
    (void)cudaGetLastError();  // the query's "not ready"
    count_host_wait();
    err = cudaEventSynchronize(slot.done);
  }
  return err;
}
}  // namespace

CudaRefitFrame::CudaRefitFrame(std::shared_ptr<RefitSlots> pool, std::unique_ptr<RefitSlot> slot)
    : pool_(std::move(pool)), slot_(std::move(slot)) {}

CudaRefitFrame::~CudaRefitFrame() {
  if (!slot_) return;
  // Never collected: its work may still read the frame's mask, which goes
  // back to its pool now.
  if (!collected_ && settle(*slot_) != cudaSuccess) (void)cudaGetLastError();
  if (!pool_) return;
  const std::lock_guard<std::mutex> hold(pool_->lock);
  if (pool_->free.size() < kKeptSlots) pool_->free.push_back(std::move(slot_));
}

RefitOnDevice CudaRefitFrame::on_device() const { return {slot_->fit.as<cuda_ops::RefitFitOut>(), slot_->done}; }

bool CudaRefitFrame::collect(cuda_ops::RefitFitOut& fit, std::string& error) {
  if (!collected_) {
    // A launch that failed was said by launch_refit; a fault while the work
    // ran shows in the event's answer.
    if (cudaError_t err = settle(*slot_); err != cudaSuccess) {
      error = cuda_error("refit kernels", err);
      return false;
    }
    std::memcpy(&fit_, slot_->back.ptr, sizeof(fit_));
    collected_ = true;
  }
  fit = fit_;
  return true;
}

std::shared_ptr<CudaRefitFrame> CudaRings::launch_refit(const uint8_t* device_mask, int stride, int width,
                                                        int height, float cx, float cy, float predicted_width,
                                                        float predicted_height, float boundary_tolerance,
                                                        const std::vector<cuda_ops::RefitRayIn>& rays,
                                                        std::string& error) {
  if (!device_mask || width <= 0 || height <= 0 || stride < width) {
    error = "no mask on the device";
    return nullptr;
  }
  if (!start_state(state_, shared_stream_, "vgellipsefinder", error)) return nullptr;
  if (!refit_pool_) refit_pool_ = std::make_shared<RefitSlots>();
  std::unique_ptr<RefitSlot> slot;
  {
    const std::lock_guard<std::mutex> hold(refit_pool_->lock);
    if (!refit_pool_->free.empty()) {
      slot = std::move(refit_pool_->free.back());
      refit_pool_->free.pop_back();
    }
  }
  if (!slot) slot = std::make_unique<RefitSlot>();
  // A failure gives it back to the pool (nothing of this frame's left running on it).
  auto failed = [&]() -> std::shared_ptr<CudaRefitFrame> {
    const std::lock_guard<std::mutex> hold(refit_pool_->lock);
    if (refit_pool_->free.size() < kKeptSlots) refit_pool_->free.push_back(std::move(slot));
    return nullptr;
  };
  // Its last frame's copies may still be in flight (its buffer dropped
  // unread): the host writes its staging next.
  if (cudaError_t err = settle(*slot); err != cudaSuccess) {
    (void)cudaGetLastError();
    error = cuda_error("refit (an earlier frame)", err);
    return nullptr;  // the slot dropped: its event failed
  }
  if (!slot->done) {
    count_device_allocation();
    if (cudaError_t err = cudaEventCreateWithFlags(&slot->done, cudaEventDisableTiming); err != cudaSuccess) {
      (void)cudaGetLastError();
      error = cuda_error("cudaEventCreate", err);
      return failed();
    }
  }
  const size_t n = rays.size(), up = n * sizeof(cuda_ops::RefitRayIn), hits = n * sizeof(cuda_ops::RefitHitOut);
  if (!reserve_all({std::pair{&slot->rays, std::max<size_t>(up, 1)}, std::pair{&slot->hits, std::max<size_t>(hits, 1)},
                    std::pair{&slot->fit, sizeof(cuda_ops::RefitFitOut)}},
                   error))
    return failed();
  for (HostBuffer* b : {&slot->up, &slot->back})
    if (cudaError_t err = b->reserve(b == &slot->up ? std::max<size_t>(up, 1) : sizeof(cuda_ops::RefitFitOut));
        err != cudaSuccess) {
      error = cuda_error("cudaMallocHost", err);
      return failed();
    }
  DeviceState& s = *state_;
  if (n > 0) {
    std::memcpy(slot->up.ptr, rays.data(), up);
    cudaMemcpyAsync(slot->rays.ptr, slot->up.ptr, up, cudaMemcpyHostToDevice, s.stream);
    cuda_kernels::launch_refit_walks(device_mask, stride, width, height, cx, cy,
                                     slot->rays.as<cuda_ops::RefitRayIn>(), static_cast<int>(n),
                                     slot->hits.as<cuda_ops::RefitHitOut>(), s.stream);
  }
  // No rays (a ring too small to refit): the fit says it failed.
  cuda_kernels::launch_refit_fit(slot->hits.as<cuda_ops::RefitHitOut>(), static_cast<int>(n), cx, cy,
                                 predicted_width, predicted_height, boundary_tolerance,
                                 slot->fit.as<cuda_ops::RefitFitOut>(), s.stream);
  cudaMemcpyAsync(slot->back.ptr, slot->fit.ptr, sizeof(cuda_ops::RefitFitOut), cudaMemcpyDeviceToHost, s.stream);
  cudaError_t err = cudaEventRecord(slot->done, s.stream);
  // A launch that failed is said here, on the launching thread.
  if (err == cudaSuccess) err = cudaGetLastError();
  if (err != cudaSuccess) {
    (void)cudaGetLastError();
    cudaStreamSynchronize(s.stream);  // nothing left running on the slot
    error = cuda_error("refit kernels", err);
    return failed();
  }
  slot->used = true;
  return std::make_shared<CudaRefitFrame>(refit_pool_, std::move(slot));
}

bool CudaRings::run(const uint8_t* mask, int stride, int width, int height, const cuda_ops::RingCandidateParams& params,
                    float boundary_tolerance, std::vector<cuda_ops::RingCandidate>& accepted, std::string& error,
                    const uint8_t* device_mask, std::vector<cuda_ops::ArcGroup>* arcs,
                    const cuda_ops::ArcParams& arc_params, int device_stride) {
  overflowed_ = false;
  accepted.clear();
  if (arcs) arcs->clear();
  if ((!mask && !device_mask) || width <= 0 || height <= 0) {
    error = "empty mask";
    return false;
  }
  if (!start_state(state_, shared_stream_, "vgellipsefinder", error)) return false;
  DeviceState& s = *state_;
  const size_t pixels = static_cast<size_t>(width) * height;
  // A device mask with rows further apart than the width (a search
  // region's view of the frame's) is packed on the device first.
  const bool pack = device_mask && device_stride > 0 && device_stride != width;
  if (device_mask && device_stride > 0 && device_stride < width) {
    error = "the device mask's rows are closer than its width";
    return false;
  }
  if (!reserve_all({std::pair{&s.mask, device_mask && !pack ? 0 : pixels}, std::pair{&s.ink, pixels * sizeof(int)},
                    std::pair{&s.paper, pixels * sizeof(int)}, std::pair{&s.own, pixels * sizeof(int)},
                    std::pair{&s.touches, pixels * sizeof(int)}, std::pair{&s.filled, pixels * 6 * sizeof(double)},
                    std::pair{&s.candidate_of, pixels * sizeof(int)},
                    std::pair{&s.candidates, kCapacity * sizeof(cuda_ops::RingCandidate)},
                    std::pair{&s.deviation, kCapacity * sizeof(int)}, std::pair{&s.count, sizeof(int)}},
                   error))
    return false;
  if (arcs && !reserve_all({std::pair{&s.arc_slot, pixels * sizeof(int)},
                            std::pair{&s.arc_roots, kArcComponents * sizeof(int)},
                            std::pair{&s.arc_keys, kArcGroups * sizeof(int)},
                            std::pair{&s.arc_groups, kArcGroups * sizeof(cuda_ops::ArcGroup)},
                            std::pair{&s.arc_fitted, kArcGroups * sizeof(cuda_ops::ArcGroup)},
                            std::pair{&s.arc_counts, 3 * sizeof(int)}},
                           error))
    return false;
  const uint8_t* m = nullptr;
  if (pack) {
    cudaMemcpy2DAsync(s.mask.ptr, width, device_mask, device_stride, width, height, cudaMemcpyDeviceToDevice, s.stream);
    m = s.mask.as<uint8_t>();
  } else {
    m = device_frame(device_mask, mask, stride, width, height, s.mask, s.stream);
  }
  cudaMemsetAsync(s.own.ptr, 0, pixels * sizeof(int), s.stream);
  cudaMemsetAsync(s.touches.ptr, 0, pixels * sizeof(int), s.stream);
  cudaMemsetAsync(s.filled.ptr, 0, pixels * 6 * sizeof(double), s.stream);
  cudaMemsetAsync(s.candidate_of.ptr, 0xff, pixels * sizeof(int), s.stream);  // -1
  cudaMemsetAsync(s.deviation.ptr, 0, kCapacity * sizeof(int), s.stream);
  cudaMemsetAsync(s.count.ptr, 0, sizeof(int), s.stream);
  cuda_kernels::launch_label(m, s.ink.as<int>(), width, height, true, s.stream);
  cuda_kernels::launch_label(m, s.paper.as<int>(), width, height, false, s.stream);
  cuda_kernels::launch_ring_areas(m, s.ink.as<int>(), s.paper.as<int>(), width, height, s.own.as<int>(),
                                  s.touches.as<int>(), s.stream);
  cuda_kernels::launch_ring_fill(m, s.ink.as<int>(), s.paper.as<int>(), s.touches.as<int>(), width, height,
                                 s.filled.as<double>(), s.stream);
  cuda_kernels::launch_ring_candidates(m, s.ink.as<int>(), s.paper.as<int>(), s.own.as<int>(), s.touches.as<int>(),
                                       s.filled.as<double>(), width, height, params,
                                       s.candidates.as<cuda_ops::RingCandidate>(), s.candidate_of.as<int>(),
                                       kCapacity, s.count.as<int>(), s.deviation.as<int>(), s.stream);
  int arc_counts[3] = {0, 0, 0};
  Downloads down(s.back);
  if (arcs) {
    cudaMemsetAsync(s.arc_slot.ptr, 0xff, pixels * sizeof(int), s.stream);  // -1
    cudaMemsetAsync(s.arc_keys.ptr, 0xff, kArcGroups * sizeof(int), s.stream);  // kNoKey
    cudaMemsetAsync(s.arc_counts.ptr, 0, 3 * sizeof(int), s.stream);
    const cuda_kernels::ArcBuffers b{s.arc_slot.as<int>(),   s.arc_roots.as<int>(),
                                     s.arc_keys.as<int>(),   s.arc_groups.as<cuda_ops::ArcGroup>(),
                                     s.arc_fitted.as<cuda_ops::ArcGroup>(), s.arc_counts.as<int>(),
                                     kArcComponents};
    cuda_kernels::launch_cut_arcs(m, s.ink.as<int>(), s.paper.as<int>(), s.own.as<int>(), s.touches.as<int>(), width,
                                  height, arc_params, b, s.stream);
    arcs->resize(kFirstArcs);
    down.add(arc_counts, s.arc_counts.ptr, 3 * sizeof(int));
    down.add(arcs->data(), s.arc_fitted.ptr, kFirstArcs * sizeof(cuda_ops::ArcGroup));
  }
  // The count and the first candidates (and arcs) copied back together, one
  // wait (through page-locked memory); more only when there are more.
  int found = 0;
  std::vector<cuda_ops::RingCandidate>& all = s.all;
  std::vector<int>& deviation = s.deviation_host;
  all.resize(kFirstCopy);
  deviation.resize(kFirstCopy);
  down.add(&found, s.count.ptr, sizeof(int));
  down.add(all.data(), s.candidates.ptr, kFirstCopy * sizeof(cuda_ops::RingCandidate));
  down.add(deviation.data(), s.deviation.ptr, kFirstCopy * sizeof(int));
  if (!down.wait(s.stream, "ring kernels", error)) return false;
  if (found > kCapacity) {
    overflowed_ = true;
    error = std::to_string(found) + " ring candidates in one frame, more than the device keeps (" +
            std::to_string(kCapacity) + ")";
    return false;
  }
  if (arcs && arc_counts[0] > kArcComponents) {
    overflowed_ = true;
    error = std::to_string(arc_counts[0]) + " components on the frame's edge in one frame, more than the device " +
            "follows (" + std::to_string(kArcComponents) + ")";
    return false;
  }
  if (arcs && arc_counts[2] > 0) {
    // A component bordered more papers on the edge than it has arcs for;
    // which it kept depends on the threads' order, so the CPU does this frame.
    overflowed_ = true;
    error = "an ink component on the frame's edge borders more than " +
            std::to_string(cuda_ops::kArcsPerComponent) + " paper components on it";
    return false;
  }
  if (arcs) {
    arcs->resize(static_cast<size_t>(arc_counts[1]));
    if (arc_counts[1] > kFirstArcs) {
      cudaMemcpyAsync(arcs->data() + kFirstArcs, s.arc_fitted.as<cuda_ops::ArcGroup>() + kFirstArcs,
                      static_cast<size_t>(arc_counts[1] - kFirstArcs) * sizeof(cuda_ops::ArcGroup),
                      cudaMemcpyDeviceToHost, s.stream);
      if (!finish(s.stream, "arc download", error)) return false;
    }
  }
  all.resize(static_cast<size_t>(found));
  deviation.resize(static_cast<size_t>(found));
  if (found > kFirstCopy) {
    const size_t rest = static_cast<size_t>(found - kFirstCopy);
    cudaMemcpyAsync(all.data() + kFirstCopy, s.candidates.as<cuda_ops::RingCandidate>() + kFirstCopy,
                    rest * sizeof(cuda_ops::RingCandidate), cudaMemcpyDeviceToHost, s.stream);
    cudaMemcpyAsync(deviation.data() + kFirstCopy, s.deviation.as<int>() + kFirstCopy, rest * sizeof(int),
                    cudaMemcpyDeviceToHost, s.stream);
    if (!finish(s.stream, "ring download", error)) return false;
  }
  for (size_t k = 0; k < all.size(); ++k)
    if (deviation[k] <= cuda_ops::ring_limit(all[k], boundary_tolerance)) accepted.push_back(all[k]);
  // The threads appended them in any order: their roots give the CPU's.
  std::sort(accepted.begin(), accepted.end(),
            [](const cuda_ops::RingCandidate& a, const cuda_ops::RingCandidate& b) { return a.root < b.root; });
  return true;
}

bool CudaRings::refit_walks(const uint8_t* device_mask, int stride, int width, int height, float cx, float cy,
                            const std::vector<cuda_ops::RefitRayIn>& rays, std::vector<cuda_ops::RefitHitOut>& hits,
                            std::string& error) {
  hits.assign(rays.size(), cuda_ops::RefitHitOut{0, 0, 0.f, 0.f, 0.f, 0.f});
  if (!device_mask || width <= 0 || height <= 0 || stride < width) {
    error = "no mask on the device";
    return false;
  }
  if (!start_state(state_, shared_stream_, "vgellipsefinder", error)) return false;
  if (rays.empty()) return true;
  DeviceState& s = *state_;
  const size_t up = rays.size() * sizeof(cuda_ops::RefitRayIn), down = rays.size() * sizeof(cuda_ops::RefitHitOut);
  if (!reserve_all({std::pair{&s.refit_rays, up}, std::pair{&s.refit_hits, down}}, error)) return false;
  if (cudaError_t err = s.refit_up.reserve(up); err != cudaSuccess) {
    error = cuda_error("cudaMallocHost", err);
    return false;
  }
  std::memcpy(s.refit_up.ptr, rays.data(), up);
  cudaMemcpyAsync(s.refit_rays.ptr, s.refit_up.ptr, up, cudaMemcpyHostToDevice, s.stream);
  cuda_kernels::launch_refit_walks(device_mask, stride, width, height, cx, cy,
                                   s.refit_rays.as<cuda_ops::RefitRayIn>(), static_cast<int>(rays.size()),
                                   s.refit_hits.as<cuda_ops::RefitHitOut>(), s.stream);
  Downloads d(s.back);
  d.add(hits.data(), s.refit_hits.ptr, down);
  return d.wait(s.stream, "refit kernel", error);
}

void* CudaRings::stream(std::string& error) { return stage_stream(state_, shared_stream_, "vgellipsefinder", error); }

void CudaRings::use_stream(void* stream) { share_stage_stream(state_, shared_stream_, stream); }

}  // namespace vg::cuda
