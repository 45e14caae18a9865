#include "segment_finder.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>

namespace vg {
namespace {

// Canny thresholds from the region itself: the pattern's edges are the region's
// strongest gradients, so a fraction of a high percentile adapts to contrast,
// lighting and blur without constants tied to one camera.
void auto_canny(const cv::Mat& dx, const cv::Mat& dy, const cv::Mat& region_mask, double& low,
                double& high) {
  int hist[1024] = {0};
  int count = 0;
  for (int y = 0; y < dx.rows; ++y) {
    const short* gx = dx.ptr<short>(y);
    const short* gy = dy.ptr<short>(y);
    const uint8_t* m = region_mask.empty() ? nullptr : region_mask.ptr<uint8_t>(y);
    for (int x = 0; x < dx.cols; ++x) {
      if (m && !m[x]) continue;
      const int mag = std::min(1023, (std::abs(gx[x]) + std::abs(gy[x])) >> 1);
      ++hist[mag];
      ++count;
    }
  }
  // The 98th percentile: ink edges cover a few percent of a pattern's region.
  const int target = count - count / 50;
  int acc = 0, p98 = 0;
  for (int i = 0; i < 1024; ++i) {
    acc += hist[i];
    if (acc >= target) {
      p98 = i;
      break;
    }
  }
  high = std::max(30.0, 2.0 * p98 * 0.45);
  low = 0.4 * high;
}

void hough(const cv::Mat& edges, int threshold, double min_length, double max_gap,
           std::vector<cv::Vec4i>& out) {
  cv::HoughLinesP(edges, out, 1.0, CV_PI / 180.0, threshold, min_length, max_gap);
}

}  // namespace

std::vector<Segment> SegmentFinder::in_ellipses(const cv::Mat& gray,
                                                const std::vector<Ellipse>& ellipses) const {
  CV_Assert(gray.type() == CV_8UC1);
  std::vector<Segment> segments;
  const int rn = params_.normalized_radius;
  const int half = int(std::ceil(rn * params_.region_radius)) + 2;
  const int side = 2 * half + 1;
  cv::Mat patch, dx, dy, edges;
  cv::Mat disc = cv::Mat::zeros(side, side, CV_8U);
  cv::circle(disc, {half, half}, int(rn * params_.region_radius), cv::Scalar(255), cv::FILLED);
  std::vector<cv::Vec4i> lines;

  for (size_t i = 0; i < ellipses.size(); ++i) {
    const Ellipse& e = ellipses[i];
    // Affine map from the patch (a circle of radius rn at (half, half)) to the
    // image (the ellipse): the region looks the same at every distance and tilt.
    const double th = e.angle_deg * CV_PI / 180.0;
    const double a = 0.5 * e.axes.width / rn, b = 0.5 * e.axes.height / rn;
    const double c = std::cos(th), s = std::sin(th);
    cv::Matx23d to_image(c * a, -s * b, 0, s * a, c * b, 0);
    to_image(0, 2) = e.center.x - (to_image(0, 0) * half + to_image(0, 1) * half);
    to_image(1, 2) = e.center.y - (to_image(1, 0) * half + to_image(1, 1) * half);
    cv::warpAffine(gray, patch, cv::Mat(to_image), {side, side}, cv::INTER_LINEAR | cv::WARP_INVERSE_MAP,
                   cv::BORDER_REPLICATE);
    // Upsampled small rings are soft; a light blur evens out the downsampled ones.
    cv::GaussianBlur(patch, patch, {5, 5}, 0);
    cv::Sobel(patch, dx, CV_16S, 1, 0, 3);
    cv::Sobel(patch, dy, CV_16S, 0, 1, 3);
    double low = params_.canny_low, high = params_.canny_high;
    if (low <= 0 || high <= 0) auto_canny(dx, dy, disc, low, high);
    cv::Canny(dx, dy, edges, low, high, false);
    edges &= disc;
    hough(edges, params_.hough_threshold, params_.min_length * rn, params_.max_gap * rn, lines);
    for (const cv::Vec4i& l : lines) {
      auto map = [&](float x, float y) {
        return cv::Point2f(float(to_image(0, 0) * x + to_image(0, 1) * y + to_image(0, 2)),
                           float(to_image(1, 0) * x + to_image(1, 1) * y + to_image(1, 2)));
      };
      segments.push_back({map(float(l[0]), float(l[1])), map(float(l[2]), float(l[3])), int(i)});
    }
  }
  return segments;
}

std::vector<Segment> SegmentFinder::in_frame(const cv::Mat& gray) const {
  CV_Assert(gray.type() == CV_8UC1);
  const int longest = std::max(gray.cols, gray.rows);
  const double scale = longest > params_.frame_max_side ? double(params_.frame_max_side) / longest : 1.0;
  cv::Mat small, dx, dy, edges;
  if (scale < 1.0)
    cv::resize(gray, small, {}, scale, scale, cv::INTER_AREA);
  else
    small = gray;
  cv::GaussianBlur(small, small, {5, 5}, 0);
  cv::Sobel(small, dx, CV_16S, 1, 0, 3);
  cv::Sobel(small, dy, CV_16S, 0, 1, 3);
  double low = params_.canny_low, high = params_.canny_high;
  if (low <= 0 || high <= 0) auto_canny(dx, dy, cv::Mat(), low, high);
  cv::Canny(dx, dy, edges, low, high, false);
  const double unit = 0.5 * std::min(small.cols, small.rows);
  std::vector<cv::Vec4i> lines;
  hough(edges, params_.hough_threshold * 3, params_.min_length * unit, params_.max_gap * unit, lines);
  std::vector<Segment> segments;
  segments.reserve(lines.size());
  const float inv = float(1.0 / scale);
  for (const cv::Vec4i& l : lines)
    segments.push_back({{l[0] * inv, l[1] * inv}, {l[2] * inv, l[3] * inv}, kFrameRegion});
  return segments;
}

}  // namespace vg
