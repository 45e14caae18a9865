// A tracked frame's first try decided on the GPU (issue 4: a tracked frame
// in CUDA memory brings back the few bytes of its answer, not its gray).
// vgcudasegmentfinder's first try on a tracked frame is the ink outlines'
// sides of the one ring the ellipse stage refitted on the device (its second,
// when they match nothing, the Hough's lines too); their patch is made
// there (CudaRingPatches with a TrackedPlan), and this queues the rest
// behind it on the same stream, before the patch's one wait (a class a
// try): one
// thread reads the ring where the refit left it, measures its inside's
// roughness, maps the refined sides into the frame and writes the regions
// (kernels/decision_ops.h); the whole line joiner runs on those segments
// where they lie (CudaLineJoiner::launch_on_device, the lines refined on the
// frame's gray there), and the line rules on its lines where they lie
// (CudaLineRules::queue_joined). What comes back, into page-locked memory:
// the roughness and the segments' count (16 bytes), the segments (20 bytes
// each, room for the patch's 64 outline sides and, for the second try, 64
// of its Hough lines), the joiner's lines and intersections, and two
// regions' answers. The host makes the stage's
// decision from them (vgst::StageDecision: the joiner's answer unpacked on
// the host's segments, which must be the device's, and the matcher's choice
// on the rules' answers), with no gray. Plain C++ to use.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "cuda_join.h"
#include "cuda_match.h"
#include "cuda_patches.h"
#include "kernels/decision_ops.h"

namespace vg::cuda {

struct TrackedDecisionBack {
  cuda_ops::TrackedDecisionOut out{};            // whether it holds, the segments' count, the roughness
  JoinBack joined;                               // the joiner's answer (valid until the next launch)
  const cuda_ops::MatchAnswer* answers = nullptr;  // [2]: the ring's, the frame's
  const cuda_ops::JoinSegment* segments = nullptr;  // [out.segments]: what the joiner joined
};

class CudaTrackedDecision {
 public:
  CudaTrackedDecision();
  ~CudaTrackedDecision();
  CudaTrackedDecision(const CudaTrackedDecision&) = delete;
  CudaTrackedDecision& operator=(const CudaTrackedDecision&) = delete;
  // As every stage class's: the element's one stream (the patches' too).
  void* stream(std::string& error);
  void use_stream(void* stream);

  // This frame's decision queued behind its patch (TrackedPlan::before_wait's
  // `at`, on this class's stream), waiting for nothing: the first try's (the
  // outlines' sides alone), or with `hough` the second's (the Hough's lines,
  // then the outlines' sides; `at` must have the lines). `join`:
  // pack_join's settings for one ellipse (its segments not read: the room
  // is the patch's), `match`: pack_match's for one ellipse (its lines and
  // intersections not read), `max_roughness` the segment finder's
  // max_interior_roughness. False with `error` when CUDA fails (then
  // nothing is pending).
  bool launch(const TrackedPatchOnDevice& at, const cuda_ops::JoinSettings& join,
              const cuda_ops::MatchSettings& match, float max_roughness, bool hough, std::string& error);
  // A launch not collected or dropped yet.
  bool pending() const { return pending_; }
  // The launched frame's answer: no wait when the patch's wait landed it (an
  // event query), else one. False with `error` when the device's work failed.
  bool collect(TrackedDecisionBack& back, std::string& error);
  // The launched frame's work forgotten: waited for if still running (it
  // reads the frame's gray, which may go back to its pool).
  void drop();

 private:
  struct DeviceState;
  std::unique_ptr<DeviceState> state_;
  CudaLineJoiner joiner_;
  CudaLineRules rules_;
  std::shared_ptr<CudaJoinedFrame> joined_;  // the launched frame's join
  void* shared_stream_ = nullptr;            // use_stream's
  bool pending_ = false;
};

}  // namespace vg::cuda
