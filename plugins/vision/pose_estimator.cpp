#include "pose_estimator.h"

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <stdexcept>

namespace vg {

namespace {

constexpr double kDeg = CV_PI / 180.0;
// PATTERNS.md: ring radii in units of D.
constexpr double kRingOuter = 0.50;
constexpr double kRingInner = 0.42;

double wrap360(double deg) {
  deg = std::fmod(deg, 360.0);
  if (deg < 0) deg += 360.0;
  return deg >= 360.0 ? 0.0 : deg;
}

cv::Vec3d unit(const cv::Vec3d& v) { return v / cv::norm(v); }

// Isosceles triangle, apex first, axis `axis_deg` clockwise from up (as media/'s renderer).
void add_isosceles(std::vector<cv::Point2d>& out, cv::Point2d apex, double axis_deg, double leg,
                   double base) {
  const double half = 0.5 * base, height = std::sqrt(leg * leg - half * half);
  const cv::Point2d axis(std::sin(axis_deg * kDeg), -std::cos(axis_deg * kDeg));
  const cv::Point2d across(-axis.y, axis.x);
  const cv::Point2d mid = apex + height * axis;
  out.push_back(apex);
  out.push_back(mid + half * across);
  out.push_back(mid - half * across);
}

// The ellipse as a conic matrix C (p^T C p = 0 for pixel points p = (x, y, 1)).
cv::Matx33d conic_of(const cv::RotatedRect& e) {
  const double th = e.angle * kDeg, c = std::cos(th), s = std::sin(th);
  const double a = 0.5 * e.size.width, b = 0.5 * e.size.height;
  const cv::Matx22d r(c, -s, s, c);
  const cv::Matx22d m = r * cv::Matx22d(1 / (a * a), 0, 0, 1 / (b * b)) * r.t();
  const cv::Vec2d ctr(e.center.x, e.center.y);
  const cv::Vec2d mc = m * ctr;
  return {m(0, 0), m(0, 1), -mc[0], m(1, 0), m(1, 1), -mc[1], -mc[0], -mc[1], ctr.dot(mc) - 1};
}

// Orthonormal rotation whose columns are right, down, normal, from the
// normal and the pattern's up direction (any vector not along the normal).
cv::Matx33d frame_from(const cv::Vec3d& normal, const cv::Vec3d& up_hint) {
  const cv::Vec3d w = unit(normal);
  const cv::Vec3d up = unit(up_hint - up_hint.dot(w) * w);
  const cv::Vec3d v = -up;
  const cv::Vec3d u = v.cross(w);
  return {u[0], v[0], w[0], u[1], v[1], w[1], u[2], v[2], w[2]};
}

// A ray's point on the plane n.X = n.p0.
cv::Vec3d on_plane(const cv::Point2d& normalized, const cv::Vec3d& n, const cv::Vec3d& p0) {
  const cv::Vec3d ray(normalized.x, normalized.y, 1.0);
  return ray * (n.dot(p0) / n.dot(ray));
}

// Greedy one-to-one matching of the model's points, mapped by `map`, to the
// nearest image points within `tol`.
template <typename Map>
std::vector<std::pair<int, int>> match_points(const std::vector<cv::Point2d>& model,
                                              const std::vector<cv::Point2f>& image, Map map,
                                              double tol, double* cost = nullptr) {
  std::vector<std::pair<int, int>> pairs;
  std::vector<double> best_d(image.size(), 1e30);
  std::vector<int> best_model(image.size(), -1);
  for (size_t m = 0; m < model.size(); ++m) {
    const cv::Point2d q = map(model[m]);
    int best = -1;
    double bd = tol * tol;
    for (size_t i = 0; i < image.size(); ++i) {
      const double dx = image[i].x - q.x, dy = image[i].y - q.y, d2 = dx * dx + dy * dy;
      if (d2 < bd) bd = d2, best = int(i);
    }
    if (best >= 0 && bd < best_d[size_t(best)]) best_d[size_t(best)] = bd, best_model[size_t(best)] = int(m);
  }
  double sum = 0;
  for (size_t i = 0; i < image.size(); ++i)
    if (best_model[i] >= 0) pairs.emplace_back(best_model[i], int(i)), sum += best_d[i];
  if (cost) *cost = sum / (tol * tol);
  return pairs;
}

}  // namespace

// ---- camera -----------------------------------------------------------------

CameraModel CameraModel::pinhole(cv::Size frame, double focal_px) {
  CameraModel c;
  c.image_size = frame;
  c.matrix = {focal_px, 0, 0.5 * (frame.width - 1), 0, focal_px, 0.5 * (frame.height - 1), 0, 0, 1};
  return c;
}

CameraModel CameraModel::scaled_to(cv::Size frame) const {
  if (frame == image_size || !valid()) return *this;
  CameraModel c = *this;
  const double sx = double(frame.width) / image_size.width, sy = double(frame.height) / image_size.height;
  // Pixel centres at integers: x' = sx (x + 0.5) - 0.5.
  c.matrix(0, 0) *= sx;
  c.matrix(0, 1) *= sx;
  c.matrix(0, 2) = sx * (matrix(0, 2) + 0.5) - 0.5;
  c.matrix(1, 1) *= sy;
  c.matrix(1, 2) = sy * (matrix(1, 2) + 0.5) - 0.5;
  c.image_size = frame;
  return c;
}

std::vector<cv::Point2d> CameraModel::normalize(const std::vector<cv::Point2f>& pixels) const {
  std::vector<cv::Point2d> out;
  if (pixels.empty()) return out;
  std::vector<cv::Point2d> in(pixels.begin(), pixels.end());
  cv::undistortPoints(in, out, cv::Mat(matrix), cv::Mat(distortion));
  return out;
}

cv::Point2d CameraModel::project(const cv::Vec3d& point) const {
  std::vector<cv::Point3d> obj{cv::Point3d(point[0], point[1], point[2])};
  std::vector<cv::Point2d> img;
  cv::projectPoints(obj, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), cv::Mat(matrix), cv::Mat(distortion), img);
  return img[0];
}

