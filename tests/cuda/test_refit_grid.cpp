// A tracked frame's ring refit as the device walks its rays
// (cuda/kernels/refit_ops.h), on the CPU, against
// vg::EllipseFinder::refit_walk: every ray's edge points to the bit, on
// rendered pads' masks with the prediction off by up to a tenth of the
// radius (a quarter for a few), rescaled and turned, and cut by the
// frame's edge; and the ring fitted through the device's points is
// vg::EllipseFinder::refit's.
#include "kernels/refit_ops.h"
#include "ring_chain.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <random>
#include <string>
#include <vector>

namespace ops = vg::cuda_ops;

namespace {

vg::media::SceneParams pad(uint32_t seed) {
  vg::media::SceneParams p;
  p.pattern = seed % 2 ? vg::Pattern::Triangles : vg::Pattern::Cross;
  p.diameter_px = 40.f + 30.f * float(seed % 8);
  // Some near the frame's edge: their rays run off it.
  p.center = seed % 4 == 3 ? cv::Point2f(0.45f * p.diameter_px, 240.f) : cv::Point2f(320.f + 3.3f * float(seed), 241.7f);
  p.rotation_deg = 37.f * float(seed);
  p.tilt_deg = 8.f * float(seed % 6);
  p.noise_sigma = 3.f;
  p.seed = seed;
  return p;
}

}  // namespace

TEST(CudaRefitGrid, RayWalksAndTheRefitAreTheCpus) {
  const vg::EllipseFinder finder;
  std::mt19937 rng(17);
  std::uniform_real_distribution<float> u(-1.f, 1.f);
  int walks = 0, outer = 0, inner = 0, missed = 0, refitted = 0, refused = 0;
  for (uint32_t seed = 1; seed <= 16; ++seed) {
    const ringtest::Binarized f = ringtest::binarized(pad(seed));
    const cv::Mat mask = f.mask.isContinuous() ? f.mask : f.mask.clone();
    const std::vector<vg::Ellipse> rings = finder.run(mask);
    const vg::Ellipse* ring = ringtest::nearest(rings, pad(seed).center);
    ASSERT_NE(ring, nullptr) << "seed " << seed;
    for (int trial = 0; trial < 12; ++trial) {
      // The tracker's prediction: off, larger or smaller, turned; a few
      // far off (refused).
      vg::Ellipse predicted = *ring;
      const float r = ring->mean_radius(), wide = trial < 9 ? 1.f : 2.5f;
      predicted.center += cv::Point2f(0.08f * wide * r * u(rng), 0.08f * wide * r * u(rng));
      const float scale = 1.f + 0.1f * wide * u(rng);
      predicted.axes = {ring->axes.width * scale, ring->axes.height * scale};
      predicted.angle_deg += 10.f * wide * u(rng);
      const auto rays = vg::EllipseFinder::refit_rays(predicted);
      ASSERT_EQ(rays.size(), size_t(vg::EllipseFinder::kRefitRays));
      std::vector<vg::EllipseFinder::RefitHit> hits;
      const std::string where = "seed " + std::to_string(seed) + " trial " + std::to_string(trial);
      for (size_t k = 0; k < rays.size(); ++k) {
        const auto want = vg::EllipseFinder::refit_walk(mask, predicted.center, rays[k]);
        const ops::RefitHitOut got = ops::refit_walk_at(mask.data, int(mask.step), mask.cols, mask.rows,
                                                        predicted.center.x, predicted.center.y,
                                                        {rays[k].dir.x, rays[k].dir.y, rays[k].reach});
        ASSERT_EQ(want.outer, got.outer == 1) << where << " ray " << k;
        ASSERT_EQ(want.inner, got.inner == 1) << where << " ray " << k;
        if (want.outer) {
          EXPECT_EQ(want.outer_at, cv::Point2f(got.ox, got.oy)) << where << " ray " << k;
        }
        if (want.inner) {
          EXPECT_EQ(want.inner_at, cv::Point2f(got.ix, got.iy)) << where << " ray " << k;
        }
        vg::EllipseFinder::RefitHit h;
        h.outer = got.outer == 1;
        h.inner = got.inner == 1;
        h.outer_at = {got.ox, got.oy};
        h.inner_at = {got.ix, got.iy};
        hits.push_back(h);
        ++walks;
        outer += want.outer;
        inner += want.inner;
        missed += !want.outer;
      }
      const auto cpu = finder.refit(mask, predicted), dev = finder.refit_from_hits(predicted, hits);
      ASSERT_EQ(cpu.has_value(), dev.has_value()) << where;
      if (!cpu) {
        ++refused;
        continue;
      }
      ++refitted;
      EXPECT_EQ(cpu->center, dev->center) << where;
      EXPECT_EQ(cpu->axes, dev->axes) << where;
      EXPECT_EQ(cpu->angle_deg, dev->angle_deg) << where;
      EXPECT_EQ(cpu->inner_radius, dev->inner_radius) << where;
    }
  }
  std::printf("walks %d: outer %d, inner %d, missed %d; refitted %d, refused %d\n", walks, outer, inner, missed,
              refitted, refused);
  // Every path of the walk taken many times, and both answers of the fit.
  EXPECT_GT(outer, 5000);
  EXPECT_GT(inner, 4000);
  EXPECT_GT(missed, 300);
  EXPECT_GT(refitted, 100);
  EXPECT_GT(refused, 5);
}
