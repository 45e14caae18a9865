// From a detection in pixels to the target in metres: the camera model
// (intrinsics and distortion), and the pattern's pose in the camera frame from
// its ring (a conic -> circle pose, the two-fold ambiguity resolved by the
// figure's centre) or, at close range without the ring, from the figure's
// points alone (PnP on the triangles' vertices or the cross's corners).
// Plain C++ and OpenCV.
#pragma once

#include "types.h"

#include <opencv2/core.hpp>

#include <optional>
#include <string>
#include <vector>

namespace vg {

// A pinhole camera with OpenCV's distortion model, at the resolution it was
// calibrated at.
struct CameraModel {
  cv::Matx33d matrix = cv::Matx33d::eye();
  std::vector<double> distortion;  // k1 k2 p1 p2 [k3 ...] (OpenCV order); empty = none
  cv::Size image_size;

  bool valid() const { return image_size.area() > 0 && matrix(0, 0) > 0 && matrix(1, 1) > 0; }
  // Focal `focal_px`, principal point at the frame centre ((W-1)/2, (H-1)/2), no distortion.
  static CameraModel pinhole(cv::Size frame, double focal_px);
  // The same camera delivering frames of `frame` size (a resize: the
  // intrinsics scale with the frame; the distortion is unchanged).
  CameraModel scaled_to(cv::Size frame) const;

  // Pixels -> undistorted normalized coordinates (x/z, y/z), and back.
  std::vector<cv::Point2d> normalize(const std::vector<cv::Point2f>& pixels) const;
  cv::Point2d project(const cv::Vec3d& point) const;
};

// Reads an OpenCV FileStorage file (YAML/XML/JSON) with camera_matrix,
// distortion_coefficients, image_width and image_height, as `vguide
// calibrate` writes it. nullopt and `error` set when it cannot.
std::optional<CameraModel> read_camera_model(const std::string& path, std::string* error = nullptr);

enum class PoseSource { Ring, Figure };
const char* pose_source_name(PoseSource s);

struct TargetPose {
  // The pattern centre, metres, camera frame: x right, y down, z along the optical axis.
  cv::Vec3d position;
  // Columns: the pattern's right, its down (on the printed page) and its
  // normal (pointing away from the camera), in the camera frame.
  cv::Matx33d rotation = cv::Matx33d::eye();
  // The pattern's up direction seen along the optical axis, degrees clockwise
  // from image up, [0, 360): triangles only (the cross has no heading).
  std::optional<double> yaw_deg;
  cv::Vec3d sigma;           // metres, standard deviation of each coordinate
  double sigma_yaw_deg = 0;  // when yaw_deg is set
  PoseSource source = PoseSource::Ring;
  // Ring only: pixels between the centres the two circle solutions project
  // to; the figure's centre picked the one nearer to it. Small when the pad
  // faces the camera squarely, where both solutions nearly agree.
  double ambiguity_px = 0;
  double reprojection_px = 0;  // Figure only: RMS reprojection error of the matched points

  double distance() const { return cv::norm(position); }
  cv::Vec3d normal() const { return {rotation(0, 2), rotation(1, 2), rotation(2, 2)}; }
};

struct PoseParams {
  double diameter_m = 1.0;   // the ring's outer diameter (D), metres; > 0
  // Standard deviation of a measured point (the figure's centre, an edge, a
  // vertex), pixels. The pose's sigmas are this, propagated.
  double pixel_noise = 0.3;
  // The ring's radius is fitted to hundreds of edge points: its standard
  // deviation as a fraction of pixel_noise.
  double radius_noise_factor = 0.25;
};

// The pattern's points in units of D (PATTERNS.md): x right, y down (the
// page's up is -y), centre at the origin. Triangles: the three vertices of
// each triangle, heading triangle first (apex, then its base corners).
// Cross: the central square's corners, then the bars' outer corners.
std::vector<cv::Point2d> pattern_model_points(Pattern p);

class PoseEstimator {
 public:
  // Throws std::invalid_argument for an invalid camera or a diameter <= 0.
  PoseEstimator(CameraModel camera, PoseParams params);
  const CameraModel& camera() const { return camera_; }
  const PoseParams& params() const { return params_; }

  // `ring`: the detection's ring, or nullptr (close range). `figure_points`:
  // intersections found around the detection (may hold others; they are
  // matched to the pattern's points). nullopt when no pose can be had (no
  // ring and too few figure points matched). With both, the ring's pose is
  // kept unless the figure's disagrees with it beyond their uncertainties:
  // at close range the ring is cut off, and what looks like it is its hole or
  // a clipped edge. With a `prior` (the tracker's last pose) that the ring's
  // pose agrees with, the figure's is not computed: a tracked frame's check.
  std::optional<TargetPose> estimate(const Detection& d, const Ellipse* ring,
                                     const std::vector<cv::Point2f>& figure_points,
                                     const TargetPose* prior = nullptr) const;

  // The two steps, for tests and tools.
  std::optional<TargetPose> from_ring(const Detection& d, const Ellipse& ring) const;
  // `scale_hint`: about how many pixels D spans (from the ring), 0 = unknown.
  std::optional<TargetPose> from_figure(const Detection& d, const std::vector<cv::Point2f>& figure_points,
                                        double scale_hint = 0) const;
  // PnP on a similarity's matches (model index, point index), then on all the
  // points the pose projects near; nothing when the reprojection is poor.
  std::optional<TargetPose> figure_pose(const Detection& d, const std::vector<cv::Point2f>& figure_points,
                                        const std::vector<std::pair<int, int>>& matches, double scale) const;

 private:
  CameraModel camera_;
  PoseParams params_;
};

// yaw_deg from a rotation (as TargetPose::rotation): the pattern's up axis
// seen along the optical axis, clockwise from image up, [0, 360).
double yaw_from_rotation(const cv::Matx33d& rotation);

}  // namespace vg