std::optional<CameraModel> read_camera_model(const std::string& path, std::string* error) {
  auto fail = [&](const std::string& why) -> std::optional<CameraModel> {
    if (error) *error = path + ": " + why;
    return std::nullopt;
  };
  if (!std::ifstream(path).good()) return fail("cannot be read");
  cv::FileStorage fs;
  try {
    if (!fs.open(path, cv::FileStorage::READ)) return fail("cannot be read as a calibration file");
  } catch (const cv::Exception& e) {
    return fail(std::string("not a calibration file (") + e.what() + ")");
  }
  CameraModel c;
  cv::Mat k, d;
  fs["camera_matrix"] >> k;
  fs["distortion_coefficients"] >> d;
  int w = 0, h = 0;
  fs["image_width"] >> w;
  fs["image_height"] >> h;
  if (k.rows != 3 || k.cols != 3) return fail("no 3x3 camera_matrix");
  if (w <= 0 || h <= 0) return fail("no image_width and image_height");
  k.convertTo(k, CV_64F);
  c.matrix = cv::Matx33d(k.ptr<double>());
  if (!d.empty()) {
    d.convertTo(d, CV_64F);
    d = d.reshape(1, 1);
    c.distortion.assign(d.ptr<double>(), d.ptr<double>() + d.cols);
  }
  c.image_size = {w, h};
  if (!c.valid()) return fail("camera_matrix has no positive focal length");
  return c;
}

// ---- model ------------------------------------------------------------------

std::vector<cv::Point2d> pattern_model_points(Pattern p) {
  std::vector<cv::Point2d> pts;
  if (p == Pattern::Triangles) {
    add_isosceles(pts, {0, 0}, 0.0, 0.34, 0.17);
    for (double axis : {135.0, 225.0})
      add_isosceles(pts, 0.08 * cv::Point2d(std::sin(axis * kDeg), -std::cos(axis * kDeg)), axis, 0.22, 0.11);
  } else {
    const double a = 0.32, w = 0.07;  // half the bar's length and width
    pts = {{-w, -w}, {w, -w}, {w, w}, {-w, w},
           {-w, -a}, {w, -a}, {a, -w}, {a, w}, {w, a}, {-w, a}, {-a, w}, {-a, -w}};
  }
  return pts;
}

