// The total least squares line of vg::geometry's fit_tls (geometry.cpp), for
// the device and the host, over points a caller walks: `each(f)` calls
// f(x, y) for every point, in the same order each time it is called (the
// mean, then the spread about it: the CPU's two passes, its sums in
// doubles). Shared by the line joiner's refits (line_ops.h) and the
// segments' refinement (refine_ops.h).
#pragma once

#include <cmath>

#include "label_ops.h"  // VG_HD

namespace vg::cuda_ops {

// False (the outputs untouched) with fewer than `min_points` points.
template <class Each>
VG_HD inline bool tls_fit(Each each, int min_points, float& px, float& py, float& dx, float& dy) {
  double mx = 0, my = 0;
  int n = 0;
  each([&](float x, float y) {
    mx += x, my += y;
    ++n;
  });
  if (n < min_points || n < 1) return false;
  mx /= static_cast<double>(n);
  my /= static_cast<double>(n);
  double cxx = 0, cxy = 0, cyy = 0;
  each([&](float x, float y) {
    const double u = x - mx, v = y - my;
    cxx += u * u, cxy += u * v, cyy += v * v;
  });
  const double angle = 0.5 * atan2(2 * cxy, cxx - cyy);
  px = static_cast<float>(mx);
  py = static_cast<float>(my);
  dx = static_cast<float>(cos(angle));
  dy = static_cast<float>(sin(angle));
  return true;
}

}  // namespace vg::cuda_ops
