// vguide-render: printable landing patterns, synthetic scenes with ground
// truth, benchmark sets and approach videos (as PNG frames + truth.jsonl).
#include "render/pattern_geometry.h"
#include "render/pattern_render.h"
#include "scene/scene.h"

#include <opencv2/imgcodecs.hpp>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>

namespace fs = std::filesystem;
using namespace vg;
using namespace vg::media;

namespace {

constexpr const char* kUsage = R"(usage:
  vguide-render pattern --pattern cross|triangles --format png|svg|pdf --out FILE
                        [--size PX (png, default 1200)] [--diameter-mm MM (svg/pdf, default 180)]
  vguide-render scene   --pattern cross|triangles|none --out FILE.png
                        [--width 640] [--height 480] [--diameter 120] [--x PX] [--y PX]
                        [--rotation 0] [--tilt 0] [--tilt-axis 0] [--blur SIGMA]
                        [--motion-blur PX] [--motion-angle DEG] [--noise SIGMA]
                        [--gradient 0..1] [--shadow] [--jpeg QUALITY] [--distractors N]
                        [--background grass|asphalt|gravel|sand] [--seed 1]
                        prints the truth as JSON on stdout
  vguide-render set     --out DIR [--count 500] [--seed 1] [--width 640] [--height 480]
                        writes DIR/00000.png ... and DIR/truth.jsonl
  vguide-render video   --pattern cross|triangles --out DIR [--frames 150]
                        [--width 640] [--height 480] [--seed 7]
                        an approach at 30 fps: DIR/00000.png ... and DIR/truth.jsonl (with pts_ns)
)";

struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// --name value options; names in `flags` take no value.
class Options {
 public:
  Options(int argc, char** argv, const std::set<std::string>& allowed, const std::set<std::string>& flags) {
    for (int i = 2; i < argc; ++i) {
      const std::string arg = argv[i];
      if (arg.rfind("--", 0) != 0) throw UsageError("unexpected argument '" + arg + "'");
      const std::string name = arg.substr(2);
      if (!allowed.count(name) && !flags.count(name)) throw UsageError("unknown option '" + arg + "'");
      if (flags.count(name)) {
        values_[name] = "1";
        continue;
      }
      if (i + 1 >= argc) throw UsageError("option '" + arg + "' needs a value");
      values_[name] = argv[++i];
    }
  }
  bool has(const std::string& name) const { return values_.count(name) > 0; }
  std::string text(const std::string& name, const std::string& fallback = "") const {
    auto it = values_.find(name);
    return it == values_.end() ? fallback : it->second;
  }
  std::string required(const std::string& name) const {
    if (!has(name)) throw UsageError("missing --" + name);
    return text(name);
  }
  double number(const std::string& name, double fallback) const {
    if (!has(name)) return fallback;
    const std::string& s = values_.at(name);
    char* end = nullptr;
    const double v = std::strtod(s.c_str(), &end);
    if (s.empty() || *end) throw UsageError("--" + name + " needs a number, got '" + s + "'");
    return v;
  }
  int integer(const std::string& name, int fallback, int min_value) const {
    const double v = number(name, fallback);
    if (v != static_cast<int>(v) || v < min_value)
      throw UsageError("--" + name + " needs a whole number >= " + std::to_string(min_value));
    return static_cast<int>(v);
  }

 private:
  std::map<std::string, std::string> values_;
};

std::optional<Pattern> parse_pattern(const std::string& name, bool allow_none) {
  if (name == "cross") return Pattern::Cross;
  if (name == "triangles") return Pattern::Triangles;
  if (allow_none && name == "none") return std::nullopt;
  throw UsageError("--pattern must be cross" + std::string(allow_none ? ", triangles or none" : " or triangles") +
                   ", got '" + name + "'");
}

Background parse_background(const std::string& name) {
  for (Background b : {Background::Grass, Background::Asphalt, Background::Gravel, Background::Sand})
    if (name == background_label(b)) return b;
  throw UsageError("--background must be grass, asphalt, gravel or sand, got '" + name + "'");
}

