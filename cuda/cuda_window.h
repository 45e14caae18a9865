// A window of the frame's gray copied down from the GPU, for the CPU's parts
// of a tracked frame whose gray lies on the device (a frame in CUDA memory
// that vgcudabinarize made the gray of): vgcudasegmentfinder's rings' search
// and decision read the frame only near the tracked ring (vg::ring_read_box,
// segment_finder.h), so the window about it comes down instead of the whole
// gray, queued on the stage's stream ahead of the rings' work: that work's
// one wait lands it. Plain C++ to use.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

namespace vg::cuda {

class CudaGrayWindow {
 public:
  // As every stage class's (CudaInkExtent's): the stream its copies go on,
  // its own or the element's (use_stream).
  void* stream(std::string& error);
  void use_stream(void* stream);
  CudaGrayWindow();
  ~CudaGrayWindow();
  CudaGrayWindow(const CudaGrayWindow&) = delete;
  CudaGrayWindow& operator=(const CudaGrayWindow&) = delete;

  // Queues the copy of the window (x, y, w, h: inside the frame) of
  // `device_gray` (width*height bytes, rows packed, on the device) into the
  // host image, and an event after it; waits for nothing. The host image
  // (width*height bytes, rows packed, page-locked) is kept from frame to
  // frame and grows only: outside the window it holds what an earlier
  // frame's copies left there. `device_gray` must stay as it is until the
  // copy lands. An empty window copies nothing (complete() then copies the
  // whole). False with `error` on a CUDA error or a window off the frame.
  bool launch(const uint8_t* device_gray, int width, int height, int x, int y, int w, int h, std::string& error);
  // The launched copy landed: waits only when it has not yet (a later wait
  // on the stream landed it: no wait, an event query).
  bool land(std::string& error);
  // The rest of the frame copied down too (after a launch; the host waits):
  // the host image is then the whole gray.
  bool complete(std::string& error);
  // The rectangle (x, y, w, h: inside the frame) copied down too (after a
  // launch; the host waits): when the launched window was empty it becomes
  // that rectangle, else the rest of the frame comes down (complete).
  bool cover(int x, int y, int w, int h, std::string& error);
  // What the host image holds of the launched frame (after a launch).
  void window(int& x, int& y, int& w, int& h) const;
  // The host image holds the whole launched frame.
  bool whole() const;
  // A launch not landed yet.
  bool pending() const { return pending_; }
  // The host image (nullptr before the first launch).
  const uint8_t* host() const;
  // Bytes the launches and completions copied down since the start (for the log).
  unsigned long long bytes_down() const { return bytes_down_; }

 private:
  struct DeviceState;
  std::unique_ptr<DeviceState> state_;
  void* shared_stream_ = nullptr;  // use_stream's
  bool pending_ = false;           // launched, not landed
  unsigned long long bytes_down_ = 0;
};

}  // namespace vg::cuda
