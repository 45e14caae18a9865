// The segment finder's ring patches on the GPU (vg::SegmentFinder::make_patch
// for every searched ring at once): the gray frame read where it lies (or
// uploaded), each ring resampled into its patch as cv::warpAffine does it,
// blurred, its Sobel gradients, its Canny thresholds from the gradients
// inside its disc, Canny, the disc and the dilation (kernels/patch_ops.h,
// edge_ops.h); the blurred patches, gradients and edges come back in one
// wait (page-locked). Asked for lines, the device runs cv::HoughLinesP on
// each patch's edges too (kernels/houghp_ops.h, one warp a patch: the same
// segments in the same order), and the lines come back instead of the
// edges; and the ink outlines' sides (kernels/outline_ops.h, one thread a
// patch) instead of the blurred patches; and every segment refined on its
// patch's gradients (kernels/refine_ops.h, one thread a segment), so that
// the gradients need not come back. To the bit the CPU's on the grid
// (tests/cuda/test_patch_grid.cpp, test_houghp_grid.cpp, test_refine_grid.cpp).
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "cuda_binarize.h"  // device_missing
#include "kernels/houghp_ops.h"
#include "kernels/patch_ops.h"
#include "kernels/refine_ops.h"
#include "kernels/refit_ops.h"

namespace vg::cuda {

struct RingPatchParams {
  double canny_low = 0, canny_high = 0;  // <= 0: from the gradients (vg::SegmentParams)
  bool hough = true;                     // Canny's edges (ring_hough)
  bool thicken = true;                   // dilated once (thicken_edges)
  // cv::HoughLinesP's on each patch, in the patch's pixels (SegmentParams:
  // hough_angle_step, hough_threshold, min_length and max_gap times
  // normalized_radius).
  double hough_theta = 2.0 * 3.14159265358979323846 / 180.0;
  int hough_threshold = 8;
  double min_length = 8.64, max_gap = 2.88;
  bool outlines = true;  // the ink outlines' sides (outline_segments), min_length long
  // Every segment refined on the patch's gradients on the device too
  // (kernels/refine_ops.h), when the device finds the lines and the outlines.
  bool refine = true;
};

// Each patch's Hough lines: patch k's are lines[k * capacity, + counts[k]).
// counts[k] > capacity: more than there is room for; that patch's edges
// came back instead, for the CPU's Hough.
struct RingPatchLines {
  int capacity = 128;  // a patch's lines at most (a test makes it small)
  std::vector<cuda_ops::HoughPSegment> lines;
  std::vector<int> counts;
  // Each line's refinement on the patch's gradients, in the same slots
  // (refine_ops.h's; empty unless the device refined them).
  std::vector<cuda_ops::RefinedSegment> refined;
  // Patch k's lines did not fit (or the count makes no sense): its edges
  // came back instead.
  bool overflowed(size_t k) const { return counts[k] < 0 || counts[k] > capacity; }
  bool any_overflowed() const {
    for (size_t k = 0; k < counts.size(); ++k)
      if (overflowed(k)) return true;
    return false;
  }
};

// Each patch's ink outlines' sides (kernels/outline_ops.h), in the same
// layout. counts[k] < 0: something had no room; the blurred patches came
// back instead, for the CPU's outline_edges.
struct RingPatchOutlines : RingPatchLines {
  RingPatchOutlines() { capacity = 64; }
};

// Whether CudaRingPatches::run refines the segments on the device with
// these settings: the device finds the lines and the outlines (those asked for).
inline bool refines_on_device(const RingPatchParams& p, const RingPatchLines* lines,
                              const RingPatchOutlines* outlines) {
  return p.refine && (p.hough || p.outlines) && (!p.hough || lines) && (!p.outlines || outlines);
}

// A tracked frame's one patch planned on the device from its ring refitted
// there (CudaRings::launch_refit), instead of plans and discs from the host:
// the stream waits for the refit's event on the device, and a kernel makes
// the plan (kernels/refit_ops.h: tracked_patch_plan_at) and copies its disc
// from the table (uploaded once a patch size). The plan the device made
// comes back with the answers, for the host to check against its own.
// Where a tracked frame's patch's answers lie on the device, for work
// queued behind them (TrackedPlan::before_wait).
struct TrackedPatchOnDevice {
  void* stream = nullptr;                                // the patches' (a cudaStream_t)
  const cuda_ops::RefitFitOut* fit = nullptr;            // the ring
  const cuda_ops::PatchPlan* plan = nullptr;             // its patch's plan
  const cuda_ops::RefinedSegment* outlines = nullptr;    // the outlines' sides refined, [capacity]
  const int* outline_count = nullptr;                    // their count
  int outline_capacity = 0;
  // The Hough's lines refined, when the device found and refined them
  // (nullptr otherwise), [capacity], and their count.
  const cuda_ops::RefinedSegment* lines = nullptr;
  const int* line_count = nullptr;
  int line_capacity = 0;
  const uint8_t* gray = nullptr;                         // the frame (rows packed)
  int width = 0, height = 0;
};

struct TrackedPlan {
  const cuda_ops::RefitFitOut* fit = nullptr;  // on the device
  void* ready = nullptr;                       // cudaEvent_t recorded after it
  cuda_ops::TrackedPatchParams params{};
  const std::vector<uint8_t>* disc_table = nullptr;  // (half + 1) discs, side * side bytes each
  const std::vector<int>* disc_counts = nullptr;     // each one's pixels
  cuda_ops::PatchPlan* plan_back = nullptr;          // the device's plan
  // Work queued on the patches' stream behind them, before the answers'
  // one wait (which lands it too): given where the answers lie. Called
  // only when the device found and refined the outlines' sides.
  std::function<void(const TrackedPatchOnDevice&)> before_wait;
};

class CudaRingPatches {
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
  CudaRingPatches();
  ~CudaRingPatches();
  CudaRingPatches(const CudaRingPatches&) = delete;
  CudaRingPatches& operator=(const CudaRingPatches&) = delete;

