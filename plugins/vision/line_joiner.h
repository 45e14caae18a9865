// Stage 4: segments that lie on one line become one line; the lines of one
// region are intersected pairwise.
#pragma once

#include "types.h"

#include <vector>

namespace vg {

struct JoinParams {
  float angle_tolerance_deg = 5.f;  // segments within this angle may join
  float distance_tolerance = 0.045f;  // perpendicular distance, fraction of the region's radius
  float min_distance_tolerance = 1.0f;  // px: small rings still allow a pixel of Hough's error
  float min_intersection_angle_deg = 8.f;  // nearly parallel lines do not intersect
  float extension = 0.35f;  // an intersection may lie this fraction of a line's length beyond its ends
  float extension_px = 3.f;  // plus this much: blur rounds a thin corner off, shortening short legs most
  bool refine = true;       // fit each joined line to the image's edge, to a fraction of a pixel
};

// Every setting the same (a stage after may take a join made with these).
inline bool operator==(const JoinParams& a, const JoinParams& b) {
  // A field added to JoinParams makes this fail to compile: compare it too.
  [[maybe_unused]] const auto& [f1, f2, f3, f4, f5, f6, f7] = a;
  return a.angle_tolerance_deg == b.angle_tolerance_deg && a.distance_tolerance == b.distance_tolerance &&
         a.min_distance_tolerance == b.min_distance_tolerance &&
         a.min_intersection_angle_deg == b.min_intersection_angle_deg && a.extension == b.extension &&
         a.extension_px == b.extension_px && a.refine == b.refine;
}
inline bool operator!=(const JoinParams& a, const JoinParams& b) { return !(a == b); }

struct JoinResult {
  std::vector<JoinedLine> lines;
  std::vector<Intersection> intersections;
};

class LineJoiner {
 public:
  explicit LineJoiner(JoinParams params = {}) : params_(params) {}
  const JoinParams& params() const { return params_; }
  // Tolerances scale with each region's radius (an ellipse's, or half the
  // frame's smaller side). `gray` (the blurred frame) is where lines are refined.
  // (cuda/kernels/line_ops.h does the same on the device.)
  JoinResult run(const std::vector<Segment>& segments, const std::vector<Ellipse>& ellipses,
                 const cv::Mat& gray) const;

 private:
  JoinParams params_;
};

// The refinement of one line on the frame's edge (LineJoiner's), in pieces
// another device can take: where the line is sampled (edge_search), each
// sample's edge across it (edge_peak), and the line refitted through the
// peaks (refit_on_peaks). refine_on_image is the three in turn.
constexpr float kEdgeStep = 0.5f;  // px between a profile's samples across the line
constexpr int kMaxEdgeHalf = 12;   // a profile's reach each side, in steps (searches up to 6 px)

struct EdgeSearch {
  cv::Point2f normal;     // across the line
  int half = 0;           // the profile's reach each side, in steps
  std::vector<float> ts;  // the samples' places along the line (from its point)
};

EdgeSearch edge_search(const JoinedLine& line, float search);
// The strongest step of the profile across the line at t: its place
// (sub-pixel) and sign. False where the profile leaves the image or has no
// step of 4 grey levels inside its reach.
bool edge_peak(const cv::Mat& gray, const JoinedLine& line, const EdgeSearch& search, float t, cv::Point2f& peak,
               float& sign);
// The line through the peaks of its edge's polarity (at least 4), outliers
// dropped, its extent kept; unchanged with fewer.
void refit_on_peaks(const std::vector<cv::Point2f>& peaks, const std::vector<float>& signs, JoinedLine& line);
void refine_on_image(const cv::Mat& gray, float search, JoinedLine& line);

}  // namespace vg
