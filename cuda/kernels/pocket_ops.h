// One thread's work for the small-ring search's kernels (pocket_kernels.cu),
// for the device and the host: the fine mask (the frame darker than its
// local mean by the offset), the offset from the sampled |pixel - mean|
// histogram, the paper components' boxes, and the pocket test, all as
// vg::EllipseFinder::small_ring_pockets makes them; the paper is labelled
// with label_ops.h (4-connected background). The grid tests
// (tests/cuda/test_pockets_grid.cpp) run them on the CPU against it.
#pragma once

#include <cmath>
#include <cstdint>

#include "label_ops.h"

namespace vg::cuda_ops {

// Ink of the fine mask: darker than the local mean by `offset` (8-bit
// saturating: where the mean is below the offset nothing is darker).
VG_HD inline uint8_t fine_dark_at(uint8_t gray, uint8_t mean, int offset) {
  const int t = mean - offset;
  return gray < (t > 0 ? t : 0) ? 255 : 0;
}

// The fine mask as the pockets see it (vg::EllipseFinder's bridged_bits):
// ink, or a darkish pixel (below the local mean plus the offset, 8-bit
// saturating) with ink on both sides of it a pixel away, along the row, the
// column or a diagonal; off the frame is paper. One thread a pixel, reading
// its 3x3 neighbourhood of `gray` and `mean` (width x height, row-major).
VG_HD inline uint8_t fine_bridged_at(const uint8_t* gray, const uint8_t* mean, int width, int height, int x, int y,
                                     int offset) {
  auto ink = [&](int xx, int yy) {
    if (xx < 0 || yy < 0 || xx >= width || yy >= height) return false;
    const long i = static_cast<long>(yy) * width + xx;
    return fine_dark_at(gray[i], mean[i], offset) != 0;
  };
  if (ink(x, y)) return 255;
  const long i = static_cast<long>(y) * width + x;
  const int up = mean[i] + offset;
  if (!(gray[i] < (up < 255 ? up : 255))) return 0;
  const bool across = (ink(x - 1, y) && ink(x + 1, y)) || (ink(x, y - 1) && ink(x, y + 1)) ||
                      (ink(x - 1, y - 1) && ink(x + 1, y + 1)) || (ink(x + 1, y - 1) && ink(x - 1, y + 1));
  return across ? 255 : 0;
}

// The dark spots' grid (vg::dark_spots, vg::kSpotStep): the local mean
// every fourth pixel of every fourth row, from the second; one thread a cell.
constexpr int kSpotStep = 4;
VG_HD inline int spot_grid_width(int width) { return width / kSpotStep; }
VG_HD inline int spot_grid_height(int height) { return height / kSpotStep; }
VG_HD inline uint8_t spot_grid_at(const uint8_t* mean, int width, int gx, int gy) {
  return mean[static_cast<long>(kSpotStep * gy + kSpotStep / 2) * width + kSpotStep * gx + kSpotStep / 2];
}

// The sample grid of the offset's histogram: every fourth pixel of every fourth row.
constexpr int kPocketSampleStep = 4;
VG_HD inline int pocket_sample_count(int width, int height) {
  return ((height + kPocketSampleStep - 1) / kPocketSampleStep) * ((width + kPocketSampleStep - 1) / kPocketSampleStep);
}

// The offset from the histogram: `min_offset` or `factor` times the median
// deviation, rounded up, at most 255 (EllipseFinder::small_ring_offset).
VG_HD inline int pocket_offset(const unsigned int* hist, int samples, double min_offset, double factor) {
  int median = 0;
  for (int acc = 0; median < 255 && (acc += static_cast<int>(hist[median])) * 2 < samples;) ++median;
  const double v = ceil(min_offset > factor * median ? min_offset : factor * median);
  return v > 255 ? 255 : static_cast<int>(v);
}

// A paper component's box and area, by atomic min/max/add per root.
struct PocketBox {
  int min_x, min_y, max_x, max_y, area, touches_edge;
};
VG_HD inline PocketBox empty_pocket_box() { return {1 << 30, 1 << 30, -1, -1, 0, 0}; }

// A component whose first pixel (its root) lies on the top row or the left
// column touches the frame's edge: no pocket, so its pixels need no box.
// The open ground is such a component, and most of the frame: this spares
// the atomics that would all hit its one box.
VG_HD inline bool may_be_pocket(int root, int width) { return root >= width && root % width != 0; }

// Whether a component is a pocket: off the frame's edge, both sides of its
// box in [min_side, max_side], sides within 4:1, filling 25-85% of the box
// (vg::enclosed_pockets).
VG_HD inline bool is_pocket(const PocketBox& b, int min_side, int max_side) {
  if (b.touches_edge || b.area <= 0) return false;
  const int bw = b.max_x - b.min_x + 1, bh = b.max_y - b.min_y + 1;
  if (bw < min_side || bh < min_side || bw > max_side || bh > max_side) return false;
  if ((bw > bh ? bw : bh) > 4 * (bw < bh ? bw : bh)) return false;
  const float fill = static_cast<float>(b.area) / static_cast<float>(bw * bh);
  return fill >= 0.25f && fill <= 0.85f;
}

}  // namespace vg::cuda_ops