const char* pose_source_name(PoseSource s) { return s == PoseSource::Ring ? "ring" : "figure"; }

double yaw_from_rotation(const cv::Matx33d& r) {
  // The page's up is -v.
  return wrap360(std::atan2(-r(0, 1), r(1, 1)) / kDeg);
}

// ---- pose -------------------------------------------------------------------

PoseEstimator::PoseEstimator(CameraModel camera, PoseParams params)
    : camera_(std::move(camera)), params_(params) {
  if (!camera_.valid()) throw std::invalid_argument("pose: the camera model is not valid");
  if (!(params_.diameter_m > 0)) throw std::invalid_argument("pose: the pattern diameter must be > 0 m");
  if (!(params_.pixel_noise > 0)) throw std::invalid_argument("pose: pixel noise must be > 0");
}

std::optional<TargetPose> PoseEstimator::estimate(const Detection& d, const Ellipse* ring,
                                                  const std::vector<cv::Point2f>& figure_points,
                                                  const TargetPose* prior) const {
  std::optional<TargetPose> by_ring = ring ? from_ring(d, *ring) : std::nullopt;
  if (by_ring && prior && std::abs(by_ring->distance() - prior->distance()) < 0.05 * prior->distance())
    return by_ring;
  std::optional<TargetPose> by_figure = from_figure(d, figure_points, ring ? ring->mean_radius() / kRingOuter : 0);
  if (!by_ring || !by_figure) return by_ring ? by_ring : by_figure;
  const double gap = std::abs(by_ring->distance() - by_figure->distance());
  const double spread = std::hypot(cv::norm(by_ring->sigma), cv::norm(by_figure->sigma));
  return gap > 3 * spread && gap > 0.02 * by_figure->distance() ? by_figure : by_ring;
}

