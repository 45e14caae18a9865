// The segment finder's frame search, its per-pixel part on the GPU
// (vg::SegmentFinder::frame_edges): the gray frame uploaded once, scaled down
// by a whole factor, blurred, its Sobel gradients, Canny (its thresholds
// from the gradients' histogram on the device), the region of interest, on
// one CUDA stream; the small gradients and edges (at most frame_max_side a
// side: 213x160 for 640x480) are the one copy back and the one wait. With
// frame-hough=peaks the Hough runs here too (kernels/hough_ops.h) and its
// segments come back instead of the edges, and, asked, each refined on the
// gradients (kernels/refine_ops.h) instead of the gradients. Plain C++ to use.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "cuda_binarize.h"  // device_missing
#include "kernels/hough_ops.h"
#include "kernels/houghp_ops.h"
#include "kernels/refine_ops.h"

namespace vg::cuda {

struct FrameEdgesParams {
  int factor = 1;                             // SegmentFinder::frame_factor
  double canny_low = 0, canny_high = 0;        // 0: from the gradients, as the finder
  int frame_min_edge = 150;
};

class CudaFrameEdges {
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
  CudaFrameEdges();
  ~CudaFrameEdges();
  CudaFrameEdges(const CudaFrameEdges&) = delete;
  CudaFrameEdges& operator=(const CudaFrameEdges&) = delete;

  // The region of interest at the edges' size (255 inside, dense); nullptr:
  // none. Uploaded once, kept until changed.
  bool set_region(const uint8_t* region, int width, int height, std::string& error);
  // One gray frame -> dx, dy (int16) and edges (255 = edge), each
  // width/factor x height/factor (rounded), dense. Never throws. `device_gray`:
  // the frame already on the device (width*height bytes, rows packed), used
  // where it is instead of uploading `gray`.
  // `hough` (when given): the Hough by peaks on the device too
  // (kernels/hough_ops.h, frame-hough=peaks), its segments into `lines` in
  // vg::hough_peak_segments' order; `edges` may then be null (not copied back).
  // `refined` (with `hough`): each of those segments refined on the
  // gradients on the device too (kernels/refine_ops.h), line for line; `dx`
  // and `dy` may then be null (not copied back).
  bool run(const uint8_t* gray, int stride, int width, int height, const FrameEdgesParams& params, int16_t* dx,
           int16_t* dy, uint8_t* edges, std::string& error, const uint8_t* device_gray = nullptr,
           const cuda_ops::HoughGrid* hough = nullptr, std::vector<cuda_ops::HoughSegment>* lines = nullptr,
           std::vector<cuda_ops::RefinedSegment>* refined = nullptr);
  // frame-hough=probabilistic (the default) on the device too: the edges as
  // run makes them, then cv::HoughLinesP itself on them (kernels/houghp_ops.h,
  // one warp: the same segments in its order) and each segment refined on
  // the gradients (kernels/refine_ops.h); only the segments and their
  // refinements come back (`lines`, `refined`, line for line), in one wait
  // (a second past 256). `grid` is houghp_grid's for the edges' size, 1
  // degree (`theta` its angle step). More than kMaxHoughSegments: false and
  // hough_overflowed() (run again without it; the CPU's Hough takes the edges).
  bool run_probabilistic(const uint8_t* gray, int stride, int width, int height, const FrameEdgesParams& params,
                         const cuda_ops::HoughPGrid& grid, double theta, std::vector<cuda_ops::HoughPSegment>& lines,
                         std::vector<cuda_ops::RefinedSegment>& refined, std::string& error,
                         const uint8_t* device_gray = nullptr);
  // run_probabilistic in two halves: launch_probabilistic queues it all,
  // the first copies back too, and waits for nothing (a device gray must
  // stay as it is until collected; a host one is copied before this
  // returns); collect_probabilistic fills the `lines` and `refined` given to
  // the launch (they must stay), waiting only if the copies have not landed
  // (a later wait on the stream landed them: none), and a second time past
  // 256 segments. The same answers and failures as run_probabilistic.
  bool launch_probabilistic(const uint8_t* gray, int stride, int width, int height, const FrameEdgesParams& params,
                            const cuda_ops::HoughPGrid& grid, double theta,
                            std::vector<cuda_ops::HoughPSegment>& lines,
                            std::vector<cuda_ops::RefinedSegment>& refined, std::string& error,
                            const uint8_t* device_gray = nullptr);
  bool collect_probabilistic(std::string& error);
  // A launch nobody asked for let go: its first copies landed (a wait only
  // if they have not), nothing more copied, `lines` and `refined` emptied.
  void drop_probabilistic();
  // A launch_probabilistic not collected yet.
  bool probabilistic_pending() const { return pending_lines_ != nullptr; }
  // The probabilistic Hough by a block a batch of pixels at once (true:
  // houghp_lines_batched) or by one warp a pixel at a time (false, the
  // default, the ring patches' kernel): the same segments (grid-tested). The
  // batched one becomes the default once a GPU run has checked it and timed
  // both (bench-cuda-segments).
  void use_batched_hough(bool batched) { batched_hough_ = batched; }
  // After a run with a Hough that failed: more lines or segments than the
  // device keeps (run again without the Hough; the CPU's takes the edges).
  bool hough_overflowed() const { return hough_overflowed_; }
  // The edges' size for a frame.
  static void edges_size(int width, int height, int factor, int& out_width, int& out_height);

 private:
  struct DeviceState;
  bool ensure_state(std::string& error);
  // The edges queued on the stream (not waited for): the scaled size in w, h.
  bool queue_edges(const uint8_t* gray, int stride, int width, int height, const FrameEdgesParams& params,
                   const uint8_t* device_gray, int& w, int& h, std::string& error);
  std::unique_ptr<DeviceState> state_;
  void* shared_stream_ = nullptr;  // use_stream's
  int region_width_ = 0, region_height_ = 0;
  bool hough_overflowed_ = false;
  bool batched_hough_ = false;
  // launch_probabilistic's destinations, until collected.
  std::vector<cuda_ops::HoughPSegment>* pending_lines_ = nullptr;
  std::vector<cuda_ops::RefinedSegment>* pending_refined_ = nullptr;
};

}  // namespace vg::cuda
