#include "cuda_patches.h"

#include "device_buffer.cuh"
#include "kernels/houghp_kernels.cuh"
#include "kernels/outline_kernels.cuh"
#include "kernels/patch_kernels.cuh"
#include "kernels/refine_kernels.cuh"

#include <cstring>

namespace vg::cuda {

namespace ops = cuda_ops;

struct CudaRingPatches::DeviceState {
  StreamHandle stream;  // its own, or its element's (use_stream)
  DeviceBuffer frame, table, plans, discs, warped, rows, blurred, dx, dy, hist, thresholds, map, edges, thick;
  DeviceBuffer hough_table, hough_mask, hough_points, hough_acc, hough_out, hough_counts;
  DeviceBuffer ink, outline_img, outline_points, outline_polygon, outline_ranges, outline_stack, outline_out,
      outline_counts;
  DeviceBuffer refined_lines, refined_outlines;
  DeviceBuffer disc_table, disc_counts;  // a tracked frame's discs (TrackedPlan)
  int disc_table_side = 0;               // the table's patch side (0: none up)
  HostBuffer staging, back;
  Downloads down{back};
  bool table_up = false;
  double hough_theta = -1.0;  // the angle step hough_table holds
};

CudaRingPatches::CudaRingPatches() = default;
CudaRingPatches::~CudaRingPatches() = default;

bool CudaRingPatches::run(const uint8_t* gray, int stride, int width, int height, const uint8_t* device_gray,
                          const std::vector<ops::PatchPlan>& plans, const std::vector<uint8_t>& discs, int side,
                          const RingPatchParams& params, std::vector<uint8_t>& blurred, std::vector<int16_t>& dx,
                          std::vector<int16_t>& dy, std::vector<uint8_t>& edges, RingPatchLines* lines,
                          RingPatchOutlines* outlines, std::string& error, const TrackedPlan* tracked) {
  const size_t patches = tracked ? 1 : plans.size(), n = static_cast<size_t>(side) * static_cast<size_t>(side), all = patches * n;
  const bool device_hough = params.hough && lines;
  const bool device_outlines = params.outlines && outlines;
  if (outlines) {
    outlines->lines.resize(device_outlines ? patches * static_cast<size_t>(outlines->capacity) : 0);
    outlines->counts.assign(device_outlines ? patches : 0, 0);
  }
  const bool device_refine = refines_on_device(params, lines, outlines);
  blurred.resize(all);
  // Without the device's refinement the gradients always come back; with
  // it only for a patch that overflowed.
  dx.resize(device_refine ? 0 : all);
  dy.resize(device_refine ? 0 : all);
  edges.resize(params.hough ? all : 0);
  if (lines) {
    lines->lines.resize(device_hough ? patches * static_cast<size_t>(lines->capacity) : 0);
    lines->counts.assign(device_hough ? patches : 0, 0);
    lines->refined.resize(device_hough && device_refine ? lines->lines.size() : 0);
  }
  if (outlines) outlines->refined.resize(device_outlines && device_refine ? outlines->lines.size() : 0);
  if ((!tracked && discs.size() != all) || side <= 0) {
    error = "the discs are not the patches' size";
    return false;
  }
  const size_t table_discs = static_cast<size_t>(side / 2 + 1);  // radii 0 to half
  if (tracked && (!tracked->fit || !tracked->ready || !tracked->disc_table || !tracked->disc_counts ||
                  tracked->disc_table->size() != table_discs * n || tracked->disc_counts->size() != table_discs ||
                  tracked->params.half != side / 2)) {
    error = "the tracked patch's plan is not the patches' size";
    return false;
  }
  if (!device_gray && (!gray || width <= 0 || height <= 0)) {
    error = "empty frame";
    return false;
  }
  if (!start_state(state_, shared_stream_, "vgsegmentfinder", error)) return false;
  if (patches == 0) return true;
  DeviceState& s = *state_;
  const size_t frame_bytes = device_gray ? 0 : static_cast<size_t>(width) * height;
  const size_t plan_bytes = sizeof(ops::PatchPlan) * patches;
  if (!reserve_all({std::pair{&s.frame, frame_bytes}, std::pair{&s.table, sizeof(int32_t) * ops::kRemapTableEntries},
                    std::pair{&s.plans, plan_bytes}, std::pair{&s.discs, all}, std::pair{&s.warped, all},
                    std::pair{&s.rows, all * sizeof(int)}, std::pair{&s.blurred, all},
                    std::pair{&s.dx, all * sizeof(int16_t)}, std::pair{&s.dy, all * sizeof(int16_t)},
                    std::pair{&s.hist, patches * ops::kMagnitudeBins * sizeof(unsigned int)},
                    std::pair{&s.thresholds, patches * 2 * sizeof(int)}, std::pair{&s.map, all},
                    std::pair{&s.edges, all}, std::pair{&s.thick, all}}, error))
    return false;
  const ops::HoughPGrid grid = ops::houghp_grid(side, side, params.hough_theta, params.hough_threshold,
                                                params.min_length, params.max_gap);
  const size_t cells = static_cast<size_t>(ops::houghp_cells(grid));
  // A table buffer made anew holds no table.
  const void* table_before = s.hough_table.ptr;
  if (device_hough &&
      !reserve_all({std::pair{&s.hough_table, sizeof(float) * 2 * static_cast<size_t>(grid.numangle)},
                    std::pair{&s.hough_mask, all}, std::pair{&s.hough_points, all * sizeof(int)},
                    std::pair{&s.hough_acc, patches * cells * sizeof(int)},
                    std::pair{&s.hough_out, patches * static_cast<size_t>(device_hough ? lines->capacity : 0) * sizeof(ops::HoughPSegment)},
                    std::pair{&s.hough_counts, patches * sizeof(int)}},
                   error)) {
    s.hough_theta = -1.0;
    return false;
  }
  if (s.hough_table.ptr != table_before) s.hough_theta = -1.0;
  // A patch's outlines' points: two a pixel is room for any real patch (a
  // pixel can lie on up to four borders, a checkerboard's; a patch past the
  // room gets -1 and goes to the CPU).
  const size_t max_points = 2 * n, padded = static_cast<size_t>(side + 2) * static_cast<size_t>(side + 2);
  if (device_outlines &&
      !reserve_all({std::pair{&s.ink, all}, std::pair{&s.outline_img, patches * padded},
                    std::pair{&s.outline_points, patches * max_points * sizeof(ops::OutlinePoint)},
                    std::pair{&s.outline_polygon, patches * max_points * sizeof(ops::OutlinePoint)},
                    std::pair{&s.outline_ranges, patches * 2 * ops::kOutlineMaxContours * sizeof(int)},
                    std::pair{&s.outline_stack, patches * 2 * max_points * sizeof(int)},
                    std::pair{&s.outline_out, patches * static_cast<size_t>(outlines->capacity) * sizeof(ops::HoughPSegment)},
                    std::pair{&s.outline_counts, patches * sizeof(int)}},
                   error))
    return false;
  if (device_refine &&
      !reserve_all({std::pair{&s.refined_lines, (lines ? lines->refined.size() : 0) * sizeof(ops::RefinedSegment)},
                    std::pair{&s.refined_outlines,
                              (outlines ? outlines->refined.size() : 0) * sizeof(ops::RefinedSegment)}},
                   error))
    return false;
  if (cudaError_t err = s.staging.reserve(plan_bytes + all); err != cudaSuccess) {
    error = cuda_error("cudaMallocHost", err);
    return false;
  }
  if (!s.table_up) {  // once: the bilinear table
    std::vector<int32_t> table(ops::kRemapTableEntries);
    ops::make_bilinear_table(table.data());
    cudaError_t err = cudaMemcpy(s.table.ptr, table.data(), table.size() * sizeof(int32_t), cudaMemcpyHostToDevice);
    // A copy from pageable memory may return before its DMA lands, and the
    // kernels' non-blocking stream does not wait for the legacy one.
    if (err == cudaSuccess) err = cudaStreamSynchronize(nullptr);
    if (err != cudaSuccess) {
      error = cuda_error("cudaMemcpy", err);
      return false;
    }
    s.table_up = true;
  }
  if (tracked && s.disc_table_side != side) {  // once a patch size: the discs of every radius
    s.disc_table_side = 0;
    if (!reserve_all({std::pair{&s.disc_table, tracked->disc_table->size()},
                      std::pair{&s.disc_counts, table_discs * sizeof(int)}},
                     error))
      return false;
    cudaError_t err =
        cudaMemcpy(s.disc_table.ptr, tracked->disc_table->data(), tracked->disc_table->size(), cudaMemcpyHostToDevice);
    if (err == cudaSuccess)
      err = cudaMemcpy(s.disc_counts.ptr, tracked->disc_counts->data(), table_discs * sizeof(int),
                       cudaMemcpyHostToDevice);
    if (err == cudaSuccess) err = cudaStreamSynchronize(nullptr);  // as the bilinear table's
    if (err != cudaSuccess) {
      error = cuda_error("cudaMemcpy", err);
      return false;
    }
    s.disc_table_side = side;
  }
  if (device_hough && s.hough_theta != params.hough_theta) {  // once an angle step: Hough's table
    std::vector<float> table(2 * static_cast<size_t>(grid.numangle));
    ops::make_houghp_table(params.hough_theta, grid.numangle, table.data());
    cudaError_t err = cudaMemcpy(s.hough_table.ptr, table.data(), table.size() * sizeof(float), cudaMemcpyHostToDevice);
    if (err == cudaSuccess) err = cudaStreamSynchronize(nullptr);  // as the bilinear table's
    if (err != cudaSuccess) {
      error = cuda_error("cudaMemcpy", err);
      return false;
    }
    s.hough_theta = params.hough_theta;
  }
  if (tracked) {
    // The ring where the ellipse stage's refit left it: waited for on the device.
    if (cudaError_t err = cudaStreamWaitEvent(s.stream, static_cast<cudaEvent_t>(tracked->ready), 0);
        err != cudaSuccess) {
      (void)cudaGetLastError();
      error = cuda_error("cudaStreamWaitEvent", err);
      return false;
    }
    cuda_kernels::launch_tracked_plan(tracked->fit, tracked->params, side, s.disc_table.as<uint8_t>(),
                                      s.disc_counts.as<int>(), s.plans.as<ops::PatchPlan>(), s.discs.as<uint8_t>(),
                                      s.stream);
    if (tracked->plan_back) s.down.add(tracked->plan_back, s.plans.ptr, sizeof(ops::PatchPlan));
  } else {
    std::memcpy(s.staging.ptr, plans.data(), plan_bytes);
    std::memcpy(s.staging.as<char>() + plan_bytes, discs.data(), all);
    cudaMemcpyAsync(s.plans.ptr, s.staging.ptr, plan_bytes, cudaMemcpyHostToDevice, s.stream);
    cudaMemcpyAsync(s.discs.ptr, s.staging.as<char>() + plan_bytes, all, cudaMemcpyHostToDevice, s.stream);
  }
  const uint8_t* frame = device_frame(device_gray, gray, stride, width, height, s.frame, s.stream);
  if (params.hough) cudaMemsetAsync(s.hist.ptr, 0, patches * ops::kMagnitudeBins * sizeof(unsigned int), s.stream);
  const cuda_kernels::PatchBuffers b{s.plans.as<ops::PatchPlan>(), s.discs.as<uint8_t>(), s.table.as<int32_t>(),
                                     s.warped.as<uint8_t>(), s.rows.as<int>(), s.blurred.as<uint8_t>(),
                                     s.dx.as<int16_t>(), s.dy.as<int16_t>(), s.hist.as<unsigned int>(),
                                     s.thresholds.as<int>(), s.map.as<uint8_t>(), s.edges.as<uint8_t>(),
                                     s.thick.as<uint8_t>()};
  cuda_kernels::launch_ring_patches(frame, width, width, height, static_cast<int>(patches), side,
                                    params.canny_low, params.canny_high, params.hough, params.thicken, b, s.stream);
  const void* edge_ptr = params.thicken ? s.thick.ptr : s.edges.ptr;
  if (device_hough) {
    const cuda_kernels::HoughPBuffers hb{s.hough_table.as<float>(), s.hough_mask.as<uint8_t>(),
                                         s.hough_points.as<int>(),  s.hough_acc.as<int>(),
                                         s.hough_out.as<ops::HoughPSegment>(), s.hough_counts.as<int>()};
    cuda_kernels::launch_houghp(static_cast<const uint8_t*>(edge_ptr), static_cast<int>(patches), grid,
                                lines->capacity, hb, s.stream);
    s.down.add(lines->lines.data(), s.hough_out.ptr, lines->lines.size() * sizeof(ops::HoughPSegment));
    s.down.add(lines->counts.data(), s.hough_counts.ptr, patches * sizeof(int));
  }
  if (device_outlines) {
    const cuda_kernels::OutlineBuffers ob{s.ink.as<uint8_t>(),
                                          s.outline_img.as<int8_t>(),
                                          s.outline_points.as<ops::OutlinePoint>(),
                                          s.outline_polygon.as<ops::OutlinePoint>(),
                                          s.outline_ranges.as<int>(),
                                          s.outline_stack.as<int>(),
                                          s.outline_out.as<ops::HoughPSegment>(),
                                          s.outline_counts.as<int>()};
    cuda_kernels::launch_outlines(s.blurred.as<uint8_t>(), s.discs.as<uint8_t>(), static_cast<int>(patches), side,
                                  params.min_length, static_cast<int>(max_points), outlines->capacity, ob, s.stream);
    s.down.add(outlines->lines.data(), s.outline_out.ptr, outlines->lines.size() * sizeof(ops::HoughPSegment));
    s.down.add(outlines->counts.data(), s.outline_counts.ptr, patches * sizeof(int));
  } else if (params.outlines) {  // for the CPU's outlines (nothing else reads it)
    s.down.add(blurred.data(), s.blurred.ptr, all);
  }
  if (device_refine) {
    const int16_t* gx = s.dx.as<int16_t>();
    const int16_t* gy = s.dy.as<int16_t>();
    if (device_hough) {
      cuda_kernels::launch_refine(gx, gy, side, side, static_cast<int>(patches), s.hough_out.as<ops::HoughPSegment>(),
                                  s.hough_counts.as<int>(), lines->capacity, s.refined_lines.as<ops::RefinedSegment>(),
                                  s.stream);
      s.down.add(lines->refined.data(), s.refined_lines.ptr, lines->refined.size() * sizeof(ops::RefinedSegment));
    }
    if (device_outlines) {
      cuda_kernels::launch_refine(gx, gy, side, side, static_cast<int>(patches), s.outline_out.as<ops::HoughPSegment>(),
                                  s.outline_counts.as<int>(), outlines->capacity,
                                  s.refined_outlines.as<ops::RefinedSegment>(), s.stream);
      s.down.add(outlines->refined.data(), s.refined_outlines.ptr,
                 outlines->refined.size() * sizeof(ops::RefinedSegment));
    }
  } else {
    s.down.add(dx.data(), s.dx.ptr, all * sizeof(int16_t));
    s.down.add(dy.data(), s.dy.ptr, all * sizeof(int16_t));
  }
  if (params.hough && !device_hough) s.down.add(edges.data(), edge_ptr, all);
  if (tracked && tracked->before_wait && device_outlines && device_refine) {
    TrackedPatchOnDevice at;
    at.stream = s.stream;
    at.fit = tracked->fit;
    at.plan = s.plans.as<ops::PatchPlan>();
    at.outlines = s.refined_outlines.as<ops::RefinedSegment>();
    at.outline_count = s.outline_counts.as<int>();
    at.outline_capacity = outlines->capacity;
    if (device_hough) {
      at.lines = s.refined_lines.as<ops::RefinedSegment>();
      at.line_count = s.hough_counts.as<int>();
      at.line_capacity = lines->capacity;
    }
    at.gray = frame;
    at.width = width;
    at.height = height;
    tracked->before_wait(at);
  }
  if (!s.down.wait(s.stream, "ring patch kernels", error)) return false;
  // Rare: a patch with more lines, or outline points, than room. Its edges,
  // or its blurred patch, come back for the CPU.
  auto copy_back = [&](void* dst, const void* src, size_t bytes) {
    if (cudaError_t err = cudaMemcpy(dst, src, bytes, cudaMemcpyDeviceToHost); err != cudaSuccess) {
      error = cuda_error("cudaMemcpy", err);
      return false;
    }
    return true;
  };
  const bool lines_over = device_hough && lines->any_overflowed();
  const bool outlines_over = device_outlines && outlines->any_overflowed();
  if (lines_over && !copy_back(edges.data(), edge_ptr, all)) return false;
  if (outlines_over && !copy_back(blurred.data(), s.blurred.ptr, all)) return false;
  if (device_refine && (lines_over || outlines_over)) {  // the CPU refines the patches that overflowed
    dx.resize(all);
    dy.resize(all);
    if (!copy_back(dx.data(), s.dx.ptr, all * sizeof(int16_t)) || !copy_back(dy.data(), s.dy.ptr, all * sizeof(int16_t)))
      return false;
  }
  return true;
}

void* CudaRingPatches::stream(std::string& error) { return stage_stream(state_, shared_stream_, "vgsegmentfinder", error); }

void CudaRingPatches::use_stream(void* stream) { share_stage_stream(state_, shared_stream_, stream); }

}  // namespace vg::cuda