cv::Size parse_frame(const Options& o) { return {o.integer("width", 640, 16), o.integer("height", 480, 16)}; }

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3f", v);
  return buf;
}

// One frame's truth as a JSON object (names as in PATTERNS.md, plus how it was made).
std::string truth_json(const SceneParams& p, const SceneTruth& t, std::optional<int> frame,
                       const std::string& file, std::optional<long long> pts_ns) {
  std::ostringstream s;
  s << '{';
  if (frame) s << "\"frame\":" << *frame << ',';
  if (pts_ns) s << "\"pts_ns\":" << *pts_ns << ',';
  if (!file.empty()) s << "\"file\":\"" << file << "\",";
  s << "\"width\":" << p.frame.width << ",\"height\":" << p.frame.height << ",\"pattern\":";
  if (t.has_pattern) {
    s << '"' << pattern_label(t.pattern) << "\",\"x\":" << num(t.center.x) << ",\"y\":" << num(t.center.y)
      << ",\"heading_deg\":" << (t.heading_deg ? num(*t.heading_deg) : "null")
      << ",\"radius_px\":" << num(t.radius_px) << ",\"diameter_px\":" << num(p.diameter_px)
      << ",\"tilt_deg\":" << num(p.tilt_deg) << ",\"tilt_axis_deg\":" << num(p.tilt_axis_deg)
      << ",\"rotation_deg\":" << num(p.rotation_deg) << ",\"ring_visible\":" << (t.ring_visible ? "true" : "false");
  } else {
    s << "null,\"x\":null,\"y\":null,\"heading_deg\":null,\"radius_px\":null,\"diameter_px\":null"
         ",\"tilt_deg\":null,\"ring_visible\":false";
  }
  s << ",\"blur_sigma\":" << num(p.blur_sigma) << ",\"motion_blur_px\":" << num(p.motion_blur_px)
    << ",\"noise_sigma\":" << num(p.noise_sigma) << ",\"gradient\":" << num(p.gradient)
    << ",\"shadow\":" << (p.shadow ? "true" : "false") << ",\"jpeg_quality\":" << p.jpeg_quality
    << ",\"distractors\":" << p.distractors << ",\"background\":\"" << background_label(p.background) << "\"}";
  return s.str();
}

void write_image(const std::string& path, const cv::Mat& image) {
  if (!cv::imwrite(path, image)) throw std::runtime_error("cannot write " + path);
}

std::string frame_file(int i) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "%05d.png", i);
  return buf;
}

// Renders each scene to DIR/NNNNN.png and its truth to DIR/truth.jsonl.
void write_frames(const std::vector<SceneParams>& scenes, const fs::path& dir, std::optional<int> fps) {
  fs::create_directories(dir);
  std::ofstream truth(dir / "truth.jsonl");
  if (!truth) throw std::runtime_error("cannot write " + (dir / "truth.jsonl").string());
  for (size_t i = 0; i < scenes.size(); ++i) {
    const Scene scene = render_scene(scenes[i]);
    const std::string file = frame_file(static_cast<int>(i));
    write_image((dir / file).string(), scene.image);
    std::optional<long long> pts;
    if (fps) pts = static_cast<long long>(i) * 1000000000LL / *fps;
    truth << truth_json(scenes[i], scene.truth, static_cast<int>(i), file, pts) << '\n';
  }
  if (!truth) throw std::runtime_error("cannot write " + (dir / "truth.jsonl").string());
}

int cmd_pattern(const Options& o) {
  const Pattern p = *parse_pattern(o.required("pattern"), false);
  const std::string format = o.required("format"), out = o.required("out");
  const double mm = o.number("diameter-mm", kDefaultDiameterMm);
  if (mm <= 0) throw UsageError("--diameter-mm must be positive");
  bool ok = false;
  if (format == "png") ok = cv::imwrite(out, render_pattern(p, o.integer("size", 1200, 12)));
  else if (format == "svg") ok = write_svg(p, out, mm);
  else if (format == "pdf") ok = write_pdf_a4(p, out, mm);
  else throw UsageError("--format must be png, svg or pdf, got '" + format + "'");
  if (!ok) throw std::runtime_error("cannot write " + out);
  return 0;
}

