// The frame search's Hough by peaks as the device runs it
// (cuda/kernels/hough_ops.h: the votes, one thread a pixel and angle; the
// peaks, one thread a cell; their claims on the pixels and their walks, one
// thread a peak; the segments put back in the cells' order) over the whole grid on the CPU, threads shuffled, against
// vg::hough_peak_segments: the same segments in the same order, on the frame
// search's edges of close-range pads, far pads and no pad; and the votes'
// table and rounding are cv::HoughLinesP's (the same accumulator, checked
// through a pixel's cells); with the segments refined as the device refines
// them (refine_ops.h), the frame search's segments to the bit.
#include "kernels/hough_ops.h"
#include "kernels/refine_ops.h"
#include "scene/scene.h"
#include "vision/segment_finder.h"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <numeric>
#include <random>
#include <tuple>
#include <vector>

namespace ops = vg::cuda_ops;

namespace {

std::vector<cv::Vec4i> hough_on_grid(const cv::Mat& edges, int threshold, double min_length, double max_gap,
                                     std::mt19937& rng) {
  const ops::HoughGrid g = ops::hough_grid(edges.cols, edges.rows, threshold, min_length, max_gap);
  float table[2 * ops::kHoughAngles];
  ops::make_hough_table(table);
  std::vector<int> acc(size_t(ops::kHoughAngles) * size_t(g.numrho), 0);
  const long pixels = long(edges.cols) * edges.rows;
  std::vector<long> ids(size_t(pixels * ops::kHoughAngles));
  std::iota(ids.begin(), ids.end(), 0L);
  std::shuffle(ids.begin(), ids.end(), rng);
  for (long k : ids) {  // one thread a pixel and angle: an atomic add on the device
    const long i = k / ops::kHoughAngles;
    const int n = int(k % ops::kHoughAngles), x = int(i % edges.cols), y = int(i / edges.cols);
    if (edges.data[i]) ++acc[size_t(n) * size_t(g.numrho) + size_t(ops::hough_rho(table, g, x, y, n))];
  }
  // The peaks, one thread a cell (appended in any order).
  std::vector<long> cells(size_t(ops::kHoughAngles) * size_t(g.numrho));
  std::iota(cells.begin(), cells.end(), 0L);
  std::shuffle(cells.begin(), cells.end(), rng);
  std::vector<long> peaks;
  for (long cell : cells)
    if (ops::hough_peak_at(acc.data(), g, int(cell / g.numrho), int(cell % g.numrho))) peaks.push_back(cell);
  // Their claims, one thread a peak (an atomic max on the device).
  std::vector<unsigned long long> owner(size_t(pixels), 0);
  std::shuffle(peaks.begin(), peaks.end(), rng);
  for (long cell : peaks) {
    const int n = int(cell / g.numrho), r = int(cell % g.numrho);
    ops::hough_claim(edges.data, table, g, n, r, ops::hough_key(g, n, r, acc[size_t(cell)]), owner.data(),
                     [](unsigned long long* p, unsigned long long v) { *p = std::max(*p, v); });
  }
  // Their walks, one thread a peak.
  std::vector<std::tuple<long, int, ops::HoughSegment>> found;  // (cell, run, segment): the device's appends
  std::shuffle(peaks.begin(), peaks.end(), rng);
  for (long cell : peaks) {
    const int n = int(cell / g.numrho), r = int(cell % g.numrho);
    int run = 0;
    ops::hough_walk(edges.data, table, g, n, r, ops::hough_key(g, n, r, acc[size_t(cell)]), owner.data(),
                    [&](const ops::HoughSegment& s) {
                      found.emplace_back(cell, run++, s);
                      return true;
                    });
  }
  std::sort(found.begin(), found.end(), [](const auto& a, const auto& b) {
    return std::get<0>(a) != std::get<0>(b) ? std::get<0>(a) < std::get<0>(b) : std::get<1>(a) < std::get<1>(b);
  });
  std::vector<cv::Vec4i> out;
  for (const auto& f : found) {
    const ops::HoughSegment& s = std::get<2>(f);
    out.push_back({s.x0, s.y0, s.x1, s.y1});
  }
  return out;
}

}  // namespace

