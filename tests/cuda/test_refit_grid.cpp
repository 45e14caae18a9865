// A tracked frame's ring refit as the device walks its rays
// (cuda/kernels/refit_ops.h), on the CPU, against
// vg::EllipseFinder::refit_walk: every ray's edge points to the bit, on
// rendered pads' masks with the prediction off by up to a tenth of the
// radius (a quarter for a few), rescaled and turned, and cut by the
// frame's edge; and the ring fitted through the device's points is
// vg::EllipseFinder::refit's. The device's own fit through them
// (refit_fit_at) refuses and accepts the same rings and gives the same ring
// to within rounding, and the patch it plans for that ring
// (tracked_patch_plan_at, with its disc from tracked_disc_table) is
// vg::SegmentFinder::ring_patches' to the bit.
#include "kernels/refit_ops.h"
#include "patch_plan.h"
#include "ring_chain.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <cmath>
#include <cstdio>
#include <random>
#include <set>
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
  int walks = 0, outer = 0, inner = 0, missed = 0, refitted = 0, refused = 0, inner_found = 0;
  float fit_error = 0.f, angle_error = 0.f, area_error = 0.f;
  vg::SegmentParams seg;
  seg.max_interior_roughness = 0.f;
  const vg::SegmentFinder segments(seg);
  std::vector<uint8_t> discs;
  std::vector<int> disc_counts;
  vg::cuda::tracked_disc_table(segments, discs, disc_counts);
  std::set<int> radii_seen;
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
      std::vector<ops::RefitHitOut> device_hits;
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
        device_hits.push_back(got);
        ++walks;
        outer += want.outer;
        inner += want.inner;
        missed += !want.outer;
      }
      const auto cpu = finder.refit(mask, predicted), dev = finder.refit_from_hits(predicted, hits);
      ASSERT_EQ(cpu.has_value(), dev.has_value()) << where;
      // The device's fit through its hits: the same answer.
      const ops::RefitFitOut fit = ops::refit_fit_at(device_hits.data(), int(device_hits.size()), predicted.center.x,
                                                     predicted.center.y, predicted.axes.width,
                                                     predicted.axes.height, finder.params().boundary_tolerance);
      ASSERT_EQ(cpu.has_value(), fit.ok == 1) << where;
      if (!cpu) {
        ++refused;
        continue;
      }
      ++refitted;
      fit_error = std::max({fit_error, std::abs(fit.cx - cpu->center.x), std::abs(fit.cy - cpu->center.y),
                            std::abs(fit.width - cpu->axes.width), std::abs(fit.height - cpu->axes.height),
                            std::abs(fit.inner_radius - cpu->inner_radius)});
      // The angle of a near circle is anything: compared where it shows.
      if (cpu->axes.height > 1.02f * cpu->axes.width) {
        const float turn = std::abs(fit.angle_deg - cpu->angle_deg);
        angle_error = std::max(angle_error, std::min(turn, 180.f - turn));
      }
      area_error = std::max(area_error, std::abs(fit.area_error - cpu->area_error));
      inner_found += cpu->inner_radius > 0.f;
      EXPECT_EQ(cpu->inner_radius > 0.f, fit.inner_radius > 0.f) << where;
      // The patch the device plans for the ring is ring_patches' (the
      // roughness gate off: it reads the frame, which the plan does not).
      ops::RefitFitOut as_host = fit;
      as_host.cx = cpu->center.x, as_host.cy = cpu->center.y, as_host.width = cpu->axes.width;
      as_host.height = cpu->axes.height, as_host.angle_deg = cpu->angle_deg, as_host.inner_radius = cpu->inner_radius;
      const std::vector<vg::SegmentFinder::RingPatch> patches = segments.ring_patches(f.gray, {*cpu});
      ASSERT_EQ(patches.size(), 1u) << where;
      ops::PatchPlan plan{};
      const int radius =
          ops::tracked_patch_plan_at(as_host, {seg.normalized_radius, seg.region_radius, segments.patch_half()}, plan);
      ASSERT_GE(radius, 0) << where;
      ASSERT_LE(radius, segments.patch_half()) << where;
      const size_t n = size_t(segments.patch_side()) * size_t(segments.patch_side());
      EXPECT_EQ(0, std::memcmp(patches[0].disc.data, discs.data() + size_t(radius) * n, n)) << where;
      const ops::PatchPlan want = vg::cuda::patch_plan(patches[0]);
      EXPECT_EQ(want.disc_pixels, disc_counts[size_t(radius)]) << where;
      for (int k = 0; k < 6; ++k) EXPECT_EQ(want.m[k], plan.m[k]) << where << " m[" << k << "]";
      plan.disc_pixels = disc_counts[size_t(radius)];
      EXPECT_TRUE(vg::cuda::tracked_plan_matches(patches[0], plan)) << where;
      radii_seen.insert(radius);
      EXPECT_EQ(cpu->center, dev->center) << where;
      EXPECT_EQ(cpu->axes, dev->axes) << where;
      EXPECT_EQ(cpu->angle_deg, dev->angle_deg) << where;
      EXPECT_EQ(cpu->inner_radius, dev->inner_radius) << where;
    }
  }
  std::printf("walks %d: outer %d, inner %d, missed %d; refitted %d (%d with a hole), refused %d\n", walks, outer,
              inner, missed, refitted, inner_found, refused);
  std::printf("the device's fit against the host's: %.3g px, %.3g degrees, area error %.3g; %zu disc radii\n",
              double(fit_error), double(angle_error), double(area_error), radii_seen.size());
  // Only the 3 x 3 inverse and the cubic's roots are the device's own.
  EXPECT_LT(fit_error, 1e-3f);
  EXPECT_LT(angle_error, 0.01f);
  EXPECT_LT(area_error, 1e-4f);
  EXPECT_GT(inner_found, 50);
  EXPECT_GE(radii_seen.size(), 2u);  // holes that narrow the disc, and rings that do not
  // Every path of the walk taken many times, and both answers of the fit.
  EXPECT_GT(outer, 5000);
  EXPECT_GT(inner, 4000);
  EXPECT_GT(missed, 300);
  EXPECT_GT(refitted, 100);
  EXPECT_GT(refused, 5);
}
