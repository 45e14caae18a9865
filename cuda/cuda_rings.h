// The ellipse stage's rings on the GPU without findContours
// (kernels/ring_ops.h): the mask (uploaded, or where a CUDA binarize left
// it) labelled by union-find, ink 8-connected and paper 4-connected; each
// component filled with what is nested in it; the filled moments' ellipse,
// the area check and the outline's deviation per component; the candidates
// that pass (tens of 40-byte records) are the one copy back. The host pairs
// them into rings (ring_plan.h: rings_from_candidates), as vg::EllipseFinder
// pairs its contours. With `arcs`, also the arcs of the rings cut by the
// frame's edge (kernels/arc_ops.h: each ink component on the edge, its
// outline along each paper component on the edge summed, fitted and
// measured), which ring_plan.h's cut_rings_from_arcs makes into rings as
// vg::EllipseFinder makes them from its contours' runs. Plain C++ to use.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "cuda_binarize.h"  // device_missing
#include "kernels/arc_ops.h"
#include "kernels/refit_ops.h"
#include "kernels/ring_ops.h"

namespace vg::cuda {

struct RefitSlot;
struct RefitSlots;

// A tracked frame's refit where the device left it (CudaRings::launch_refit):
// the walks and the fit queued, nothing waited for. A stage after reads the
// fit where it lies (on_device: the fit and the event recorded after it, a
// cudaEvent_t, for its stream to wait on: cudaStreamWaitEvent); collect()
// gives the fit as copied back, waiting only when the copy has not landed
// (when a stage waited for work queued behind the event, it has). Its memory
// is a slot of its CudaRings' pool, its own while it lives: frames in flight
// at once share nothing. Destroyed with the CUDA context current.
struct RefitOnDevice {
  const cuda_ops::RefitFitOut* fit;
  void* ready;  // cudaEvent_t
};
class CudaRefitFrame {
 public:
  CudaRefitFrame(std::shared_ptr<RefitSlots> pool, std::unique_ptr<RefitSlot> slot);
  ~CudaRefitFrame();
  CudaRefitFrame(const CudaRefitFrame&) = delete;
  CudaRefitFrame& operator=(const CudaRefitFrame&) = delete;
  RefitOnDevice on_device() const;
  // False with `error` when the device's work failed.
  bool collect(cuda_ops::RefitFitOut& fit, std::string& error);

 private:
  std::shared_ptr<RefitSlots> pool_;
  std::unique_ptr<RefitSlot> slot_;
  bool collected_ = false;
  cuda_ops::RefitFitOut fit_{};
};

class CudaRings {
 public:
  // The CUDA stream this stage's work is queued on (a cudaStream_t), made
  // now if need be (with the context current); nullptr with `error`
  // without a device. A stage reading another's device image makes it
  // wait for that image's writes (vgst::device_memory_pointer_on).
  void* stream(std::string& error);
  // From now on this stage's work goes on `stream` (its element's one
  // stream, shared by the element's stages; it outlives this stage) instead
  // of a stream of its own.
  void use_stream(void* stream);
  CudaRings();
  ~CudaRings();
  CudaRings(const CudaRings&) = delete;
  CudaRings& operator=(const CudaRings&) = delete;

  // One mask (nonzero = ink; rows `stride` bytes apart) -> the candidates
  // whose outline lies within `boundary_tolerance` (ring_limit) of their
  // ellipse, in the order of their roots. `device_mask`: the mask already on
  // the device, read where it is: width*height bytes, its rows
  // `device_stride` bytes apart (0: packed; a search region's view of the
  // frame's mask has the frame's width, and is packed on the device first).
  // `arcs` (when not null): the fitted arcs of the components on the frame's
  // edge, in any order, with `arc_params`. False with `error` without a
  // device, on a CUDA error, or when more than 4096 components are
  // candidates, more than 512 components on the edge have arcs or one of
  // them borders more than kArcsPerComponent papers on the edge
  // (overflowed(): the caller uses the CPU).
  bool run(const uint8_t* mask, int stride, int width, int height, const cuda_ops::RingCandidateParams& params,
           float boundary_tolerance, std::vector<cuda_ops::RingCandidate>& accepted, std::string& error,
           const uint8_t* device_mask = nullptr, std::vector<cuda_ops::ArcGroup>* arcs = nullptr,
           const cuda_ops::ArcParams& arc_params = {}, int device_stride = 0);
  bool overflowed() const { return overflowed_; }
  // A tracked frame's refit (vg::EllipseFinder::refit_walk for each ray,
  // kernels/refit_ops.h): each ray's walk from (cx, cy) on the mask where it
  // lies on the device (rows `stride` bytes apart); the rays go up and the
  // hits (their edge points) come back, a few hundred bytes, for the
  // host's fit (EllipseFinder::refit_from_hits): one wait.
  bool refit_walks(const uint8_t* device_mask, int stride, int width, int height, float cx, float cy,
                   const std::vector<cuda_ops::RefitRayIn>& rays, std::vector<cuda_ops::RefitHitOut>& hits,
                   std::string& error);
  // The same walks and the fit through them on the device too
  // (refit_fit_at, with the predicted ring's size and the finder's
  // boundary tolerance), queued and left there: no wait. Its fit is copied
  // back into the frame's own page-locked memory on the stream. nullptr with
  // `error` when CUDA fails.
  std::shared_ptr<CudaRefitFrame> launch_refit(const uint8_t* device_mask, int stride, int width, int height,
                                               float cx, float cy, float predicted_width, float predicted_height,
                                               float boundary_tolerance,
                                               const std::vector<cuda_ops::RefitRayIn>& rays, std::string& error);

 private:
  struct DeviceState;
  std::unique_ptr<DeviceState> state_;
  void* shared_stream_ = nullptr;  // use_stream's
  bool overflowed_ = false;
  std::shared_ptr<RefitSlots> refit_pool_;  // launch_refit's frames' memory, shared with the frames in flight
};

}  // namespace vg::cuda
