// A constant-velocity Kalman tracker for one landing target, in image pixels
// and (when a pose is measured) in metres: smooths, predicts through short
// losses (flagging predicted frames), rejects jumps no real motion explains,
// and gives the region the next frame's target should lie in, so a detector
// can search there instead of the whole frame. Plain C++ and OpenCV.
#pragma once

#include "pose_estimator.h"

#include <opencv2/core.hpp>

#include <optional>
#include <vector>

namespace vg {

struct TrackParams {
  // Random-walk acceleration (white-noise acceleration density) of the
  // target as seen, while it is steady: in the image in target radii / s^2
  // (a near target moves faster on the image for the same motion), in
  // metres / s^2 in the camera frame. Low values smooth a hovering drone's
  // target well; a manoeuvre raises them (below).
  double accel_radii = 0.1;
  double accel_m = 0.004;
  // Manoeuvres: when the measurements keep falling further from the
  // prediction than its uncertainty says (the normalised innovation's running
  // mean above 2), the process noise grows 4x a frame, up to this factor,
  // and comes back down (x0.7 a frame) once they fit again; a rejected jump
  // quadruples it, so a real turn is followed within a few frames.
  double max_accel_scale = 1e4;
  double pixel_noise = 0.5;    // px, standard deviation of a measured centre
  double gate = 5.0;           // largest normalized innovation (sigmas) a measurement may have
  int max_predicted = 15;      // frames predicted without a measurement before the track is dropped
  double roi_scale = 1.6;      // the search region's half side in target radii, plus the prediction's 3 sigma
  double default_dt = 1.0 / 30;  // seconds, when timestamps do not advance
};

// One frame's measurement: the detection's centre and size, and its pose when known.
struct TrackMeasurement {
  cv::Point2d image;
  double radius_px = 0;  // the ring's radius (or the figure's size at close range)
  std::optional<TargetPose> pose;
};

struct TrackState {
  bool active = false;      // a track exists (estimates below are set)
  bool predicted = false;   // no measurement was used this frame
  bool rejected = false;    // a measurement came but was rejected as a jump
  int id = -1;              // increments each time a new track starts
  int predicted_frames = 0; // consecutive predicted frames
  cv::Point2d image, image_velocity;  // px, px/s
  cv::Point2d image_sigma;            // px
  cv::Point2d image_velocity_sigma;   // px/s
  double radius_px = 0;
  std::optional<cv::Vec3d> position, velocity, sigma;  // metres, m/s, metres (camera frame)
  std::optional<double> yaw_deg;
  cv::Rect roi;  // where to search next frame (clipped to the frame); empty: the whole frame
  cv::Rect search;  // the same before the clipping (for a frame the region is moved on to)
};

class TargetTracker {
 public:
  explicit TargetTracker(TrackParams params = {}, cv::Size frame = {});
  const TrackParams& params() const { return params_; }
  void set_frame(cv::Size frame) { frame_ = frame; }
  void reset();

  // Of this frame's candidates, the index of the one the track should take
  // (nearest the prediction, within the gate); the best-scored is left to the
  // caller when no track is active. -1: none fits.
  int choose(const std::vector<TrackMeasurement>& candidates, double t_s) const;
  // Advances to time t_s (seconds) with a measurement, or none.
  const TrackState& update(double t_s, const TrackMeasurement* m);
  const TrackState& state() const { return state_; }

 private:
  // A 1-D constant-velocity filter: state (p, v), covariance P.
  struct Axis {
    double p = 0, v = 0;
    cv::Matx22d cov;
    double nis = 1.0;    // running mean of the normalised innovation squared
    double scale = 1.0;  // process-noise factor (manoeuvre)
    void init(double z, double r2, double v2);
    void predict(double dt, double q);
    double innovation_sigma2(double r2) const { return cov(0, 0) + r2; }
    void correct(double z, double r2);
    void adapt(double max_scale);   // after a correction: follow the innovations
    void widen(double max_scale) { scale = std::min(max_scale, scale * 4.0); }
  };
  double predict_dt(double t_s) const;
  double image_q() const;
  void write_state();

  TrackParams params_;
  cv::Size frame_;
  TrackState state_;
  Axis img_[2], pos_[3], yaw_;
  bool has_pos_ = false, has_yaw_ = false;
  double t_ = 0;
  int next_id_ = 0;
};

}  // namespace vg
