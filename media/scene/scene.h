// Synthetic landing scenes with exact ground truth: a printed pad seen by a
// pinhole camera over textured ground, with the usual image damage.
#pragma once

#include "vision/types.h"

#include <opencv2/core.hpp>

#include <cstdint>
#include <optional>
#include <vector>

namespace vg::media {

// Ground texture under the pad: mid-grey multi-scale noise, never black.
enum class Background { Grass, Asphalt, Gravel, Sand };

const char* background_label(Background b);

struct SceneParams {
  cv::Size frame{640, 480};
  std::optional<Pattern> pattern = Pattern::Triangles;  // nullopt: no pad, distractors only
  float diameter_px = 120.f;  // apparent ring diameter at the centre, along the tilt axis
  cv::Point2f center{319.5f, 239.5f};  // where the pattern centre appears
  float rotation_deg = 0.f;   // in-plane, clockwise; the heading when tilt is 0
  float tilt_deg = 0.f;       // angle between the pad's normal and the optical axis
  float tilt_axis_deg = 0.f;  // the axis the pad tilts about, clockwise from image +x
  float blur_sigma = 0.f;     // Gaussian blur, pixels (0 = none)
  float motion_blur_px = 0.f; // length of a linear motion blur (0 = none)
  float motion_angle_deg = 0.f;
  float noise_sigma = 0.f;    // additive Gaussian noise, grey levels
  float gradient = 0.f;       // lighting ramp strength 0..1: 1 multiplies by 0.6..1.2
  bool shadow = false;        // a soft cast shadow crossing the pad
  int jpeg_quality = 0;       // encode/decode at this quality (0 = none)
  int distractors = 0;        // rings without a cross, plus signs, triangles, discs
  Background background = Background::Grass;
  // The ground lies in the pad's plane and moves with it (videos); otherwise
  // it is flat in the image.
  bool ground_follows_pad = false;
  uint32_t seed = 1;          // everything random in the scene derives from it
  uint32_t frame_index = 0;   // varies the sensor noise between frames of one video
};

struct SceneTruth {
  bool has_pattern = false;
  Pattern pattern = Pattern::Cross;
  cv::Point2f center;                // image of the pattern centre (not the ellipse centre)
  std::optional<float> heading_deg;  // triangles: clockwise from image up, [0, 360)
  float radius_px = 0.f;             // mean radius of the projected outer ring's ellipse
  bool ring_visible = false;         // the whole outer ring is inside the frame
};

struct Scene {
  cv::Mat image;  // BGR, CV_8UC3
  SceneTruth truth;
};

// The truth alone: geometry only, no rendering (cheap).
SceneTruth scene_truth(const SceneParams& params);

Scene render_scene(const SceneParams& params);

// A fixed quality set for benchmarks: the same (seed, count, frame) always
// gives the same scenes. Both patterns alternate, ~8% frames have no pad,
// diameters from 14 px to 1.3x the frame height (a good share under 24 px),
// tilt 0..60, any rotation, damage on a fraction of the frames each.
std::vector<SceneParams> make_benchmark_set(uint32_t seed, int count, cv::Size frame);

// A smooth approach and fly-over: the pad grows from ~40 px to larger than the
// frame while rotating slowly and drifting, mild tilt, a gust of motion blur.
std::vector<SceneParams> make_approach_sequence(Pattern pattern, int frames, cv::Size frame,
                                                uint32_t seed = 7);

}  // namespace vg::media
