#include "cuda_edges.h"

#include <cmath>
#include <cstring>

#include "device_buffer.cuh"
#include "kernels/edge_kernels.cuh"
#include "kernels/hough_kernels.cuh"
#include "kernels/houghp_kernels.cuh"
#include "kernels/refine_kernels.cuh"

#include <algorithm>

namespace vg::cuda {

namespace {
constexpr int kMaxPeaks = 4096;  // Hough lines a frame the device keeps
}

struct CudaFrameEdges::DeviceState {
  StreamHandle stream;  // its own, or its element's (use_stream)
  DeviceBuffer frame, small, rows, blurred, dx, dy, hist, thresholds, map, edges, region;
  DeviceBuffer hough_table, acc, peaks, peak_count, owner, segments, segment_count;  // the Hough by peaks
  DeviceBuffer refined;  // its segments refined on the gradients
  bool table_up = false;
  // The probabilistic Hough (cv::HoughLinesP's): its table (for table_angles
  // angles of table_theta), scratch and answers.
  DeviceBuffer houghp_table, houghp_mask, houghp_points, houghp_acc, houghp_out, houghp_count;
  DeviceBuffer houghp_order, houghp_cells, houghp_votes;  // the batched transform's
  int table_angles = 0;
  double table_theta = 0;
  std::vector<cuda_kernels::KeyedSegment> keyed;
  std::vector<cuda_ops::RefinedSegment> keyed_refined;  // keyed's, slot for slot
  HostBuffer back;  // the copies back, page-locked
  HostBuffer region_staging;              // the region of interest on its way up
  cudaEvent_t region_copied = nullptr;    // after its last copy up
  DeviceState() = default;
  DeviceState(const DeviceState&) = delete;
  DeviceState& operator=(const DeviceState&) = delete;
  ~DeviceState() {
    if (region_copied) cudaEventDestroy(region_copied);
  }
  // launch_probabilistic's copies back (its own block: run's may come between).
  HostBuffer pback;
  Downloads pdown{pback};
  int found = 0;
};

CudaFrameEdges::CudaFrameEdges() = default;
CudaFrameEdges::~CudaFrameEdges() = default;

void CudaFrameEdges::edges_size(int width, int height, int factor, int& out_width, int& out_height) {
  // cv::resize's rounding of the size (the finder's downscale_area).
  out_width = factor > 1 ? static_cast<int>(std::lrint(width / static_cast<double>(factor))) : width;
  out_height = factor > 1 ? static_cast<int>(std::lrint(height / static_cast<double>(factor))) : height;
}

bool CudaFrameEdges::ensure_state(std::string& error) { return start_state(state_, shared_stream_, "vgsegmentfinder", error); }

bool CudaFrameEdges::set_region(const uint8_t* region, int width, int height, std::string& error) {
  if (!ensure_state(error)) return false;
  region_width_ = region_height_ = 0;
  if (!region) return true;
  DeviceState& s = *state_;
  const size_t bytes = static_cast<size_t>(width) * height;
  // Queued on the stream, after the earlier frames' reads of the last
  // region (a tracked frame's changes every frame): through page-locked
  // memory, which the host rewrites only once the last copy from it is done.
  cudaError_t err = cudaSuccess;
  if (s.region_copied) {
    err = cudaEventQuery(s.region_copied);
    if (err == cudaErrorNotReady) {
      (void)cudaGetLastError();
      count_host_wait();
      err = cudaEventSynchronize(s.region_copied);
    }
  } else {
    count_device_allocation();
    err = cudaEventCreateWithFlags(&s.region_copied, cudaEventDisableTiming);
  }
  if (err == cudaSuccess && s.region.bytes < bytes) err = cudaStreamSynchronize(s.stream);  // its readers done
  if (err == cudaSuccess) err = s.region.reserve(bytes);
  if (err == cudaSuccess) err = s.region_staging.reserve(bytes);
  if (err == cudaSuccess) {
    std::memcpy(s.region_staging.ptr, region, bytes);
    err = cudaMemcpyAsync(s.region.ptr, s.region_staging.ptr, bytes, cudaMemcpyHostToDevice, s.stream);
  }
  if (err == cudaSuccess) err = cudaEventRecord(s.region_copied, s.stream);
  if (err != cudaSuccess) {
    (void)cudaGetLastError();
    error = cuda_error("the region of interest's upload", err);
    return false;
  }
  region_width_ = width;
  region_height_ = height;
  return true;
}

bool CudaFrameEdges::queue_edges(const uint8_t* gray, int stride, int width, int height,
                                 const FrameEdgesParams& params, const uint8_t* device_gray, int& w, int& h,
                                 std::string& error) {
  if (!gray || width <= 0 || height <= 0 || params.factor < 1) {
    error = "empty frame";
    return false;
  }
  if (!ensure_state(error)) return false;
  DeviceState& s = *state_;
  edges_size(width, height, params.factor, w, h);
  if (params.factor > 1 && (w * params.factor > width || h * params.factor > height)) {
    error = "frame of " + std::to_string(width) + "x" + std::to_string(height) + " is not a whole " +
            std::to_string(params.factor) + " times the edges' size";
    return false;
  }
  const bool region = region_width_ > 0;
  if (region && (region_width_ != w || region_height_ != h)) {
    error = "the region of interest is for edges of another size";
    return false;
  }
  const size_t frame_bytes = static_cast<size_t>(width) * height, small = static_cast<size_t>(w) * h;
  if (!reserve_all({std::pair{&s.frame, device_gray ? 0 : frame_bytes}, std::pair{&s.small, small}, std::pair{&s.rows, small * sizeof(int)},
        std::pair{&s.blurred, small}, std::pair{&s.dx, small * sizeof(int16_t)}, std::pair{&s.dy, small * sizeof(int16_t)},
        std::pair{&s.hist, cuda_ops::kMagnitudeBins * sizeof(unsigned int)}, std::pair{&s.thresholds, 2 * sizeof(int)},
        std::pair{&s.map, small}, std::pair{&s.edges, small}}, error)) return false;
  const uint8_t* frame = device_frame(device_gray, gray, stride, width, height, s.frame, s.stream);
  const uint8_t* scaled = frame;
  if (params.factor > 1) {
    cuda_kernels::launch_area_downscale(frame, width, params.factor, s.small.as<uint8_t>(), w, h,
                                        s.stream);
    scaled = s.small.as<uint8_t>();
  }
  cuda_kernels::launch_gauss5(scaled, s.rows.as<int>(), s.blurred.as<uint8_t>(), w, h, s.stream);
  cudaMemsetAsync(s.hist.ptr, 0, cuda_ops::kMagnitudeBins * sizeof(unsigned int), s.stream);
  cuda_kernels::launch_sobel_histogram(s.blurred.as<uint8_t>(), w, h, s.dx.as<int16_t>(), s.dy.as<int16_t>(),
                                       s.hist.as<unsigned int>(), s.stream);
  cuda_kernels::launch_canny_thresholds(s.hist.as<unsigned int>(), w * h, params.canny_low, params.canny_high,
                                        params.frame_min_edge, s.thresholds.as<int>(), s.stream);
  cuda_kernels::launch_canny(s.dx.as<int16_t>(), s.dy.as<int16_t>(), w, h, s.thresholds.as<int>(), s.map.as<uint8_t>(),
                             region ? s.region.as<uint8_t>() : nullptr, s.edges.as<uint8_t>(), s.stream);
  return true;
}

bool CudaFrameEdges::run_probabilistic(const uint8_t* gray, int stride, int width, int height,
                                       const FrameEdgesParams& params, const cuda_ops::HoughPGrid& grid, double theta,
                                       std::vector<cuda_ops::HoughPSegment>& lines,
                                       std::vector<cuda_ops::RefinedSegment>& refined, std::string& error,
                                       const uint8_t* device_gray) {
  return launch_probabilistic(gray, stride, width, height, params, grid, theta, lines, refined, error, device_gray) &&
         collect_probabilistic(error);
}

namespace {
constexpr int kFirstSegments = 256;  // the segments in the first copy back (a close pad gives a few dozen)
}

bool CudaFrameEdges::launch_probabilistic(const uint8_t* gray, int stride, int width, int height,
                                          const FrameEdgesParams& params, const cuda_ops::HoughPGrid& grid,
                                          double theta, std::vector<cuda_ops::HoughPSegment>& lines,
                                          std::vector<cuda_ops::RefinedSegment>& refined, std::string& error,
                                          const uint8_t* device_gray) {
  drop_probabilistic();  // an earlier launch nobody collected: landed by now, or waited for
  lines.clear();
  refined.clear();
  hough_overflowed_ = false;
  int w, h;
  if (!queue_edges(gray, stride, width, height, params, device_gray, w, h, error)) return false;
  DeviceState& s = *state_;
  if (grid.width != w || grid.height != h) {
    error = "the Hough's grid is not the edges' size";
    cudaStreamSynchronize(s.stream);  // nothing left running on buffers the next call reuses
    return false;
  }
  constexpr int kCapacity = cuda_ops::kMaxHoughSegments;
  const size_t small = static_cast<size_t>(w) * h;
  if (!reserve_all({std::pair{&s.houghp_table, sizeof(float) * 2 * static_cast<size_t>(grid.numangle)},
                    std::pair{&s.houghp_mask, small}, std::pair{&s.houghp_points, small * sizeof(int)},
                    std::pair{&s.houghp_acc, sizeof(int) * static_cast<size_t>(cuda_ops::houghp_cells(grid))},
                    std::pair{&s.houghp_out, sizeof(cuda_ops::HoughPSegment) * kCapacity},
                    std::pair{&s.houghp_count, sizeof(int)},
                    std::pair{&s.refined, sizeof(cuda_ops::RefinedSegment) * kCapacity}},
                   error)) {
    cudaStreamSynchronize(s.stream);
    return false;
  }
  const size_t batch_ints = static_cast<size_t>(cuda_ops::kHoughBatch) * static_cast<size_t>(grid.numangle);
  if (batched_hough_ &&
      !reserve_all({std::pair{&s.houghp_order, small * sizeof(int)}, std::pair{&s.houghp_cells, batch_ints * sizeof(int)},
                    std::pair{&s.houghp_votes, batch_ints * sizeof(int)}},
                   error)) {
    cudaStreamSynchronize(s.stream);
    return false;
  }
  if (s.table_angles != grid.numangle || s.table_theta != theta) {
    // Once a theta; waited for, as the legacy stream's copy may land after the kernels start.
    std::vector<float> table(2 * static_cast<size_t>(grid.numangle));
    cuda_ops::make_houghp_table(theta, grid.numangle, table.data());
    cudaError_t err = cudaMemcpy(s.houghp_table.ptr, table.data(), sizeof(float) * table.size(), cudaMemcpyHostToDevice);
    if (err == cudaSuccess) err = cudaStreamSynchronize(nullptr);
    if (err != cudaSuccess) {
      error = cuda_error("cudaMemcpy", err);
      cudaStreamSynchronize(s.stream);
      return false;
    }
    s.table_angles = grid.numangle;
    s.table_theta = theta;
  }
  const cuda_kernels::HoughPBuffers hb{s.houghp_table.as<float>(), s.houghp_mask.as<uint8_t>(),
                                       s.houghp_points.as<int>(), s.houghp_acc.as<int>(),
                                       s.houghp_out.as<cuda_ops::HoughPSegment>(), s.houghp_count.as<int>()};
  if (batched_hough_)
    cuda_kernels::launch_houghp_batched(s.edges.as<uint8_t>(), grid, kCapacity, hb,
                                        {s.houghp_order.as<int>(), s.houghp_cells.as<int>(), s.houghp_votes.as<int>()},
                                        s.stream);
  else
    cuda_kernels::launch_houghp(s.edges.as<uint8_t>(), 1, grid, kCapacity, hb, s.stream);
  cuda_kernels::launch_refine(s.dx.as<int16_t>(), s.dy.as<int16_t>(), w, h, 1,
                              s.houghp_out.as<cuda_ops::HoughPSegment>(), s.houghp_count.as<int>(), kCapacity,
                              s.refined.as<cuda_ops::RefinedSegment>(), s.stream);
  // The count and the first segments with their refinements queued back.
  s.found = 0;
  lines.resize(kFirstSegments);
  refined.resize(kFirstSegments);
  s.pdown.add(&s.found, s.houghp_count.ptr, sizeof(int));
  s.pdown.add(lines.data(), s.houghp_out.ptr, sizeof(cuda_ops::HoughPSegment) * kFirstSegments);
  s.pdown.add(refined.data(), s.refined.ptr, sizeof(cuda_ops::RefinedSegment) * kFirstSegments);
  if (!s.pdown.queue(s.stream, "frame edge and probabilistic Hough kernels", error)) {
    s.pdown.forget_dropped();  // said by this launch's answer
    lines.clear();
    refined.clear();
    return false;
  }
  pending_lines_ = &lines;
  pending_refined_ = &refined;
  return true;
}

void CudaFrameEdges::drop_probabilistic() {
  if (!pending_lines_) return;
  std::string ignored;
  state_->pdown.deliver(state_->stream, "frame edge and probabilistic Hough kernels", ignored);
  pending_lines_->clear();
  pending_refined_->clear();
  pending_lines_ = nullptr;
  pending_refined_ = nullptr;
  hough_overflowed_ = false;  // of no run anyone asked for
}


bool CudaFrameEdges::collect_probabilistic(std::string& error) {
  if (!pending_lines_) {
    error = "no probabilistic Hough launched";
    return false;
  }
  std::vector<cuda_ops::HoughPSegment>& lines = *pending_lines_;
  std::vector<cuda_ops::RefinedSegment>& refined = *pending_refined_;
  pending_lines_ = nullptr;
  pending_refined_ = nullptr;
  DeviceState& s = *state_;
  if (!s.pdown.deliver(s.stream, "frame edge and probabilistic Hough kernels", error)) {
    lines.clear();
    refined.clear();
    return false;
  }
  constexpr int kCapacity = cuda_ops::kMaxHoughSegments;
  const int found = s.found;
  if (found > kCapacity) {
    hough_overflowed_ = true;
    lines.clear();
    refined.clear();
    error = "more than " + std::to_string(kCapacity) + " Hough segments, more than the device keeps";
    return false;
  }
  lines.resize(static_cast<size_t>(found));
  refined.resize(static_cast<size_t>(found));
  if (found > kFirstSegments) {
    const size_t rest = static_cast<size_t>(found - kFirstSegments);
    s.pdown.add(lines.data() + kFirstSegments, s.houghp_out.as<cuda_ops::HoughPSegment>() + kFirstSegments,
                sizeof(cuda_ops::HoughPSegment) * rest);
    s.pdown.add(refined.data() + kFirstSegments, s.refined.as<cuda_ops::RefinedSegment>() + kFirstSegments,
                sizeof(cuda_ops::RefinedSegment) * rest);
    if (!s.pdown.wait(s.stream, "Hough download", error)) {
      lines.clear();
      refined.clear();
      return false;
    }
  }
  return true;
}

bool CudaFrameEdges::run(const uint8_t* gray, int stride, int width, int height, const FrameEdgesParams& params,
                         int16_t* dx, int16_t* dy, uint8_t* edges, std::string& error,
                         const uint8_t* device_gray, const cuda_ops::HoughGrid* hough,
                         std::vector<cuda_ops::HoughSegment>* lines, std::vector<cuda_ops::RefinedSegment>* refined) {
  drop_probabilistic();  // its copies aim at vectors this run may refill
  if (lines) lines->clear();
  if (refined) refined->clear();
  hough_overflowed_ = false;
  int w, h;
  if (!queue_edges(gray, stride, width, height, params, device_gray, w, h, error)) return false;
  DeviceState& s = *state_;
  const size_t small = static_cast<size_t>(w) * h;
  Downloads down(s.back);
  if (dx) down.add(dx, s.dx.ptr, small * sizeof(int16_t));
  if (dy) down.add(dy, s.dy.ptr, small * sizeof(int16_t));
  if (edges) down.add(edges, s.edges.ptr, small);
  int found = 0;
  if (hough && lines) {
    if (hough->width != w || hough->height != h) {
      error = "the Hough's grid is not the edges' size";
      cudaStreamSynchronize(s.stream);  // nothing left running on buffers the next call reuses
      return false;
    }
    if (!reserve_all({std::pair{&s.hough_table, sizeof(float) * 2 * cuda_ops::kHoughAngles},
                      std::pair{&s.acc, sizeof(int) * static_cast<size_t>(cuda_ops::kHoughAngles) * hough->numrho},
                      std::pair{&s.peaks, sizeof(int) * kMaxPeaks}, std::pair{&s.peak_count, sizeof(int)},
                      std::pair{&s.owner, sizeof(unsigned long long) * small},
                      std::pair{&s.segments, sizeof(cuda_kernels::KeyedSegment) * cuda_ops::kMaxHoughSegments},
                      std::pair{&s.segment_count, sizeof(int)},
                      std::pair{&s.refined, refined ? sizeof(cuda_ops::RefinedSegment) * cuda_ops::kMaxHoughSegments : 0}},
                     error)) {
      cudaStreamSynchronize(s.stream);  // nothing left running on buffers the next call reuses
      return false;
    }
    if (!s.table_up) {  // once; waited for, as the legacy stream's copy may land after the kernels start
      float table[2 * cuda_ops::kHoughAngles];
      cuda_ops::make_hough_table(table);
      cudaError_t err = cudaMemcpy(s.hough_table.ptr, table, sizeof(table), cudaMemcpyHostToDevice);
      if (err == cudaSuccess) err = cudaStreamSynchronize(nullptr);
      if (err != cudaSuccess) {
        error = cuda_error("cudaMemcpy", err);
        cudaStreamSynchronize(s.stream);
        return false;
      }
      s.table_up = true;
    }
    cuda_kernels::launch_hough(s.edges.as<uint8_t>(), s.hough_table.as<float>(), *hough, s.acc.as<int>(),
                               s.peaks.as<int>(), kMaxPeaks, s.peak_count.as<int>(), s.owner.as<unsigned long long>(),
                               s.segments.as<cuda_kernels::KeyedSegment>(), cuda_ops::kMaxHoughSegments,
                               s.segment_count.as<int>(), s.stream);
    if (refined)
      cuda_kernels::launch_refine_keyed(s.dx.as<int16_t>(), s.dy.as<int16_t>(), w, h,
                                        s.segments.as<cuda_kernels::KeyedSegment>(), s.segment_count.as<int>(),
                                        cuda_ops::kMaxHoughSegments, s.refined.as<cuda_ops::RefinedSegment>(), s.stream);
    constexpr int kFirstSegments = 256;  // in the first copy back; the rest after
    s.keyed.resize(kFirstSegments);
    s.keyed_refined.resize(refined ? kFirstSegments : 0);
    int peaks_found = 0;
    down.add(&peaks_found, s.peak_count.ptr, sizeof(int));
    down.add(&found, s.segment_count.ptr, sizeof(int));
    down.add(s.keyed.data(), s.segments.ptr, sizeof(cuda_kernels::KeyedSegment) * kFirstSegments);
    if (refined) down.add(s.keyed_refined.data(), s.refined.ptr, sizeof(cuda_ops::RefinedSegment) * kFirstSegments);
    if (!down.wait(s.stream, "frame edge and Hough kernels", error)) return false;
    if (peaks_found > kMaxPeaks || found > cuda_ops::kMaxHoughSegments) {
      // More than the device keeps: the edges come down, and the CPU's Hough takes them.
      hough_overflowed_ = true;
      error = std::to_string(peaks_found) + " Hough lines and " + std::to_string(found) +
              " segments, more than the device keeps (" + std::to_string(kMaxPeaks) + ", " +
              std::to_string(cuda_ops::kMaxHoughSegments) + ")";
      return false;
    }
    s.keyed.resize(static_cast<size_t>(found));
    if (refined) s.keyed_refined.resize(static_cast<size_t>(found));
    if (found > kFirstSegments) {
      const size_t rest = static_cast<size_t>(found - kFirstSegments);
      down.add(s.keyed.data() + kFirstSegments, s.segments.as<cuda_kernels::KeyedSegment>() + kFirstSegments,
               sizeof(cuda_kernels::KeyedSegment) * rest);
      if (refined)
        down.add(s.keyed_refined.data() + kFirstSegments, s.refined.as<cuda_ops::RefinedSegment>() + kFirstSegments,
                 sizeof(cuda_ops::RefinedSegment) * rest);
      if (!down.wait(s.stream, "Hough download", error)) return false;
    }
    // The threads appended them in any order: their lines' cells and places
    // give the CPU's (a cell and place is one segment's alone).
    std::vector<int> order(static_cast<size_t>(found));
    for (int i = 0; i < found; ++i) order[static_cast<size_t>(i)] = i;
    std::sort(order.begin(), order.end(), [&](int i, int j) {
      const cuda_kernels::KeyedSegment &a = s.keyed[static_cast<size_t>(i)], &b = s.keyed[static_cast<size_t>(j)];
      return a.cell != b.cell ? a.cell < b.cell : a.run < b.run;
    });
    for (int i : order) {
      lines->push_back(s.keyed[static_cast<size_t>(i)].s);
      if (refined) refined->push_back(s.keyed_refined[static_cast<size_t>(i)]);
    }
    return true;
  }
  return down.wait(s.stream, "frame edge kernels", error);
}

void* CudaFrameEdges::stream(std::string& error) { return stage_stream(state_, shared_stream_, "vgsegmentfinder", error); }

void CudaFrameEdges::use_stream(void* stream) { share_stage_stream(state_, shared_stream_, stream); }

}  // namespace vg::cuda
