// The pattern matcher's line rules on the GPU (vg::line_rule_detections):
// the lines, intersections and regions go up in one copy, one thread a
// region finds its cross and triangles as the CPU's RegionMatcher does
// (kernels/match_ops.h: the bars and their crossings, the triangles whole
// and by two legs, their ink and paper checked on the gray frame), and the
// answers (two detections a region at most) come back in one copy into
// page-locked memory: one wait. match_plan.h makes the inputs from vision's
// types and the answers into detections, the CPU's to the bit on the grid
// (tests/cuda/test_match_grid.cpp).
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "cuda_binarize.h"  // device_missing
#include "join_pack.h"
#include "match_pack.h"

namespace vg::cuda {

class CudaLineRules {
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
  CudaLineRules();
  ~CudaLineRules();
  CudaLineRules(const CudaLineRules&) = delete;
  CudaLineRules& operator=(const CudaLineRules&) = delete;

  // Every region's answer (answers[k] for pack.regions[k]). The figures'
  // ink is read on the gray frame: `device_gray` when a stage before left it
  // on the device (width*height bytes, rows packed), else `gray` (rows
  // `stride` bytes apart) goes up. False with `error` when CUDA fails (no
  // device: "no CUDA device (...): use vgpatternmatcher").
  bool run(const MatchPack& pack, const uint8_t* gray, int stride, const uint8_t* device_gray,
           std::vector<cuda_ops::MatchAnswer>& answers, std::string& error);
  // The same on the joiner's answer where it lies (issue 4: the lines stay
  // on the GPU from the joiner to the matcher): `joined` is made into the
  // rules' lines and intersections on the device (handoff_ops.h), after its
  // `ready` event, with no wait on the host; `pack` gives the regions and
  // settings (its lines and intersections are not read). The answers'
  // intersections index the joiner's in the CPU's order (unpack_join's).
  bool run_joined(const MatchPack& pack, const JoinedOnDevice& joined, const uint8_t* gray, int stride,
                  const uint8_t* device_gray, std::vector<cuda_ops::MatchAnswer>& answers, std::string& error);

  // The same on the joiner's answer where it lies, with the regions made
  // on the device too (cuda_decision.h: `device_regions`, settings.regions
  // of them), queued behind `joined`'s event on this stage's stream and
  // waiting for nothing: the answers are copied into `answers_back`
  // (settings.regions of them, page-locked memory of the caller's) when
  // the stream gets there. `settings` as pack_match makes them. The frame
  // is read on the device (`device_gray`).
  bool queue_joined(const cuda_ops::MatchSettings& settings, const JoinedOnDevice& joined,
                    const cuda_ops::MatchRegion* device_regions, const uint8_t* device_gray,
                    cuda_ops::MatchAnswer* answers_back, std::string& error);

 private:
  struct DeviceState;
  // `pack` gives what is not on the device; `queued`: copy the answers
  // into `answers` without waiting (else wait for them).
  bool launch(const cuda_ops::MatchSettings& settings, const MatchPack* pack, const JoinedOnDevice* joined,
              const cuda_ops::MatchRegion* device_regions, const uint8_t* gray, int stride,
              const uint8_t* device_gray, cuda_ops::MatchAnswer* answers, bool queued, std::string& error);
  std::unique_ptr<DeviceState> state_;
  void* shared_stream_ = nullptr;  // use_stream's
};

}  // namespace vg::cuda
