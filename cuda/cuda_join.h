// The whole line joiner on the GPU (vg::LineJoiner::run): the segments and
// the regions go up in one copy, every kernel of kernels/line_ops.h runs on
// one CUDA stream (the segments ordered longest first, grouped into lines a
// region a thread, merged, refined on the frame's edges a profile a thread,
// merged and refined again, numbered, intersected a pair a thread), and the
// lines, their segments and the intersections come back in one copy into
// page-locked memory: one wait a frame (a second copy only past 512
// intersections). line_plan.h makes the inputs from vision's types and the
// answer into vg::JoinResult (join_on_device), the CPU's to the bit on the
// grid (tests/cuda/test_join_grid.cpp).
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "cuda_binarize.h"  // device_missing
#include "join_pack.h"

namespace vg::cuda {

struct JoinSlot;
struct JoinSlots;

// What a frame's first copy back holds: its header, every segment's next,
// its first `lines` lines (-1: all the room) and `crossings`
// intersections; a frame with more has the rest copied when collected
// (a wait).
struct JoinFirstCopy {
  int lines = -1;
  int crossings = 512;
};

// A frame's join queued on the device (CudaLineJoiner::launch), in memory
// of its own until it goes: its answer stays on the device for a CUDA stage
// after (on_device: the pattern matcher reads its lines there), and its copy
// back into page-locked memory is queued behind it, with an event after
// both; nothing has waited for it. Frames in flight share nothing the host
// writes or reads (the joiner's working buffers on the device serve them in
// turn, on its stream), so a queue may hold several. One never collected
// waits for its work as it goes (that work reads the frame's gray). Going, it gives its memory back to its joiner's
// pool for a later frame (or frees it, the joiner gone): it must go with
// the joiner's CUDA context current.
class CudaJoinedFrame {
 public:
  CudaJoinedFrame(std::shared_ptr<JoinSlots> pool, std::unique_ptr<JoinSlot> slot, int segments, int frame_slot,
                  JoinFirstCopy first);
  ~CudaJoinedFrame();
  CudaJoinedFrame(const CudaJoinedFrame&) = delete;
  CudaJoinedFrame& operator=(const CudaJoinedFrame&) = delete;
  // The answer where it lies, and its `ready` event (for work queued after
  // it on another stream: cudaStreamWaitEvent).
  JoinedOnDevice on_device() const;
  // The answer as copied back, valid while this lives: the host waits only
  // when the copy has not landed yet (when a stage after waited for work
  // queued behind it, it has), and past 512 intersections it copies the
  // rest (a wait). False with `error` when the device's work failed.
  bool collect(JoinBack& back, std::string& error);

 private:
  std::shared_ptr<JoinSlots> pool_;
  std::unique_ptr<JoinSlot> slot_;
  int segments_, frame_slot_;
  JoinFirstCopy first_;  // what the first copy back holds (more: another copy)
  bool collected_ = false;
  JoinBack back_{};
};

class CudaLineJoiner {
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
  CudaLineJoiner();
  ~CudaLineJoiner();
  CudaLineJoiner(const CudaLineJoiner&) = delete;
  CudaLineJoiner& operator=(const CudaLineJoiner&) = delete;

  // One frame's join of `pack` (line_plan.h's pack_join), its answer in
  // `back` (unpack_join makes it a vg::JoinResult). The lines are refined on
  // the gray frame when pack.settings.refine: `device_gray` when a stage
  // before left it on the device (width*height bytes, rows packed), else
  // `gray` (rows `stride` bytes apart) goes up. False with `error` when CUDA
  // fails (no device: "no CUDA device (...): use vglinejoiner").
  bool run(const JoinPack& pack, const uint8_t* gray, int stride, const uint8_t* device_gray, JoinBack& back,
           std::string& error);
  // The same join queued, waiting for nothing (its answer is `frame`'s:
  // collect it there, or read it on the device). The gray is read on the
  // device during the join: `device_gray` must stay as it is until the
  // frame's work is done (the frame's own gray does); `gray` is copied
  // before this returns. nullptr with `error` when CUDA fails.
  std::shared_ptr<CudaJoinedFrame> launch(const JoinPack& pack, const uint8_t* gray, int stride,
                                          const uint8_t* device_gray, std::string& error);
  // The same join of segments and regions a kernel before made on the
  // device (cuda_decision.h), their count read there too: `settings` as
  // pack_join makes them, with segments the room for them (the count is
  // clamped to it), regions theirs. Queued behind that kernel on this
  // stage's stream (the element's: use_stream), waiting for nothing; the
  // frame's answer as launch's, `first` of it in the first copy back
  // (launch's: every line and 512 intersections; more come in another
  // copy, a wait).
  std::shared_ptr<CudaJoinedFrame> launch_on_device(const JoinInputOnDevice& input,
                                                    const cuda_ops::JoinSettings& settings, int frame_slot,
                                                    JoinFirstCopy first, const uint8_t* device_gray,
                                                    std::string& error);

 private:
  std::shared_ptr<CudaJoinedFrame> launch_work(const JoinPack* pack, const JoinInputOnDevice* on_device,
                                               const cuda_ops::JoinSettings& settings, int frame_slot,
                                               JoinFirstCopy first, const uint8_t* gray, int stride,
                                               const uint8_t* device_gray, std::string& error);
  struct DeviceState;
  std::unique_ptr<DeviceState> state_;
  std::shared_ptr<JoinSlots> pool_;  // the frames' answers' memory, shared with the frames in flight
  std::shared_ptr<CudaJoinedFrame> ran_;  // run()'s frame, kept until the next run (its back's memory)
  void* shared_stream_ = nullptr;  // use_stream's
};

}  // namespace vg::cuda