std::optional<TargetPose> PoseEstimator::from_ring(const Detection& d, const Ellipse& ring) const {
  // The ring's middle (between its outer and inner edges) when the hole was
  // seen: a threshold that grows or shrinks the ink moves both edges by the
  // same amount in opposite directions, so their mean does not move.
  double radius_d = kRingOuter, scale = 1.0;
  const double outer = ring.mean_radius();
  if (ring.inner_radius > 0.6 * outer && ring.inner_radius < outer) {
    scale = 0.5 * (outer + ring.inner_radius) / outer;
    radius_d = 0.5 * (kRingOuter + kRingInner);
  }
  const double radius_m = radius_d * params_.diameter_m;

  // The ring through the lens: sample it, undistort the samples, refit.
  constexpr int kSamples = 72;
  std::vector<cv::Point2f> edge;
  const cv::RotatedRect r(ring.center, cv::Size2f(float(ring.axes.width * scale), float(ring.axes.height * scale)),
                          ring.angle_deg);
  const double th = ring.angle_deg * kDeg;
  for (int i = 0; i < kSamples; ++i) {
    const double a = 2 * CV_PI * i / kSamples;
    const double x = 0.5 * r.size.width * std::cos(a), y = 0.5 * r.size.height * std::sin(a);
    edge.emplace_back(float(r.center.x + x * std::cos(th) - y * std::sin(th)),
                      float(r.center.y + x * std::sin(th) + y * std::cos(th)));
  }
  cv::RotatedRect undistorted = r;
  if (!camera_.distortion.empty()) {
    std::vector<cv::Point2f> flat;
    cv::undistortPoints(edge, flat, cv::Mat(camera_.matrix), cv::Mat(camera_.distortion), cv::noArray(),
                        cv::Mat(camera_.matrix));
    undistorted = cv::fitEllipse(flat);
  }
  if (undistorted.size.width < 2 || undistorted.size.height < 2) return std::nullopt;

  // The cone through the ring: X^T Q X = 0 in camera coordinates.
  cv::Matx33d q = camera_.matrix.t() * conic_of(undistorted) * camera_.matrix;
  cv::Matx31d values;
  cv::Matx33d vectors;  // rows
  cv::eigen(q, values, vectors);
  // Two eigenvalues of one sign, one of the other: make the pair positive.
  if (values(1) < 0) q = -q, cv::eigen(q, values, vectors);
  const double l1 = values(0), l2 = values(1), l3 = values(2);
  if (!(l1 >= l2 && l2 > 0 && l3 < 0)) return std::nullopt;
  const cv::Vec3d v1(vectors(0, 0), vectors(0, 1), vectors(0, 2));
  const cv::Vec3d v3(vectors(2, 0), vectors(2, 1), vectors(2, 2));
  const double along = std::sqrt((l1 - l2) / (l1 - l3)), across = std::sqrt((l2 - l3) / (l1 - l3));
  const cv::Matx33d q_inv = q.inv();

  struct Candidate {
    cv::Vec3d normal, center;
    cv::Point2d image;
  };
  Candidate cand[2];
  for (int k = 0; k < 2; ++k) {
    cv::Vec3d n = unit((k ? -along : along) * v1 + across * v3);
    cv::Vec3d m = q_inv * n;  // the centre's direction: the pole of the plane's vanishing line
    if (m[2] < 0) m = -m;
    if (n.dot(m) < 0) n = -n;  // the normal points away from the camera
    // Radius: for e in the plane, (m + rho e) on the cone gives rho^2 = -m'Qm / e'Qe.
    const cv::Vec3d e1 = unit(n.cross(std::abs(n[0]) < 0.9 ? cv::Vec3d(1, 0, 0) : cv::Vec3d(0, 1, 0)));
    const cv::Vec3d e2 = n.cross(e1);
    const double eqe = 0.5 * ((q * e1).dot(e1) + (q * e2).dot(e2));
    const double mqm = (q * m).dot(m);
    if (!(eqe > 0) || !(mqm < 0)) return std::nullopt;
    const double s = radius_m / std::sqrt(-mqm / eqe);
    cand[k] = {n, s * m, camera_.project(s * m)};
  }
  const cv::Point2d seen(d.center);
  const int pick = cv::norm(cand[1].image - seen) < cv::norm(cand[0].image - seen) ? 1 : 0;
  const Candidate& c = cand[pick];

  TargetPose pose;
  pose.source = PoseSource::Ring;
  pose.ambiguity_px = cv::norm(cand[0].image - cand[1].image);
  // The figure's centre is measured to a fraction of a pixel and shares no
  // threshold bias with the ring: take the centre on its ray, in the ring's plane.
  const std::vector<cv::Point2d> centre_n = camera_.normalize({d.center});
  pose.position = on_plane(centre_n[0], c.normal, c.center);
  if (!(pose.position[2] > 0)) return std::nullopt;

  // Heading: a point along the detection's heading, onto the plane.
  // Without one (the cross), image up stands in: yaw_deg stays unset.
  cv::Vec3d up_hint(0, -1, 0);
  if (d.heading_deg) {
    const double h = *d.heading_deg * kDeg, reach = 0.3 * outer;
    const cv::Point2f ahead = d.center + cv::Point2f(float(reach * std::sin(h)), float(-reach * std::cos(h)));
    const std::vector<cv::Point2d> ahead_n = camera_.normalize({ahead});
    up_hint = on_plane(ahead_n[0], c.normal, pose.position) - pose.position;
  }
  pose.rotation = frame_from(c.normal, up_hint);
  if (d.heading_deg) pose.yaw_deg = yaw_from_rotation(pose.rotation);

  // Uncertainty: the centre's pixel noise across the line of sight, the
  // radius's along it (distance ~ 1 / radius), through the ray's Jacobian.
  const double f = 0.5 * (camera_.matrix(0, 0) + camera_.matrix(1, 1));
  const double dist = cv::norm(pose.position);
  const double radius_px = outer * scale;
  const double s_along = dist * params_.pixel_noise * params_.radius_noise_factor / radius_px;
  const double s_across = dist * params_.pixel_noise / f;
  const cv::Vec3d ray = pose.position / dist;
  const cv::Matx33d cov = s_along * s_along * ray * ray.t() +
                          s_across * s_across * (cv::Matx33d::eye() - ray * ray.t());
  pose.sigma = {std::sqrt(cov(0, 0)), std::sqrt(cov(1, 1)), std::sqrt(cov(2, 2))};
  // Heading from the heading triangle's edges (about 0.33 D long).
  pose.sigma_yaw_deg = std::atan2(params_.pixel_noise, 0.66 * outer) / kDeg;
  return pose;
}