  // plans[k] and discs (side * side bytes a patch, packed) -> blurred, dx,
  // dy and edges (side * side a patch, packed; edges empty without hough).
  // With `lines` (and hough) the device's Hough fills it, and `edges` comes
  // back only when a patch had more lines than room (then all of them).
  // With `outlines` (and params.outlines) the device finds the ink outlines'
  // sides too, and `blurred` comes back only when a patch's had no room;
  // without params.outlines it does not come back (nothing reads it).
  // When it refines them as well (refines_on_device), their `refined` are
  // filled and `dx` and `dy` come back (and are left empty otherwise) only
  // when a patch's lines or outlines had no room: the CPU then refines it.
  // The frame: `device_gray` when a stage before left it on the device
  // (width*height bytes, rows packed), else `gray` (rows `stride` bytes
  // apart) goes up. False with `error` when CUDA fails (no device: "no CUDA
  // device (...): use vgsegmentfinder"). With `tracked`, one patch planned
  // on the device (TrackedPlan): `plans` and `discs` are not read.
  bool run(const uint8_t* gray, int stride, int width, int height, const uint8_t* device_gray,
           const std::vector<cuda_ops::PatchPlan>& plans, const std::vector<uint8_t>& discs, int side,
           const RingPatchParams& params, std::vector<uint8_t>& blurred, std::vector<int16_t>& dx,
           std::vector<int16_t>& dy, std::vector<uint8_t>& edges, RingPatchLines* lines, RingPatchOutlines* outlines,
           std::string& error, const TrackedPlan* tracked = nullptr);

 private:
  struct DeviceState;
  std::unique_ptr<DeviceState> state_;
  void* shared_stream_ = nullptr;  // use_stream's
};

}  // namespace vg::cuda
