#include "scene/scene.h"

#include "render/pattern_geometry.h"
#include "render/pattern_render.h"

#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <map>
#include <mutex>
#include <stdexcept>
#include <tuple>

namespace vg::media {

namespace {

// Printed paper and ink as a camera sees them: neither pure white nor black.
constexpr float kPaperWhite = 228.f;
constexpr float kInkBlack = 28.f;
// Ground seen through ground_follows_pad: a texture covering +-kGroundExtentD D.
constexpr int kGroundTexturePx = 4096;
constexpr double kGroundExtentD = 12.0;

// Independent random streams from one seed, so adding a draw to one effect
// does not change the others.
uint32_t mix(uint32_t a, uint32_t b) {
  uint32_t h = a * 0x9E3779B1u ^ (b + 0x7F4A7C15u + (a << 6) + (a >> 2));
  h ^= h >> 16;
  h *= 0x85EBCA6Bu;
  h ^= h >> 13;
  h *= 0xC2B2AE35u;
  h ^= h >> 16;
  return h ? h : 1u;
}

enum Stream : uint32_t { kGround = 1, kDistractors, kShadow, kLighting, kNoise };

cv::RNG stream(const SceneParams& p, Stream s, uint32_t extra = 0) {
  return cv::RNG(mix(mix(p.seed, s), extra));
}

// ---- Camera ---------------------------------------------------------------

// Pattern units (u, v) -> image pixels. Pinhole camera, focal = frame width,
// principal point at the frame centre; the pad centre at depth 1 on the ray
// through params.center, its size chosen so that the ring's diameter along
// the tilt axis appears as diameter_px.
cv::Matx33d pad_homography(const SceneParams& p) {
  const double f = p.frame.width;
  const cv::Point2d pp(0.5 * (p.frame.width - 1), 0.5 * (p.frame.height - 1));
  const double depth = 1.0;
  const cv::Vec3d centre((p.center.x - pp.x) / f * depth, (p.center.y - pp.y) / f * depth, depth);
  const double d_world = p.diameter_px * depth / f;

  const double axis_rad = p.tilt_axis_deg * CV_PI / 180.0;
  cv::Matx33d tilt;
  cv::Rodrigues(cv::Vec3d(std::cos(axis_rad), std::sin(axis_rad), 0) * (p.tilt_deg * CV_PI / 180.0),
                tilt);
  // Clockwise in image coordinates (y down) is the usual rotation matrix.
  const double r = p.rotation_deg * CV_PI / 180.0;
  const cv::Matx33d spin(std::cos(r), -std::sin(r), 0, std::sin(r), std::cos(r), 0, 0, 0, 1);

  const cv::Matx33d k(f, 0, pp.x, 0, f, pp.y, 0, 0, 1);
  const cv::Matx33d plane(d_world * tilt(0, 0), d_world * tilt(0, 1), centre[0],
                          d_world * tilt(1, 0), d_world * tilt(1, 1), centre[1],
                          d_world * tilt(2, 0), d_world * tilt(2, 1), centre[2]);
  const cv::Matx33d h = k * plane * spin;

  // The field's corners must stay well in front of the camera.
  const double half = 0.5 * pattern_geometry(p.pattern.value_or(Pattern::Cross)).field_side;
  for (double u : {-half, half})
    for (double v : {-half, half}) {
      const cv::Vec3d q = plane * spin * cv::Vec3d(u, v, 1);
      if (q[2] < 0.1 * depth)
        throw std::invalid_argument("scene: pad too large for its tilt (it reaches behind the camera)");
    }
  return h;
}

cv::Point2d project(const cv::Matx33d& h, cv::Point2d u) {
  const cv::Vec3d q = h * cv::Vec3d(u.x, u.y, 1);
  return {q[0] / q[2], q[1] / q[2]};
}

// Maps texture pixels of a square texture of side `side` covering `extent_d`
// pattern units (centre at side/2, PATTERNS.md's convention) to pattern units.
cv::Matx33d texture_to_pattern(int side, double extent_d) {
  const double units_per_px = extent_d / side;
  return {units_per_px, 0, -0.5 * side * units_per_px, 0, units_per_px, -0.5 * side * units_per_px,
          0, 0, 1};
}

// Image pixels -> pixels of an image `factor` times larger (pixel centres at integers).
cv::Matx33d upscale(int factor) {
  return {double(factor), 0, 0.5 * (factor - 1), 0, double(factor), 0.5 * (factor - 1), 0, 0, 1};
}

// ---- Ground and distractors ----------------------------------------------

// Sum of Gaussian noise octaves; `amplitudes[i]` for blobs of about 2^(i+1) px.
cv::Mat octave_noise(cv::Size size, const std::vector<float>& amplitudes, cv::RNG& rng) {
  cv::Mat sum(size, CV_32F, cv::Scalar(0));
  for (size_t i = 0; i < amplitudes.size(); ++i) {
    const int cell = 1 << (i + 1);
    cv::Mat coarse(size.height / cell + 3, size.width / cell + 3, CV_32F);
    rng.fill(coarse, cv::RNG::NORMAL, 0, amplitudes[i]);
    cv::Mat fine;
    cv::resize(coarse, fine, cv::Size(coarse.cols * cell, coarse.rows * cell), 0, 0, cv::INTER_CUBIC);
    sum += fine(cv::Rect(cell, cell, size.width, size.height));
  }
  return sum;
}

cv::Mat make_ground(Background kind, cv::Size size, cv::RNG& rng) {
  cv::Vec3f base;               // BGR
  std::vector<float> luma_amp;  // per octave, fine to coarse
  cv::Vec3f tint_amp;           // slow colour variation
  switch (kind) {
    case Background::Grass:
      base = {62, 118, 92}, luma_amp = {14, 10, 8, 8, 10, 8}, tint_amp = {6, 12, 8};
      break;
    case Background::Asphalt:
      base = {98, 97, 95}, luma_amp = {13, 6, 3, 3, 5, 4}, tint_amp = {2, 2, 2};
      break;
    case Background::Gravel:
      base = {128, 133, 140}, luma_amp = {10, 18, 10, 4, 4, 6}, tint_amp = {4, 4, 5};
      break;
    case Background::Sand:
      base = {135, 165, 185}, luma_amp = {5, 4, 4, 6, 10, 12}, tint_amp = {4, 5, 6};
      break;
  }
  const cv::Mat luma = octave_noise(size, luma_amp, rng);
  std::vector<cv::Mat> channels(3);
  for (int c = 0; c < 3; ++c) {
    // 8-bit per channel early: a 4096 px ground texture stays small.
    cv::Mat channel = luma + base[c] + octave_noise(size, {0, 0, 0, 0, tint_amp[c], tint_amp[c]}, rng);
    channel.convertTo(channels[c], CV_8U);
  }
  cv::Mat ground;  // CV_8UC3
  cv::merge(channels, ground);
  if (kind == Background::Gravel) {
    // Pebbles: small mid-grey blobs, lighter and darker than the base.
    const int pebbles = size.area() / 60;
    for (int i = 0; i < pebbles; ++i) {
      const cv::Point c(rng.uniform(0, size.width), rng.uniform(0, size.height));
      const cv::Size axes(rng.uniform(1, 4), rng.uniform(1, 4));
      const float g = rng.uniform(85.f, 185.f);
      cv::ellipse(ground, c, axes, rng.uniform(0., 180.), 0, 360, cv::Scalar(g, g, g + 4), -1, cv::LINE_AA);
    }
  }
  // Ground has no black structures that could pass for a ring.
  cv::min(cv::max(ground, cv::Scalar::all(40)), cv::Scalar::all(225), ground);
  return ground;
}

const cv::Mat& pattern_texture(Pattern p, int side) {
  static std::mutex lock;
  static std::map<std::pair<int, int>, cv::Mat> cache;
  std::lock_guard<std::mutex> guard(lock);
  cv::Mat& t = cache[{static_cast<int>(p), side}];
  if (t.empty()) t = render_pattern(p, side);
  return t;
}

std::vector<cv::Point> to_fixed(const std::vector<cv::Point2d>& pts, int shift) {
  std::vector<cv::Point> out;
  for (const auto& q : pts) out.emplace_back(cvRound(q.x * (1 << shift)), cvRound(q.y * (1 << shift)));
  return out;
}

// Things that look a little like a pad: black rings with no cross, plus signs,
// filled triangles, filled and outlined circles; sizes in [min_size, max_size],
// none touching `keep_clear`.
void draw_distractors(cv::Mat& canvas, int count, float min_size, float max_size, cv::Rect2f keep_clear,
                      cv::RNG& rng) {
  constexpr int kShift = 4;
  const double one = 1 << kShift;
  for (int i = 0; i < count; ++i) {
    const double size = min_size * std::pow(max_size / min_size, rng.uniform(0., 1.));
    cv::Point2d c;
    bool placed = false;
    for (int attempt = 0; attempt < 40 && !placed; ++attempt) {
      c = {rng.uniform(0., double(canvas.cols)), rng.uniform(0., double(canvas.rows))};
      const cv::Rect2f box(float(c.x - 0.6 * size), float(c.y - 0.6 * size), float(1.2 * size), float(1.2 * size));
      placed = (box & keep_clear).area() == 0;
    }
    if (!placed) continue;
    const float ink = rng.uniform(15.f, 60.f);
    const cv::Scalar colour(ink, ink, ink);
    const cv::Point fc(cvRound(c.x * one), cvRound(c.y * one));
    const double angle = rng.uniform(0., 360.);
    switch (rng.uniform(0, 5)) {
      case 0: {  // a ring without a cross, maybe on a white disc, maybe tilted
        const double aspect = rng.uniform(0.5, 1.0);
        const cv::Size axes(cvRound(0.5 * size * one), cvRound(0.5 * size * aspect * one));
        if (rng.uniform(0, 2)) {
          const float paper = rng.uniform(190.f, 230.f);
          cv::ellipse(canvas, fc, axes, angle, 0, 360, cv::Scalar(paper, paper, paper), -1, cv::LINE_AA, kShift);
        }
        const int thickness = std::max(1, cvRound(0.08 * size));
        const cv::Size mid(cvRound((0.5 * size - 0.5 * thickness) * one),
                           cvRound((0.5 * size - 0.5 * thickness) * aspect * one));
        cv::ellipse(canvas, fc, mid, angle, 0, 360, colour, thickness, cv::LINE_AA, kShift);
        break;
      }
      case 1: {  // plus sign
        const double a = 0.5 * size, w = rng.uniform(0.08, 0.2) * size;
        std::vector<cv::Point2d> bar1 = {{-a, -w}, {a, -w}, {a, w}, {-a, w}};
        std::vector<cv::Point2d> bar2 = {{-w, -a}, {w, -a}, {w, a}, {-w, a}};
        const double r = angle * CV_PI / 180.0;
        for (auto* bar : {&bar1, &bar2}) {
          for (auto& q : *bar)
            q = c + cv::Point2d(q.x * std::cos(r) - q.y * std::sin(r), q.x * std::sin(r) + q.y * std::cos(r));
          cv::fillPoly(canvas, std::vector<std::vector<cv::Point>>{to_fixed(*bar, kShift)}, colour,
                       cv::LINE_AA, kShift);
        }
        break;
      }
      case 2: {  // filled triangle
        std::vector<cv::Point2d> tri;
        for (int k = 0; k < 3; ++k) {
          const double a = (angle + k * 120 + rng.uniform(-25., 25.)) * CV_PI / 180.0;
          tri.push_back(c + 0.5 * size * cv::Point2d(std::cos(a), std::sin(a)));
        }
        cv::fillPoly(canvas, std::vector<std::vector<cv::Point>>{to_fixed(tri, kShift)}, colour, cv::LINE_AA,
                     kShift);
        break;
      }
      case 3:  // filled circle
        cv::circle(canvas, fc, cvRound(0.5 * size * one), colour, -1, cv::LINE_AA, kShift);
        break;
      default:  // outlined circle
        cv::circle(canvas, fc, cvRound(0.5 * size * one), colour, rng.uniform(1, 4), cv::LINE_AA, kShift);
        break;
    }
  }
}

// The ground in the pad's plane, with its distractors, shared by all frames
// of a video: a texture covering +-kGroundExtentD D around the pad.
const cv::Mat& ground_texture(Background kind, uint32_t seed, int distractors) {
  static std::mutex lock;
  static std::map<std::tuple<int, uint32_t, int>, cv::Mat> cache;
  std::lock_guard<std::mutex> guard(lock);
  cv::Mat& t = cache[{static_cast<int>(kind), seed, distractors}];
  if (t.empty()) {
    cv::RNG ground_rng(mix(seed, kGround)), distractor_rng(mix(seed, kDistractors));
    t = make_ground(kind, cv::Size(kGroundTexturePx, kGroundTexturePx), ground_rng);
    const double px_per_d = kGroundTexturePx / (2 * kGroundExtentD);
    const float c = 0.5f * kGroundTexturePx, clear = float(0.7 * px_per_d);
    draw_distractors(t, distractors, float(0.2 * px_per_d), float(2.5 * px_per_d),
                     cv::Rect2f(c - clear, c - clear, 2 * clear, 2 * clear), distractor_rng);
  }
  return t;
}

// ---- Damage ---------------------------------------------------------------

void apply_shadow(cv::Mat& img, cv::Point2d through, double width, cv::RNG& rng) {
  // A band (a pole's or a building's shadow) crossing the frame through `through`.
  const double a = rng.uniform(0., CV_PI);
  const cv::Point2d dir(std::cos(a), std::sin(a)), across(-dir.y, dir.x);
  const double reach = 2.0 * (img.cols + img.rows);
  const double w0 = width * rng.uniform(0.6, 1.0), w1 = width * rng.uniform(0.6, 1.4);
  // Off-centre, so that an edge of the shadow usually crosses the pad.
  const cv::Point2d offset = across * (rng.uniform(0, 2) ? 1 : -1) * rng.uniform(0.2, 0.6) * width;
  const std::vector<cv::Point2d> band = {through + offset - reach * dir - 0.5 * w0 * across,
                                         through + offset + reach * dir - 0.5 * w1 * across,
                                         through + offset + reach * dir + 0.5 * w1 * across,
                                         through + offset - reach * dir + 0.5 * w0 * across};
  cv::Mat mask(img.size(), CV_32F, cv::Scalar(0));
  cv::fillPoly(mask, std::vector<std::vector<cv::Point>>{to_fixed(band, 4)}, cv::Scalar(1.0), cv::LINE_AA, 4);
  cv::GaussianBlur(mask, mask, cv::Size(0, 0), rng.uniform(2.0, 8.0));
  const float darkening = rng.uniform(0.3f, 0.5f);
  cv::Mat factor = 1.0 - darkening * mask;
  cv::Mat factor3;
  cv::merge(std::vector<cv::Mat>{factor, factor, factor}, factor3);
  cv::multiply(img, factor3, img);
}

void apply_gradient(cv::Mat& img, float strength, cv::RNG& rng) {
  // A linear ramp from (1 - 0.4 s) to (1 + 0.2 s) across the frame.
  const double a = rng.uniform(0., 2 * CV_PI);
  const double dx = std::cos(a), dy = std::sin(a);
  const double span = std::abs(dx) * img.cols + std::abs(dy) * img.rows;
  const double t0 = std::min(0.0, dx * img.cols) + std::min(0.0, dy * img.rows);
  for (int y = 0; y < img.rows; ++y) {
    auto* row = img.ptr<cv::Vec3f>(y);
    for (int x = 0; x < img.cols; ++x) {
      const double t = (dx * x + dy * y - t0) / span;
      row[x] *= static_cast<float>(1.0 - 0.4 * strength + 0.6 * strength * t);
    }
  }
}

void apply_motion_blur(cv::Mat& img, float length, float angle_deg) {
  // Symmetric about the kernel's centre, so the blur moves nothing.
  const int ksize = 2 * static_cast<int>(std::ceil(0.5 * length)) + 1;
  cv::Mat kernel(ksize, ksize, CV_32F, cv::Scalar(0));
  const double a = angle_deg * CV_PI / 180.0;
  const cv::Point2d half = 0.5 * (length - 1) * cv::Point2d(std::cos(a), std::sin(a));
  const cv::Point2d c(0.5 * (ksize - 1), 0.5 * (ksize - 1));
  const auto p0 = to_fixed({c - half}, 4)[0], p1 = to_fixed({c + half}, 4)[0];
  cv::line(kernel, p0, p1, cv::Scalar(1.0), 1, cv::LINE_AA, 4);
  if (cv::sum(kernel)[0] <= 0) kernel.at<float>(ksize / 2, ksize / 2) = 1.f;
  kernel /= cv::sum(kernel)[0];
  cv::filter2D(img, img, -1, kernel, cv::Point(-1, -1), 0, cv::BORDER_REFLECT);
}

}  // namespace

const char* background_label(Background b) {
  switch (b) {
    case Background::Grass: return "grass";
    case Background::Asphalt: return "asphalt";
    case Background::Gravel: return "gravel";
    case Background::Sand: return "sand";
  }
  return "unknown";
}

SceneTruth scene_truth(const SceneParams& p) {
  SceneTruth truth;
  if (!p.pattern) return truth;
  truth.has_pattern = true;
  truth.pattern = *p.pattern;
  const cv::Matx33d h = pad_homography(p);
  const PatternGeometry& g = pattern_geometry(*p.pattern);
  truth.center = project(h, {0, 0});
  if (g.has_heading) {
    const cv::Point2d d = project(h, g.heading_base_mid) - project(h, g.heading_apex);
    double deg = std::atan2(d.x, -d.y) * 180.0 / CV_PI;
    if (deg < 0) deg += 360.0;
    if (deg >= 360.0) deg -= 360.0;
    truth.heading_deg = static_cast<float>(deg);
  }
  // The ring's image is an ellipse; its points sampled densely decide visibility.
  std::vector<cv::Point2f> ring;
  constexpr int kRingPoints = 256;
  truth.ring_visible = true;
  for (int i = 0; i < kRingPoints; ++i) {
    const double a = 2 * CV_PI * i / kRingPoints;
    const cv::Point2d q = project(h, g.ring_outer * cv::Point2d(std::cos(a), std::sin(a)));
    ring.emplace_back(q);
    if (q.x < -0.5 || q.y < -0.5 || q.x > p.frame.width - 0.5 || q.y > p.frame.height - 0.5)
      truth.ring_visible = false;
  }
  const cv::RotatedRect e = cv::fitEllipse(ring);
  truth.radius_px = 0.25f * (e.size.width + e.size.height);
  return truth;
}

Scene render_scene(const SceneParams& p) {
  CV_Assert(p.frame.width > 0 && p.frame.height > 0);
  Scene scene;
  scene.truth = scene_truth(p);
  const cv::Size frame = p.frame;
  // The pad (and a ground in its plane) are warped at 2x, then area-averaged.
  constexpr int kSuper = 2;
  const cv::Size big(frame.width * kSuper, frame.height * kSuper);
  std::optional<cv::Matx33d> h;
  cv::Rect2f pad_box;  // the pad's bounding box in the frame
  if (p.pattern) {
    h = pad_homography(p);
    const double half = 0.5 * pattern_geometry(*p.pattern).field_side;
    std::vector<cv::Point2f> corners;
    for (double u : {-half, half})
      for (double v : {-half, half}) corners.emplace_back(project(*h, {u, v}));
    pad_box = cv::boundingRect(corners);
    pad_box = cv::Rect2f(pad_box.x - 4, pad_box.y - 4, pad_box.width + 8, pad_box.height + 8);
  }

  cv::Mat img;  // CV_32FC3 until the end
  if (p.ground_follows_pad && h) {
    const cv::Matx33d to_pattern = texture_to_pattern(kGroundTexturePx, 2 * kGroundExtentD);
    cv::Mat warped;
    cv::warpPerspective(ground_texture(p.background, p.seed, p.distractors), warped,
                        upscale(kSuper) * (*h) * to_pattern, big, cv::INTER_LINEAR, cv::BORDER_REFLECT);
    cv::resize(warped, img, frame, 0, 0, cv::INTER_AREA);
    img.convertTo(img, CV_32FC3);
  } else {
    cv::RNG ground_rng = stream(p, kGround), distractor_rng = stream(p, kDistractors);
    make_ground(p.background, frame, ground_rng).convertTo(img, CV_32FC3);
    const float largest = 0.3f * std::min(frame.width, frame.height);
    draw_distractors(img, p.distractors, std::min(10.f, largest), largest, pad_box, distractor_rng);
  }

  if (h) {
    // Texture resolution: about one texel per pixel of the 2x canvas, with room for perspective.
    const double needed = 1.2 * p.diameter_px * kSuper * 1.25;
    int side = 512;
    while (side < needed && side < 4096) side *= 2;
    const cv::Mat& tex = pattern_texture(*p.pattern, side);
    const cv::Matx33d m = upscale(kSuper) * (*h) * texture_to_pattern(side, pattern_geometry(*p.pattern).field_side);
    cv::Mat pad_big, alpha_big;
    cv::warpPerspective(tex, pad_big, m, big, cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar(255));
    cv::warpPerspective(cv::Mat(tex.size(), CV_8UC1, cv::Scalar(255)), alpha_big, m, big, cv::INTER_LINEAR,
                        cv::BORDER_CONSTANT, cv::Scalar(0));
    cv::Mat pad, alpha;
    cv::resize(pad_big, pad, frame, 0, 0, cv::INTER_AREA);
    cv::resize(alpha_big, alpha, frame, 0, 0, cv::INTER_AREA);
    for (int y = 0; y < frame.height; ++y) {
      auto* row = img.ptr<cv::Vec3f>(y);
      const uchar* t = pad.ptr<uchar>(y);
      const uchar* a = alpha.ptr<uchar>(y);
      for (int x = 0; x < frame.width; ++x) {
        if (!a[x]) continue;
        const float w = a[x] / 255.f;
        const float ink = kInkBlack + (kPaperWhite - kInkBlack) * (t[x] / 255.f);
        row[x] = (1 - w) * row[x] + w * cv::Vec3f(ink, ink, ink + 2);  // paper a touch blue
      }
    }
  }

  if (p.shadow) {
    cv::RNG rng = stream(p, kShadow);
    const cv::Point2d through = h ? cv::Point2d(scene.truth.center) : cv::Point2d(0.5 * frame.width, 0.5 * frame.height);
    const double size = h ? std::max(pad_box.width, pad_box.height) : 0.3 * std::min(frame.width, frame.height);
    apply_shadow(img, through, rng.uniform(0.3, 0.9) * size, rng);
  }
  if (p.gradient > 0) {
    cv::RNG rng = stream(p, kLighting);
    apply_gradient(img, std::min(p.gradient, 1.f), rng);
  }
  if (p.motion_blur_px > 1) apply_motion_blur(img, p.motion_blur_px, p.motion_angle_deg);
  if (p.blur_sigma > 0) cv::GaussianBlur(img, img, cv::Size(0, 0), p.blur_sigma);
  if (p.noise_sigma > 0) {
    cv::RNG rng = stream(p, kNoise, p.frame_index);
    cv::Mat noise(img.size(), img.type());
    rng.fill(noise, cv::RNG::NORMAL, 0, p.noise_sigma);
    img += noise;
  }
  img.convertTo(scene.image, CV_8UC3);
  if (p.jpeg_quality > 0) {
    std::vector<uchar> bytes;
    cv::imencode(".jpg", scene.image, bytes, {cv::IMWRITE_JPEG_QUALITY, std::clamp(p.jpeg_quality, 1, 100)});
    scene.image = cv::imdecode(bytes, cv::IMREAD_COLOR);
  }
  return scene;
}

std::vector<SceneParams> make_benchmark_set(uint32_t seed, int count, cv::Size frame) {
  std::vector<SceneParams> set;
  const double min_side = std::min(frame.width, frame.height);
  const double largest = 1.3 * frame.height;
  for (int i = 0; i < count; ++i) {
    cv::RNG rng(mix(mix(seed, 0xBE7C4u), static_cast<uint32_t>(i)));
    SceneParams p;
    p.frame = frame;
    p.seed = mix(seed, static_cast<uint32_t>(i) + 0x5EEDu);
    p.pattern = i % 2 ? Pattern::Triangles : Pattern::Cross;
    if (rng.uniform(0., 1.) < 0.08) p.pattern.reset();
    // A fifth of the frames at the smallest sizes, where detectors fail first.
    const double lo = 14.0, hi = rng.uniform(0., 1.) < 0.2 ? 24.0 : largest;
    p.diameter_px = static_cast<float>(lo * std::pow(hi / lo, rng.uniform(0., 1.)));
    p.tilt_deg = static_cast<float>(rng.uniform(0., 60.));
    p.tilt_axis_deg = static_cast<float>(rng.uniform(0., 180.));
    p.rotation_deg = static_cast<float>(rng.uniform(0., 360.));
    if (rng.uniform(0., 1.) < 0.3) p.blur_sigma = static_cast<float>(rng.uniform(0.5, 1.5));
    if (rng.uniform(0., 1.) < 0.15) {
      p.motion_blur_px = static_cast<float>(rng.uniform(2., 7.));
      p.motion_angle_deg = static_cast<float>(rng.uniform(0., 180.));
    }
    if (rng.uniform(0., 1.) < 0.4) p.noise_sigma = static_cast<float>(rng.uniform(2., 8.));
    if (rng.uniform(0., 1.) < 0.4) p.gradient = static_cast<float>(rng.uniform(0.3, 1.0));
    p.shadow = rng.uniform(0., 1.) < 0.2;
    if (rng.uniform(0., 1.) < 0.3) p.jpeg_quality = rng.uniform(40, 91);
    p.distractors = rng.uniform(0, 4);
    p.background = static_cast<Background>(rng.uniform(0, 4));

    // Centre: the whole ring inside the frame unless the pad is close-range large.
    const bool whole_ring = p.diameter_px < 0.9 * min_side;
    for (int attempt = 0;; ++attempt) {
      if (whole_ring) {
        const double m = std::min(0.5 * min_side - 1, 0.6 * p.diameter_px + 2);
        p.center = {float(rng.uniform(m, frame.width - 1 - m)), float(rng.uniform(m, frame.height - 1 - m))};
      } else {
        p.center = {float(rng.uniform(0.25, 0.75) * frame.width), float(rng.uniform(0.25, 0.75) * frame.height)};
      }
      if (!p.pattern || !whole_ring || scene_truth(p).ring_visible) break;
      if (attempt >= 20) {  // strong perspective: shrink until the ring fits
        p.center = {0.5f * (frame.width - 1), 0.5f * (frame.height - 1)};
        while (!scene_truth(p).ring_visible) p.diameter_px *= 0.97f;
        break;
      }
    }
    set.push_back(p);
  }
  return set;
}

std::vector<SceneParams> make_approach_sequence(Pattern pattern, int frames, cv::Size frame, uint32_t seed) {
  std::vector<SceneParams> seq;
  const double start = 40.0, end = 1.25 * std::max(frame.width, frame.height);
  for (int i = 0; i < frames; ++i) {
    const double t = frames > 1 ? double(i) / (frames - 1) : 0.0;
    const double ease = t * t * (3 - 2 * t);
    SceneParams p;
    p.frame = frame;
    p.pattern = pattern;
    p.seed = seed;
    p.frame_index = static_cast<uint32_t>(i);
    p.ground_follows_pad = true;
    p.background = pattern == Pattern::Triangles ? Background::Grass : Background::Asphalt;
    // Exponential growth reads as a steady descent.
    p.diameter_px = static_cast<float>(start * std::pow(end / start, t));
    p.center = {float(frame.width * (0.30 + 0.22 * ease + 0.03 * std::sin(2 * CV_PI * 1.5 * t))),
                float(frame.height * (0.35 + 0.17 * ease + 0.03 * std::cos(2 * CV_PI * t)))};
    p.rotation_deg = static_cast<float>(20.0 + 50.0 * t);
    p.tilt_deg = static_cast<float>(22.0 - 16.0 * t);
    p.tilt_axis_deg = static_cast<float>(30.0 + 20.0 * t);
    p.noise_sigma = 2.5f;
    p.gradient = 0.3f;
    p.distractors = 4;
    // Two gusts shake the camera: motion blur rising and falling.
    for (auto [from, to, peak] : {std::tuple{0.45, 0.55, 7.0}, std::tuple{0.78, 0.84, 5.0}}) {
      if (t > from && t < to) {
        p.motion_blur_px = static_cast<float>(peak * std::sin(CV_PI * (t - from) / (to - from)));
        p.motion_angle_deg = 25.f;
      }
    }
    seq.push_back(p);
  }
  return seq;
}

}  // namespace vg::media
