#include "types.h"

namespace vg {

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
