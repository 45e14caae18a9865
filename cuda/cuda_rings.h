// The ellipse stage's rings on the GPU without findContours
// (kernels/ring_ops.h): the mask (uploaded, or where a CUDA binarize left
// it) labelled by union-find, ink 8-connected and paper 4-connected; each
// component filled with what is nested in it; the filled moments' ellipse,
// the area check and the outline's deviation per component; the candidates
// that pass (tens of 40-byte records) are the one copy back. The host pairs
// them into rings (ring_plan.h: rings_from_candidates), as vg::EllipseFinder
// pairs its contours. Rings cut by the frame's edge are not found here (the
// CPU fits their arcs). Plain C++ to use.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "cuda_binarize.h"  // device_missing
#include "kernels/ring_ops.h"

namespace vg::cuda {

class CudaRings {
 public:
  CudaRings();
  ~CudaRings();
  CudaRings(const CudaRings&) = delete;
  CudaRings& operator=(const CudaRings&) = delete;

  // One mask (nonzero = ink; rows `stride` bytes apart) -> the candidates
  // whose outline lies within `boundary_tolerance` (ring_limit) of their
  // ellipse, in the order of their roots. `device_mask`: the mask already on
  // the device (width*height bytes, rows packed), read where it is. False
  // with `error` without a device, on a CUDA error, or when more than 4096
  // components are candidates (overflowed(): the caller uses the CPU).
  bool run(const uint8_t* mask, int stride, int width, int height, const cuda_ops::RingCandidateParams& params,
           float boundary_tolerance, std::vector<cuda_ops::RingCandidate>& accepted, std::string& error,
           const uint8_t* device_mask = nullptr);
  bool overflowed() const { return overflowed_; }

 private:
  struct DeviceState;
  std::unique_ptr<DeviceState> state_;
  bool overflowed_ = false;
};

}  // namespace vg::cuda
