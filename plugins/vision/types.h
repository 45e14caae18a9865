// Value types shared by the landing stages. Plain C++ and OpenCV: no GStreamer.
#pragma once

#include <opencv2/core.hpp>

#include <optional>
#include <string>
#include <vector>

namespace vg {

// Index of the region a result was found in: an ellipse index, or kFrameRegion
// when it was found by the whole-frame fallback.
constexpr int kFrameRegion = -1;

// A ring: the outer edge's ellipse, and the inner edge's mean radius when the
// ring's hole was seen too (0 otherwise).
struct Ellipse {
  cv::Point2f center;
  cv::Size2f axes;        // full lengths (as cv::RotatedRect::size)
  float angle_deg = 0.f;  // rotation of axes.width, degrees, as cv::RotatedRect
  float inner_radius = 0.f;
  float area_error = 0.f;  // |contour area - ellipse area| / ellipse area

  float mean_radius() const { return 0.25f * (axes.width + axes.height); }
  cv::RotatedRect rect() const { return {center, axes, angle_deg}; }
};

struct Segment {
  cv::Point2f a, b;
  int region = kFrameRegion;  // ellipse index, or kFrameRegion
  float length() const { return static_cast<float>(cv::norm(b - a)); }
};

// A line joined from collinear segments: a point on it, a unit direction, and
// the extent of its segments along the direction (from p + t0*dir to p + t1*dir).
struct JoinedLine {
  cv::Point2f point;
  cv::Point2f dir;
  float t0 = 0.f, t1 = 0.f;
  int region = kFrameRegion;
  std::vector<int> segments;  // indices into the segment list

  cv::Point2f end0() const { return point + t0 * dir; }
  cv::Point2f end1() const { return point + t1 * dir; }
  float length() const { return t1 - t0; }

  // The line its two ends give: from p0, a unit direction towards p1, t from
  // 0 to the length (no segments). How the analysis meta keeps a line, so
  // what a stage after the joiner reads.
  static JoinedLine from_ends(cv::Point2f p0, cv::Point2f p1, int region);
};

struct Intersection {
  cv::Point2f point;
  int line_a = -1, line_b = -1;  // indices into the joined-line list
  int region = kFrameRegion;
  float angle_deg = 0.f;  // angle between the two lines, in (0, 90]
};

enum class Pattern { Cross, Triangles };

const char* pattern_name(Pattern p);
std::optional<Pattern> pattern_from_name(const std::string& name);

struct Detection {
  Pattern pattern = Pattern::Cross;
  cv::Point2f center;
  std::optional<float> heading_deg;  // triangles only: clockwise from image up, [0, 360)
  std::optional<float> radius_px;    // mean radius of the outer ring; none at close range
  float score = 0.f;                 // [0, 1]
  int region = kFrameRegion;         // the ellipse it was found in
  std::vector<int> intersections;    // the intersections it was matched from
};

}  // namespace vg
