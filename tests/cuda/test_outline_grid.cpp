// The ink outlines' sides as the device finds them (cuda/kernels/outline_ops.h),
// on the CPU, against OpenCV itself: the contours of cv::findContours(
// RETR_LIST, CHAIN_APPROX_SIMPLE) point for point and in its order, their
// cv::contourArea, their cv::approxPolyDP, and the segments of
// vg::outline_edges on the ring patches the segment finder makes.
#include "kernels/outline_ops.h"
#include "patch_scenes.h"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <random>
#include <string>
#include <vector>

namespace ops = vg::cuda_ops;

namespace {

struct Traced {
  std::vector<std::vector<cv::Point>> contours;
  bool ok = false;
};

Traced trace(const cv::Mat& mask) {
  std::vector<int8_t> img(size_t(mask.cols + 2) * size_t(mask.rows + 2));
  std::vector<ops::OutlinePoint> points(20000);
  std::vector<int> ranges(2 * ops::kOutlineMaxContours);
  const cv::Mat packed = mask.isContinuous() ? mask : mask.clone();
  const int n = ops::trace_outlines(packed.data, mask.cols, mask.rows, img.data(), points.data(), int(points.size()),
                                    ranges.data());
  Traced t;
  t.ok = n >= 0;
  for (int c = 0; c < n; ++c) {
    std::vector<cv::Point> one;
    for (int i = ranges[size_t(2 * c)]; i < ranges[size_t(2 * c + 1)]; ++i) one.emplace_back(points[size_t(i)].x, points[size_t(i)].y);
    t.contours.push_back(one);
  }
  return t;
}

std::vector<cv::Point> approx(const std::vector<cv::Point>& c) {
  std::vector<ops::OutlinePoint> src, dst(c.size());
  for (const cv::Point& p : c) src.push_back({p.x, p.y});
  std::vector<int> stack(2 * c.size() + 4);
  const int m = ops::approx_polygon_closed(src.data(), int(src.size()), 1.5, dst.data(), stack.data());
  std::vector<cv::Point> out;
  for (int i = 0; i < m; ++i) out.emplace_back(dst[size_t(i)].x, dst[size_t(i)].y);
  return out;
}

// Blobs, rings, crosses and specks, as ink masks look.
cv::Mat random_mask(cv::Size size, std::mt19937& rng) {
  cv::Mat m = cv::Mat::zeros(size, CV_8U);
  std::uniform_int_distribution<int> ux(0, size.width - 1), uy(0, size.height - 1), ur(1, 12);
  const int shapes = 2 + int(rng() % 8);
  for (int k = 0; k < shapes; ++k) {
    const cv::Point c(ux(rng), uy(rng));
    switch (rng() % 4) {
      case 0: cv::circle(m, c, ur(rng), cv::Scalar(255), cv::FILLED); break;
      case 1: cv::circle(m, c, ur(rng) + 3, cv::Scalar(255), 1 + int(rng() % 3)); break;
      case 2: cv::rectangle(m, c, c + cv::Point(ur(rng), ur(rng)), cv::Scalar(255), cv::FILLED); break;
      default: cv::line(m, c, {ux(rng), uy(rng)}, cv::Scalar(255), 1 + int(rng() % 3)); break;
    }
  }
  const int specks = int(m.total() / 150);
  for (int k = 0; k < specks; ++k) m.at<uint8_t>(uy(rng), ux(rng)) = 255;
  return m;
}

void expect_same_contours(const cv::Mat& mask, const std::string& where, int& contours_seen, int& polygons_seen) {
  std::vector<std::vector<cv::Point>> want;
  cv::findContours(mask, want, cv::RETR_LIST, cv::CHAIN_APPROX_SIMPLE);
  const Traced got = trace(mask);
  ASSERT_TRUE(got.ok) << where;
  ASSERT_EQ(got.contours.size(), want.size()) << where;
  for (size_t c = 0; c < want.size(); ++c) {
    EXPECT_EQ(got.contours[c], want[c]) << where << " contour " << c;
    if (got.contours[c] != want[c]) continue;
    std::vector<ops::OutlinePoint> pts;
    for (const cv::Point& p : want[c]) pts.push_back({p.x, p.y});
    EXPECT_EQ(ops::outline_area(pts.data(), int(pts.size())), cv::contourArea(want[c])) << where << " contour " << c;
    std::vector<cv::Point> poly;
    cv::approxPolyDP(want[c], poly, 1.5, true);
    EXPECT_EQ(approx(want[c]), poly) << where << " contour " << c;
    polygons_seen += poly.size() >= 3;
  }
  contours_seen += int(want.size());
}

}  // namespace

TEST(CudaOutlineGrid, ContoursAreadAndPolygonsAreOpenCVsOnRandomMasks) {
  std::mt19937 rng(21);
  int contours = 0, polygons = 0;
  for (int t = 0; t < 80; ++t) {
    const cv::Size size = t % 2 ? cv::Size(83, 83) : cv::Size(47 + t, 31 + t / 2);
    expect_same_contours(random_mask(size, rng), "mask " + std::to_string(t), contours, polygons);
  }
  EXPECT_GE(contours, 1000);
  EXPECT_GE(polygons, 300);
}