std::optional<TargetPose> PoseEstimator::from_figure(const Detection& d,
                                                     const std::vector<cv::Point2f>& figure_points,
                                                     double scale_hint) const {
  const std::vector<cv::Point2d> model = pattern_model_points(d.pattern);
  const bool triangles = d.pattern == Pattern::Triangles;
  const size_t min_matches = triangles ? 5 : 4;
  if (figure_points.size() < min_matches) return std::nullopt;

  // 1. A similarity (the centre fixed at the detection's, scale and rotation
  // searched) that lands the most model points on image points.
  const cv::Size frame = camera_.image_size;
  const double s_min = scale_hint > 0 ? 0.7 * scale_hint : 20.0;
  const double s_max = scale_hint > 0 ? 1.4 * scale_hint : 4.0 * std::max(frame.width, frame.height);
  // The best rotation at each scale; then the scales by matches, fewest
  // residuals first. A wrong similarity can match many points (the frame's
  // edge cuts the figure at close range): the PnP's reprojection decides, and
  // the next candidate is tried.
  struct Candidate {
    std::vector<std::pair<int, int>> pairs;
    double cost = 1e30, scale = 0;
  };
  std::vector<Candidate> candidates;
  std::vector<double> rotations;
  if (triangles && d.heading_deg) {
    for (int k = -4; k <= 4; ++k) rotations.push_back(*d.heading_deg + 2.0 * k);
  } else {
    for (int k = 0; k < 45; ++k) rotations.push_back(2.0 * k);
  }
  for (double s = s_min; s < s_max; s *= 1.03) {
    const double tol = std::max(2.5, 0.03 * s);
    Candidate here;
    here.scale = s;
    for (double rot : rotations) {
      const double c = std::cos(rot * kDeg), sn = std::sin(rot * kDeg);
      double cost = 0;
      auto pairs = match_points(model, figure_points, [&](cv::Point2d m) {
        return cv::Point2d(d.center) + s * cv::Point2d(c * m.x - sn * m.y, sn * m.x + c * m.y);
      }, tol, &cost);
      if (pairs.size() > here.pairs.size() || (pairs.size() == here.pairs.size() && cost < here.cost))
        here.pairs = std::move(pairs), here.cost = cost;
    }
    if (here.pairs.size() >= min_matches) candidates.push_back(std::move(here));
  }
  std::sort(candidates.begin(), candidates.end(), [](const Candidate& x, const Candidate& y) {
    return x.pairs.size() != y.pairs.size() ? x.pairs.size() > y.pairs.size() : x.cost < y.cost;
  });
  std::vector<double> tried;
  for (const Candidate& c : candidates) {
    bool near = false;
    for (double t : tried) near = near || std::abs(c.scale / t - 1.0) < 0.08;
    if (near) continue;
    if (auto pose = figure_pose(d, figure_points, c.pairs, c.scale)) return pose;
    tried.push_back(c.scale);
    if (tried.size() >= 4) break;
  }
  return std::nullopt;
}

