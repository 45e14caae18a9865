// One thread's work for the kernels of the segment finder's ring patches
// (patch_kernels.cu, run by cuda_patches.h), for the device and the host:
// each ring resampled into its patch as cv::warpAffine does it (INTER_LINEAR,
// WARP_INVERSE_MAP, BORDER_REPLICATE: OpenCV's fixed-point coordinates and
// its 15-bit bilinear table, lane_ops.h's), and the edges' dilation. The
// blur, the gradients, the thresholds and Canny are the frame search's
// (edge_ops.h), run on each patch: together vg::SegmentFinder::make_patch,
// to the bit (tests/cuda/test_patch_grid.cpp).
#pragma once

#include <cmath>
#include <cstdint>

#include "edge_ops.h"
#include "lane_ops.h"  // kInterTabSize, kRemapCoefBits, the bilinear table

namespace vg::cuda_ops {

// A ring's patch: the affine map from the patch to the frame (row-major 2x3,
// doubles, as SegmentFinder::RingPatch::to_image) and its disc's pixel count.
struct PatchPlan {
  double m[6];
  int disc_pixels;
};

VG_HD inline int round_to_int(double v) {  // cvRound (round half to even)
#ifdef __CUDA_ARCH__
  return __double2int_rn(v);
#else
  return static_cast<int>(std::lrint(v));
#endif
}

// The patch's pixel (x, y): cv::warpAffine's for an 8-bit gray frame.
VG_HD inline uint8_t warp_affine_at(const uint8_t* src, int stride, int width, int height, const double* m, int x,
                                    int y, const int32_t* table) {
  constexpr int kInterBits = 5, kAbBits = 10, kAbScale = 1 << kAbBits;
  constexpr int kRoundDelta = kAbScale / kInterTabSize / 2;
  const int adelta = round_to_int(m[0] * x * kAbScale), bdelta = round_to_int(m[3] * x * kAbScale);
  const int x0 = round_to_int((m[1] * y + m[2]) * kAbScale) + kRoundDelta;
  const int y0 = round_to_int((m[4] * y + m[5]) * kAbScale) + kRoundDelta;
  const int X = (x0 + adelta) >> (kAbBits - kInterBits), Y = (y0 + bdelta) >> (kAbBits - kInterBits);
  int sx = X >> kInterBits, sy = Y >> kInterBits;
  sx = sx < -32768 ? -32768 : (sx > 32767 ? 32767 : sx);  // the map's shorts
  sy = sy < -32768 ? -32768 : (sy > 32767 ? 32767 : sy);
  const int32_t* w = table + ((Y & (kInterTabSize - 1)) * kInterTabSize + (X & (kInterTabSize - 1))) * 4;
  auto clamp = [](int v, int n) { return v < 0 ? 0 : (v >= n ? n - 1 : v); };  // BORDER_REPLICATE
  const int xa = clamp(sx, width), xb = clamp(sx + 1, width), ya = clamp(sy, height), yb = clamp(sy + 1, height);
  const uint8_t* ra = src + static_cast<long>(ya) * stride;
  const uint8_t* rb = src + static_cast<long>(yb) * stride;
  const int sum = ra[xa] * w[0] + ra[xb] * w[1] + rb[xa] * w[2] + rb[xb] * w[3];
  const int v = (sum + (1 << (kRemapCoefBits - 1))) >> kRemapCoefBits;
  return static_cast<uint8_t>(v < 0 ? 0 : (v > 255 ? 255 : v));
}

// The edge image at (x, y): Canny's edge inside the disc, 255 or 0.
VG_HD inline uint8_t patch_edge_at(const uint8_t* map, const uint8_t* disc, long i) {
  return map[i] == kCannyEdge && disc[i] ? 255 : 0;
}

// cv::dilate with the 3x3 square, once (outside the image counts as nothing).
VG_HD inline uint8_t dilate3_at(const uint8_t* edges, int width, int height, int x, int y) {
  uint8_t v = 0;
  for (int dy = -1; dy <= 1; ++dy)
    for (int dx = -1; dx <= 1; ++dx) {
      const int xx = x + dx, yy = y + dy;
      if (xx >= 0 && yy >= 0 && xx < width && yy < height) {
        const uint8_t e = edges[static_cast<long>(yy) * width + xx];
        v = e > v ? e : v;
      }
    }
  return v;
}

}  // namespace vg::cuda_ops
