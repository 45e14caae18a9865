#include "target_tracker.h"

#include <algorithm>
#include <cmath>

namespace vg {

namespace {

// The first track's velocity is unknown: a generous prior.
constexpr double kInitialSpeedPx = 300.0;  // px/s
constexpr double kInitialSpeedM = 2.0;     // m/s
constexpr double kInitialYawRate = 90.0;   // deg/s
constexpr double kYawNoiseFloor = 0.2;     // deg

double wrap180(double deg) {
  deg = std::fmod(deg + 180.0, 360.0);
  if (deg < 0) deg += 360.0;
  return deg - 180.0;
}

}  // namespace

void TargetTracker::Axis::init(double z, double r2, double v2) {
  p = z, v = 0;
  cov = cv::Matx22d(r2, 0, 0, v2);
}

void TargetTracker::Axis::predict(double dt, double q) {
  q *= scale;
  p += v * dt;
  const cv::Matx22d f(1, dt, 0, 1);
  const cv::Matx22d noise(q * dt * dt * dt / 3, q * dt * dt / 2, q * dt * dt / 2, q * dt);
  cov = f * cov * f.t() + noise;
}

void TargetTracker::Axis::correct(double z, double r2) {
  const double s = cov(0, 0) + r2;
  const double k0 = cov(0, 0) / s, k1 = cov(1, 0) / s;
  const double y = z - p;
  nis = 0.7 * nis + 0.3 * (y * y / s);
  p += k0 * y;
  v += k1 * y;
  const cv::Matx22d c = cov;
  cov = cv::Matx22d(c(0, 0) - k0 * c(0, 0), c(0, 1) - k0 * c(0, 1), c(1, 0) - k1 * c(0, 0),
                    c(1, 1) - k1 * c(0, 1));
}

void TargetTracker::Axis::adapt(double max_scale) {
  if (nis > 2.0)
    scale = std::min(max_scale, scale * 4.0);
  else if (nis < 1.0)
    scale = std::max(1.0, scale * 0.7);
}

TargetTracker::TargetTracker(TrackParams params, cv::Size frame) : params_(params), frame_(frame) {}

void TargetTracker::reset() {
  const int id = next_id_;
  *this = TargetTracker(params_, frame_);
  next_id_ = id;
}

double TargetTracker::predict_dt(double t_s) const {
  const double dt = t_s - t_;
  return dt > 0 && dt < 10.0 ? dt : params_.default_dt;
}

double TargetTracker::image_q() const {
  const double a = params_.accel_radii * std::max(2.0, state_.radius_px);
  return a * a;
}

int TargetTracker::choose(const std::vector<TrackMeasurement>& candidates, double t_s) const {
  if (!state_.active) return -1;
  const double dt = predict_dt(t_s), q = image_q();
  const double r2 = params_.pixel_noise * params_.pixel_noise;
  int best = -1;
  double best_d = params_.gate;
  for (size_t i = 0; i < candidates.size(); ++i) {
    double d2 = 0;
    for (int k = 0; k < 2; ++k) {
      Axis a = img_[k];
      a.predict(dt, q);
      const double z = k ? candidates[i].image.y : candidates[i].image.x;
      d2 += (z - a.p) * (z - a.p) / a.innovation_sigma2(r2);
    }
    if (std::sqrt(d2) < best_d) best_d = std::sqrt(d2), best = int(i);
  }
  return best;
}

const TrackState& TargetTracker::update(double t_s, const TrackMeasurement* m) {
  const double r2_px = params_.pixel_noise * params_.pixel_noise;
  state_.rejected = false;
  if (!state_.active) {
    if (!m) return state_;
    state_ = TrackState{};
    state_.active = true;
    state_.id = next_id_++;
    for (int k = 0; k < 2; ++k)
      img_[k].init(k ? m->image.y : m->image.x, r2_px, kInitialSpeedPx * kInitialSpeedPx);
    has_pos_ = has_yaw_ = false;
    state_.radius_px = m->radius_px;
  } else {
    const double dt = predict_dt(t_s);
    for (auto& a : img_) a.predict(dt, image_q());
    if (has_pos_)
      for (auto& a : pos_) a.predict(dt, params_.accel_m * params_.accel_m);
    if (has_yaw_) yaw_.predict(dt, std::pow(20.0 * params_.accel_m, 2));  // deg/s^2, loosely

    bool accept = m != nullptr;
    if (m) {
      // A jump: the measurement lies further from the prediction than the
      // prediction's and the measurement's uncertainty allow.
      double d2 = 0;
      for (int k = 0; k < 2; ++k) {
        const double z = k ? m->image.y : m->image.x;
        d2 += (z - img_[k].p) * (z - img_[k].p) / img_[k].innovation_sigma2(r2_px);
      }
      if (has_pos_ && m->pose) {
        double dm = 0;
        for (int k = 0; k < 3; ++k) {
          const double r2 = m->pose->sigma[k] * m->pose->sigma[k];
          dm += std::pow(m->pose->position[k] - pos_[k].p, 2) / pos_[k].innovation_sigma2(r2);
        }
        d2 = std::max(d2, dm * 2.0 / 3.0);
      }
      accept = std::sqrt(d2 / 2.0) <= params_.gate;
      state_.rejected = !accept;
    }
    if (m && !accept) {
      // A jump, or the start of a manoeuvre the steady model did not expect:
      // widen the prediction, so a real one is taken next frame.
      for (auto& a : img_) a.widen(params_.max_accel_scale);
      if (has_pos_)
        for (auto& a : pos_) a.widen(params_.max_accel_scale);
    }
    if (accept) {
      for (int k = 0; k < 2; ++k) {
        img_[k].correct(k ? m->image.y : m->image.x, r2_px);
        img_[k].adapt(params_.max_accel_scale);
      }
      state_.radius_px = 0.5 * (state_.radius_px + m->radius_px);
    }
    if (!accept && ++state_.predicted_frames > params_.max_predicted) {
      // Lost: a fresh track starts on what was seen (a rejected jump included).
      const TrackMeasurement* restart = state_.rejected ? m : nullptr;
      reset();
      return update(t_s, restart);
    }
    if (accept) state_.predicted_frames = 0;
    state_.predicted = !accept;
    if (!accept) m = nullptr;
  }
  t_ = t_s;

  if (m && m->pose) {
    const TargetPose& p = *m->pose;
    for (int k = 0; k < 3; ++k) {
      const double r2 = std::max(1e-8, p.sigma[k] * p.sigma[k]);
      if (has_pos_) {
        pos_[k].correct(p.position[k], r2);
        pos_[k].adapt(params_.max_accel_scale);
      } else
        pos_[k].init(p.position[k], r2, kInitialSpeedM * kInitialSpeedM);
    }
    has_pos_ = true;
    if (p.yaw_deg) {
      const double r2 = std::pow(std::max(kYawNoiseFloor, p.sigma_yaw_deg), 2);
      if (has_yaw_) {
        // Innovation on the circle, so 359 -> 1 is a 2 degree step.
        yaw_.correct(yaw_.p + wrap180(*p.yaw_deg - yaw_.p), r2);
      } else {
        yaw_.init(*p.yaw_deg, r2, kInitialYawRate * kInitialYawRate);
        has_yaw_ = true;
      }
    }
  }
  write_state();
  return state_;
}

void TargetTracker::write_state() {
  state_.image = {img_[0].p, img_[1].p};
  state_.image_velocity = {img_[0].v, img_[1].v};
  state_.image_sigma = {std::sqrt(img_[0].cov(0, 0)), std::sqrt(img_[1].cov(0, 0))};
  state_.image_velocity_sigma = {std::sqrt(img_[0].cov(1, 1)), std::sqrt(img_[1].cov(1, 1))};
  if (has_pos_) {
    state_.position = cv::Vec3d(pos_[0].p, pos_[1].p, pos_[2].p);
    state_.velocity = cv::Vec3d(pos_[0].v, pos_[1].v, pos_[2].v);
    state_.sigma = cv::Vec3d(std::sqrt(pos_[0].cov(0, 0)), std::sqrt(pos_[1].cov(0, 0)), std::sqrt(pos_[2].cov(0, 0)));
  } else {
    state_.position.reset(), state_.velocity.reset(), state_.sigma.reset();
  }
  if (has_yaw_) {
    double y = std::fmod(yaw_.p, 360.0);
    state_.yaw_deg = y < 0 ? y + 360.0 : y;
  } else {
    state_.yaw_deg.reset();
  }

  // Next frame's region: the target's extent around where it will be, plus
  // three sigmas of that prediction.
  const double dt = params_.default_dt;
  Axis next[2] = {img_[0], img_[1]};
  for (auto& a : next) a.predict(dt, image_q());
  const double reach_x = params_.roi_scale * state_.radius_px + 3 * std::sqrt(next[0].cov(0, 0)) + 2;
  const double reach_y = params_.roi_scale * state_.radius_px + 3 * std::sqrt(next[1].cov(0, 0)) + 2;
  cv::Rect roi(cvFloor(next[0].p - reach_x), cvFloor(next[1].p - reach_y), cvCeil(2 * reach_x) + 1,
               cvCeil(2 * reach_y) + 1);
  state_.search = roi;
  if (frame_.area() > 0) roi &= cv::Rect(0, 0, frame_.width, frame_.height);
  state_.roi = roi;
}

}  // namespace vg
