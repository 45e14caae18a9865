// Filters the landing chain runs on every frame, written for its cases:
// OpenCV's general versions are slower there, and give the same bytes.
// - the area downscale of the segment finder's frame fallback;
// - binarize's 3x3 Gaussian blur;
// - the frame fallback's Canny (its many weak gradients on a textured ground
//   make OpenCV's scalar suppression loop the fallback's largest cost);
// - the box mean of binarize's adaptive method and the ellipse finder's
//   small-ring search.
#pragma once

#include <opencv2/core.hpp>

namespace vg {

// cv::resize(src, dst, {}, 1.0 / factor, 1.0 / factor, INTER_AREA) for an
// 8-bit image and a whole factor >= 2: each output pixel the mean of its
// factor x factor block, rounded as OpenCV rounds it.
void downscale_area(const cv::Mat& src, int factor, cv::Mat& dst);

// cv::boxFilter(src, dst, CV_8U, {k, k}, {-1, -1}, true,
// BORDER_REPLICATE | BORDER_ISOLATED), byte for byte, for an 8-bit image and
// an odd k: each pixel the mean of the k x k window around it, the image's
// edge rows and columns repeated beyond it, rounded to the nearest level (k *
// k is odd: there is no tie). Up to k = 15 (sums within 16 bits) the column
// sums run down the image and the windows are added along each row, 8 or 16
// pixels at a time, about twice OpenCV's speed at k = 7; up to k = 31 the
// column sums stay 16-bit and each window's sum slides along the row in
// 32-bit lanes (binarize's 31 x 31: about 25% faster than OpenCV's); wider,
// this is OpenCV's. `dst` must not be `src`.
void box_mean(const cv::Mat& src, int k, cv::Mat& dst);

// cv::GaussianBlur(src, dst, {3, 3}, 0, 0, BORDER_REPLICATE), byte for byte
// on a whole 8-bit image: the [1 2 1] x [1 2 1] / 16 kernel, rounded half
// up, 16 pixels at a time. As OpenCV does without BORDER_ISOLATED, a view
// into a larger image reads the pixels around it; only the whole image's
// edges are repeated. (On a view OpenCV takes another path, whose rounding
// is a level lower in places; this one rounds the same everywhere.) `dst`
// must not be `src`.
void gaussian3(const cv::Mat& src, cv::Mat& dst);

// cv::Canny(dx, dy, edges, low, high, false) (L1 magnitudes), byte for byte,
// for CV_16S gradients of a 3x3 Sobel (|dx| + |dy| fits 16 bits): OpenCV's
// tangent test and tie rule for the suppression, 8 pixels at a time, then
// the weak peaks joined to a strong one (8-connected) by a flood from the
// strong ones. The thresholds in either order, floored, as OpenCV takes them.
void canny_l1(const cv::Mat& dx, const cv::Mat& dy, double low, double high, cv::Mat& edges);

}  // namespace vg