std::optional<TargetPose> PoseEstimator::figure_pose(const Detection& d, const std::vector<cv::Point2f>& figure_points,
                                                      const std::vector<std::pair<int, int>>& best,
                                                      double best_scale) const {
  const std::vector<cv::Point2d> model = pattern_model_points(d.pattern);
  const bool triangles = d.pattern == Pattern::Triangles;
  const size_t min_matches = triangles ? 5 : 4;

  // 2. PnP on the matches, then once more on everything the pose projects near.
  auto object_of = [&](int m) {
    return cv::Point3d(model[size_t(m)].x * params_.diameter_m, model[size_t(m)].y * params_.diameter_m, 0);
  };
  auto solve = [&](const std::vector<std::pair<int, int>>& pairs, cv::Vec3d& rvec, cv::Vec3d& tvec,
                   bool refine) {
    std::vector<cv::Point3d> obj;
    std::vector<cv::Point2d> img;
    for (auto [m, i] : pairs) obj.push_back(object_of(m)), img.emplace_back(figure_points[size_t(i)]);
    if (refine) {
      cv::solvePnPRefineLM(obj, img, cv::Mat(camera_.matrix), cv::Mat(camera_.distortion), rvec, tvec);
      return true;
    }
    std::vector<cv::Mat> rvecs, tvecs;
    std::vector<double> errors;
    const int n = cv::solvePnPGeneric(obj, img, cv::Mat(camera_.matrix), cv::Mat(camera_.distortion), rvecs,
                                      tvecs, false, cv::SOLVEPNP_IPPE, cv::noArray(), cv::noArray(), errors);
    if (n < 1) return false;
    int k = 0;
    for (int j = 1; j < n; ++j)
      if (errors[size_t(j)] < errors[size_t(k)]) k = j;
    rvec = cv::Vec3d(rvecs[size_t(k)]);
    tvec = cv::Vec3d(tvecs[size_t(k)]);
    return true;
  };
  cv::Vec3d rvec, tvec;
  if (!solve(best, rvec, tvec, false)) return std::nullopt;
  std::vector<cv::Point3d> all_obj;
  for (size_t m = 0; m < model.size(); ++m) all_obj.push_back(object_of(int(m)));
  std::vector<cv::Point2d> projected;
  cv::projectPoints(all_obj, rvec, tvec, cv::Mat(camera_.matrix), cv::Mat(camera_.distortion), projected);
  std::vector<std::pair<int, int>> rematched =
      match_points(projected, figure_points, [](cv::Point2d p) { return p; }, 3.0);
  if (rematched.size() < min_matches) rematched = best;
  solve(rematched, rvec, tvec, true);

  // Reprojection, and the covariance from the projection's Jacobian.
  std::vector<cv::Point3d> obj;
  std::vector<cv::Point2d> img;
  for (auto [m, i] : rematched) obj.push_back(object_of(m)), img.emplace_back(figure_points[size_t(i)]);
  cv::Mat jacobian;
  cv::projectPoints(obj, rvec, tvec, cv::Mat(camera_.matrix), cv::Mat(camera_.distortion), projected, jacobian);
  double sq = 0;
  for (size_t i = 0; i < img.size(); ++i) sq += std::pow(cv::norm(projected[i] - img[i]), 2);
  const double rms = std::sqrt(sq / double(img.size()));
  // 3 px, or 0.5% of the figure's size at close range (the corners of a
  // figure 600 px across are found to a few pixels).
  if (rms > std::max(3.0, 0.005 * best_scale) || !(tvec[2] > 0)) return std::nullopt;

  TargetPose pose;
  pose.source = PoseSource::Figure;
  pose.reprojection_px = rms;
  cv::Matx33d rot;
  cv::Rodrigues(rvec, rot);
  pose.rotation = rot;
  pose.position = tvec;
  if (triangles) pose.yaw_deg = yaw_from_rotation(rot);
  const cv::Mat j6 = jacobian.colRange(0, 6);
  cv::Mat info = j6.t() * j6;
  // The residuals say how noisy these points really were (or that one was
  // matched wrong): never claim better than they show.
  const double dof = std::max(1.0, 2.0 * double(img.size()) - 6.0);
  const double noise = std::max(params_.pixel_noise, rms * std::sqrt(2.0 * double(img.size()) / dof));
  cv::Mat cov = info.inv(cv::DECOMP_SVD) * (noise * noise);
  pose.sigma = {std::sqrt(cov.at<double>(3, 3)), std::sqrt(cov.at<double>(4, 4)), std::sqrt(cov.at<double>(5, 5))};
  const cv::Vec3d n = pose.normal();
  const cv::Matx33d cov_r(cov(cv::Rect(0, 0, 3, 3)).clone().ptr<double>());
  pose.sigma_yaw_deg = std::sqrt(std::max(0.0, (cov_r * n).dot(n))) / kDeg;
  return pose;
}

}  // namespace vg