TEST(CudaOutlineGrid, InkAtTheMasksEdgeAndSinglePixels) {
  int contours = 0, polygons = 0;
  cv::Mat m = cv::Mat::zeros(20, 30, CV_8U);
  m.row(0).setTo(255);                      // along the top edge
  m.col(29).setTo(255);                     // and the right one
  m.at<uint8_t>(10, 10) = 255;              // a single pixel
  m.at<uint8_t>(12, 12) = 255;              // and a diagonal pair
  m.at<uint8_t>(13, 13) = 255;
  cv::rectangle(m, {3, 5}, {8, 15}, cv::Scalar(255), cv::FILLED);
  m(cv::Rect(5, 8, 2, 3)).setTo(0);        // a hole
  expect_same_contours(m, "edges", contours, polygons);
  EXPECT_GE(contours, 5);
}

TEST(CudaOutlineGrid, TheRingPatchesOutlineSegmentsAreOutlineEdges) {
  const vg::LandingParams params;
  const int side = vg::SegmentFinder(params.segments).patch_side();
  const double min_length = double(params.segments.min_length * params.segments.normalized_radius);
  std::vector<uint8_t> ink(size_t(side) * size_t(side));
  std::vector<int8_t> img(size_t(side + 2) * size_t(side + 2));
  // The device's room (cuda_patches.cu): two points a pixel, 64 sides a patch.
  const int max_points = 2 * side * side;
  std::vector<ops::OutlinePoint> points(static_cast<size_t>(max_points)), polygon(static_cast<size_t>(max_points));
  std::vector<int> ranges(2 * ops::kOutlineMaxContours), stack(2 * size_t(max_points));
  std::vector<ops::HoughPSegment> out(64);
  int patches = 0, segments = 0, contours = 0, polygons = 0;
  vg::test::for_each_ring_patch(params, 10, [&](uint32_t seed, const vg::SegmentFinder::RingPatch& patch) {
    std::vector<cv::Vec4i> want;
    vg::outline_edges(patch.blurred, patch.disc, min_length, want);
    const int n = ops::outline_segments(patch.blurred.data, patch.disc.data, side, min_length, ink.data(), img.data(),
                                        points.data(), max_points, ranges.data(), polygon.data(), stack.data(),
                                        out.data(), int(out.size()));
    ASSERT_GE(n, 0) << "seed " << seed;
    std::vector<cv::Vec4i> got;
    for (int k = 0; k < n; ++k) got.emplace_back(out[size_t(k)].x0, out[size_t(k)].y0, out[size_t(k)].x1, out[size_t(k)].y1);
    EXPECT_EQ(got, want) << "seed " << seed;
    // The ink mask's contours themselves, to the point.
    expect_same_contours(cv::Mat(side, side, CV_8U, ink.data()).clone(), "seed " + std::to_string(seed), contours,
                         polygons);
    segments += int(want.size());
    ++patches;
  });
  EXPECT_GE(patches, 10);
  EXPECT_GE(segments, 60);
  EXPECT_GE(contours, 20);
  EXPECT_GE(polygons, 10);
}

TEST(CudaOutlineGrid, NoRoomSaysSo) {
  // More contours than kOutlineMaxContours: 129 specks.
  cv::Mat specks = cv::Mat::zeros(60, 60, CV_8U);
  for (int k = 0; k < 129; ++k) specks.at<uint8_t>(2 + 4 * (k / 13), 2 + 4 * (k % 13)) = 255;
  std::vector<int8_t> img(62 * 62);
  std::vector<ops::OutlinePoint> points(1000);
  std::vector<int> ranges(2 * ops::kOutlineMaxContours);
  EXPECT_EQ(ops::trace_outlines(specks.data, 60, 60, img.data(), points.data(), 1000, ranges.data()), -1);
  specks.at<uint8_t>(2 + 4 * 9, 2 + 4 * 11) = 0;  // the last: 128, room again
  EXPECT_EQ(ops::trace_outlines(specks.data, 60, 60, img.data(), points.data(), 1000, ranges.data()), 128);
  // More points than room: a square's four corners in three.
  cv::Mat square = cv::Mat::zeros(20, 20, CV_8U);
  cv::rectangle(square, {5, 5}, {12, 12}, cv::Scalar(255), cv::FILLED);
  std::vector<int8_t> img20(22 * 22);
  EXPECT_EQ(ops::trace_outlines(square.data, 20, 20, img20.data(), points.data(), 3, ranges.data()), -1);
  EXPECT_EQ(ops::trace_outlines(square.data, 20, 20, img20.data(), points.data(), 4, ranges.data()), 1);
  // More sides than room: a bright patch's dark square, its four sides in one.
  const int side = 40;
  cv::Mat patch(side, side, CV_8U, cv::Scalar(220)), disc(side, side, CV_8U, cv::Scalar(255));
  cv::rectangle(patch, {10, 10}, {29, 29}, cv::Scalar(30), cv::FILLED);
  std::vector<uint8_t> ink(side * side);
  std::vector<int8_t> work((side + 2) * (side + 2));
  std::vector<ops::OutlinePoint> pts(2 * side * side), polygon(2 * side * side);
  std::vector<int> stack(4 * side * side);
  std::vector<ops::HoughPSegment> out(4);
  auto sides = [&](int capacity) {
    return ops::outline_segments(patch.data, disc.data, side, 8.0, ink.data(), work.data(), pts.data(),
                                 int(pts.size()), ranges.data(), polygon.data(), stack.data(), out.data(), capacity);
  };
  EXPECT_EQ(sides(4), 4);
  EXPECT_EQ(sides(1), -1);
}
