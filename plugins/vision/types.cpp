#include "types.h"

namespace vg {

JoinedLine JoinedLine::from_ends(cv::Point2f p0, cv::Point2f p1, int region) {
  JoinedLine v;
  const float len = float(cv::norm(p1 - p0));
  v.point = p0;
  v.dir = len > 0 ? (p1 - p0) / len : cv::Point2f(1, 0);
  v.t0 = 0;
  v.t1 = len;
  v.region = region;
  return v;
}

const char* pattern_name(Pattern p) {
  switch (p) {
    case Pattern::Cross:
      return "cross";
    case Pattern::Triangles:
      return "triangles";
  }
  return "unknown";
}

std::optional<Pattern> pattern_from_name(const std::string& name) {
  if (name == "cross") return Pattern::Cross;
  if (name == "triangles") return Pattern::Triangles;
  return std::nullopt;
}

}  // namespace vg
