// One thread's work for the segment finder's frame gate on the GPU
// (vg::ink_extent: the longest side of the bounding box of any 8-connected
// ink region, measured on the mask pooled into 4 x 4 cells): a cell is ink
// when any of its pixels is (one thread a cell), the cells are labelled by
// label_ops.h's union-find (ink, 8-connected), each region's box grows by
// atomic min and max (one thread a cell), and each region's extent in
// pixels, cut at the frame's edge, goes into the answer by an atomic max
// (one thread a root).
//
// For the device and the host: tests/cuda/test_extent_grid.cpp runs these
// over whole masks on the CPU against vg::ink_extent.
#pragma once

#include <cstdint>

#include "label_ops.h"

namespace vg::cuda_ops {

constexpr int kExtentCell = 4;

VG_HD inline int extent_cells(int pixels) { return (pixels + kExtentCell - 1) / kExtentCell; }

// Cell (cx, cy) of a mask (rows `stride` bytes apart): 1 when any of its
// pixels inside the frame is ink (nonzero).
VG_HD inline uint8_t extent_cell(const uint8_t* mask, int stride, int width, int height, int cx, int cy) {
  const int x0 = cx * kExtentCell, y0 = cy * kExtentCell;
  const int x1 = x0 + kExtentCell < width ? x0 + kExtentCell : width;
  const int y1 = y0 + kExtentCell < height ? y0 + kExtentCell : height;
  for (int y = y0; y < y1; ++y)
    for (int x = x0; x < x1; ++x)
      if (mask[static_cast<long>(y) * stride + x]) return 1;
  return 0;
}

// A region's box in cells: [0] min x, [1] min y, [2] max x, [3] max y
// (inclusive), grown by each of its cells.
struct ExtentBox {
  int x0, y0, x1, y1;
};
VG_HD inline void extent_box_reset(ExtentBox& b) {
  b.x0 = b.y0 = 1 << 30;
  b.x1 = b.y1 = -1;
}

// A region's extent in px: its cells' span, cut at the frame's edge.
VG_HD inline int region_extent(const ExtentBox& b, int width, int height) {
  const int right = (b.x1 + 1) * kExtentCell < width ? (b.x1 + 1) * kExtentCell : width;
  const int bottom = (b.y1 + 1) * kExtentCell < height ? (b.y1 + 1) * kExtentCell : height;
  const int w = right - b.x0 * kExtentCell, h = bottom - b.y0 * kExtentCell;
  return w > h ? w : h;
}

}  // namespace vg::cuda_ops