int cmd_scene(const Options& o) {
  SceneParams p;
  p.pattern = parse_pattern(o.required("pattern"), true);
  const std::string out = o.required("out");
  p.frame = parse_frame(o);
  p.diameter_px = static_cast<float>(o.number("diameter", 120));
  if (p.diameter_px <= 0) throw UsageError("--diameter must be positive");
  p.center = {static_cast<float>(o.number("x", 0.5 * (p.frame.width - 1))),
              static_cast<float>(o.number("y", 0.5 * (p.frame.height - 1)))};
  p.rotation_deg = static_cast<float>(o.number("rotation", 0));
  p.tilt_deg = static_cast<float>(o.number("tilt", 0));
  if (p.tilt_deg < 0 || p.tilt_deg >= 85) throw UsageError("--tilt must be in [0, 85)");
  p.tilt_axis_deg = static_cast<float>(o.number("tilt-axis", 0));
  p.blur_sigma = static_cast<float>(o.number("blur", 0));
  p.motion_blur_px = static_cast<float>(o.number("motion-blur", 0));
  p.motion_angle_deg = static_cast<float>(o.number("motion-angle", 0));
  p.noise_sigma = static_cast<float>(o.number("noise", 0));
  p.gradient = static_cast<float>(o.number("gradient", 0));
  p.shadow = o.has("shadow");
  p.jpeg_quality = o.integer("jpeg", 0, 0);
  p.distractors = o.integer("distractors", 0, 0);
  p.background = parse_background(o.text("background", "grass"));
  p.seed = static_cast<uint32_t>(o.integer("seed", 1, 0));
  const Scene scene = render_scene(p);
  write_image(out, scene.image);
  std::cout << truth_json(p, scene.truth, std::nullopt, fs::path(out).filename().string(), std::nullopt) << '\n';
  return 0;
}

int cmd_set(const Options& o) {
  const fs::path dir = o.required("out");
  const auto scenes = make_benchmark_set(static_cast<uint32_t>(o.integer("seed", 1, 0)),
                                         o.integer("count", 500, 1), parse_frame(o));
  write_frames(scenes, dir, std::nullopt);
  return 0;
}

int cmd_video(const Options& o) {
  const Pattern p = *parse_pattern(o.required("pattern"), false);
  const fs::path dir = o.required("out");
  const auto scenes = make_approach_sequence(p, o.integer("frames", 150, 1), parse_frame(o),
                                             static_cast<uint32_t>(o.integer("seed", 7, 0)));
  write_frames(scenes, dir, 30);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string cmd = argc > 1 ? argv[1] : "";
  try {
    if (cmd == "pattern")
      return cmd_pattern(Options(argc, argv, {"pattern", "format", "out", "size", "diameter-mm"}, {}));
    if (cmd == "scene")
      return cmd_scene(Options(argc, argv,
                               {"pattern", "out", "width", "height", "diameter", "x", "y", "rotation", "tilt",
                                "tilt-axis", "blur", "motion-blur", "motion-angle", "noise", "gradient", "jpeg",
                                "distractors", "background", "seed"},
                               {"shadow"}));
    if (cmd == "set") return cmd_set(Options(argc, argv, {"out", "count", "seed", "width", "height"}, {}));
    if (cmd == "video")
      return cmd_video(Options(argc, argv, {"pattern", "out", "frames", "width", "height", "seed"}, {}));
    if (cmd == "-h" || cmd == "--help" || cmd == "help") {
      std::cout << kUsage;
      return 0;
    }
    throw UsageError(cmd.empty() ? "missing subcommand" : "unknown subcommand '" + cmd + "'");
  } catch (const UsageError& e) {
    std::cerr << "vguide-render: " << e.what() << "\n\n" << kUsage;
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "vguide-render: " << e.what() << '\n';
    return 1;
  }
}