TEST(CudaHoughGrid, PeakSegmentsAreHoughPeakSegments) {
  vg::SegmentParams sp;
  sp.frame_hough = vg::FrameHough::Peaks;
  const vg::SegmentFinder finder(sp);
  std::mt19937 rng(13);
  int segments = 0, frames_with = 0, capped_out = 0;
  for (uint32_t seed = 1; seed <= 8; ++seed) {
    vg::media::SceneParams p;
    if (seed == 8) p.pattern = std::nullopt;
    else p.pattern = seed % 2 ? vg::Pattern::Triangles : vg::Pattern::Cross;
    p.diameter_px = seed <= 5 ? 500.f + 120.f * float(seed) : 150.f;
    p.center = {320.f + 11.f * float(seed), 240.f - 7.f * float(seed)};
    p.rotation_deg = 23.f * float(seed);
    p.tilt_deg = 6.f * float(seed % 5);
    p.noise_sigma = 3.f;
    p.distractors = 4;
    p.seed = seed;
    cv::Mat gray;
    cv::cvtColor(vg::media::render_scene(p).image, gray, cv::COLOR_BGR2GRAY);
    vg::SegmentFinder::FrameEdges e = finder.frame_edges(gray);
    const double unit = 0.5 * std::min(e.edges.cols, e.edges.rows);
    const int threshold = sp.hough_threshold * 3;
    const auto cpu = vg::hough_peak_segments(e.edges, threshold, sp.min_length * unit, sp.max_gap * unit);
    const auto grid = hough_on_grid(e.edges, threshold, sp.min_length * unit, sp.max_gap * unit, rng);
    ASSERT_EQ(cpu.size(), grid.size()) << "seed " << seed;
    for (size_t k = 0; k < cpu.size(); ++k) EXPECT_EQ(cpu[k], grid[k]) << "seed " << seed << " segment " << k;
    // And each refined on the gradients as the device does it
    // (refine_ops.h), handed over with the lines, the gradients and edges
    // dropped: the frame search's segments to the bit.
    const ops::Gradients g{e.dx.ptr<int16_t>(), e.dy.ptr<int16_t>(), e.dx.cols, e.dx.cols, e.dx.rows};
    vg::SegmentFinder::FrameEdges given;
    given.factor = e.factor;
    given.size = e.size;
    given.lines.emplace();
    given.refined.emplace();
    for (const cv::Vec4i& l : grid) {
      const ops::RefinedSegment r = ops::refine_segment(g, l[0], l[1], l[2], l[3]);
      given.lines->push_back(l);
      given.refined->push_back({cv::Vec4f(r.x0, r.y0, r.x1, r.y1), r.ok == 1});
    }
    // With the finder's cap on the frame's segments, and a cap of 5 that
    // keeps only the longest few: the same segments kept.
    vg::SegmentParams capped = sp;
    capped.frame_max_segments = 5;
    for (const vg::SegmentFinder& f : {finder, vg::SegmentFinder(capped)}) {
      const auto want = f.segments_from_edges(e), got = f.segments_from_edges(given);
      ASSERT_EQ(want.size(), got.size()) << "seed " << seed;
      for (size_t k = 0; k < want.size(); ++k) {
        EXPECT_EQ(want[k].a, got[k].a) << "seed " << seed << " segment " << k;
        EXPECT_EQ(want[k].b, got[k].b) << "seed " << seed << " segment " << k;
      }
      capped_out += f.params().frame_max_segments == 5 && grid.size() > 5 ? 1 : 0;
    }
    segments += int(cpu.size());
    frames_with += cpu.empty() ? 0 : 1;
  }
  EXPECT_GE(segments, 40);
  EXPECT_GE(frames_with, 5);
  EXPECT_GE(capped_out, 2);  // frames where the cap of 5 left lines out
}

TEST(CudaHoughGrid, ALineOfEdgePixelsIsOneSegmentEndToEnd) {
  cv::Mat edges = cv::Mat::zeros(60, 80, CV_8U);
  cv::line(edges, {10, 12}, {70, 40}, cv::Scalar(255), 1, cv::LINE_8);
  const auto segs = vg::hough_peak_segments(edges, 20, 10.0, 3.0);
  ASSERT_EQ(segs.size(), 1u);
  const cv::Vec4i s = segs[0];
  // Its ends within a pixel of the drawn line's, whichever way it was walked.
  const bool forward = std::abs(s[0] - 10) + std::abs(s[1] - 12) < std::abs(s[0] - 70) + std::abs(s[1] - 40);
  const cv::Point a = forward ? cv::Point(s[0], s[1]) : cv::Point(s[2], s[3]);
  const cv::Point b = forward ? cv::Point(s[2], s[3]) : cv::Point(s[0], s[1]);
  EXPECT_LE(cv::norm(a - cv::Point(10, 12)), 1.5);
  EXPECT_LE(cv::norm(b - cv::Point(70, 40)), 1.5);
  // A gap longer than max_gap cuts it in two; a shorter one does not.
  cv::Mat cut = edges.clone();
  cv::line(cut, {38, 25}, {46, 29}, cv::Scalar(0), 3);
  EXPECT_EQ(vg::hough_peak_segments(cut, 20, 10.0, 3.0).size(), 2u);
  EXPECT_EQ(vg::hough_peak_segments(cut, 20, 10.0, 12.0).size(), 1u);
}

TEST(CudaHoughGrid, TheClaimsKeyOrdersLinesByVotesThenCellOnTheLargestGrid) {
  // frame-max-side's largest (16384): 180 x 65537 cells, up to 32768 votes.
  const ops::HoughGrid g = ops::hough_grid(16384, 16384, 24, 10.0, 3.0);
  EXPECT_GT(ops::hough_key(g, 0, 0, 2), ops::hough_key(g, 179, g.numrho - 1, 1));
  EXPECT_GT(ops::hough_key(g, 0, 0, 32768), ops::hough_key(g, 0, 1, 32768));  // ties: the first cell
  EXPECT_GT(ops::hough_key(g, 179, g.numrho - 1, 32768), ops::hough_key(g, 0, 0, 32767));
  EXPECT_GT(ops::hough_key(g, 179, g.numrho - 1, 1), 0ull);  // 0 is no line
}
