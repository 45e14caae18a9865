#include "description.h"

namespace vguide {

std::string format_diagnostic(const Diagnostic& diagnostic) {
  const Location& where = diagnostic.where;
  if (where.line <= 0) return where.file + ": " + diagnostic.message;
  return where.file + ":" + std::to_string(where.line) + ":" + std::to_string(where.column) +
         ": " + diagnostic.message;
}

const ElementDescription* PipelineDescription::find(const std::string& name) const {
  for (const auto& element : elements) {
    if (element.name == name) return &element;
  }
  return nullptr;
}

ElementDescription* PipelineDescription::find(const std::string& name) {
  for (auto& element : elements) {
    if (element.name == name) return &element;
  }
  return nullptr;
}

std::vector<Diagnostic> apply_overrides(PipelineDescription& description,
                                        const std::vector<std::string>& overrides) {
  std::vector<Diagnostic> problems;
  for (const auto& text : overrides) {
    Location where{"--set " + text};
    const auto equals = text.find('=');
    const auto dot = text.find('.');
    if (equals == std::string::npos || dot == std::string::npos || dot > equals || dot == 0 ||
        dot + 1 == equals) {
      problems.push_back({where, "expected NAME.PROPERTY=VALUE"});
      continue;
    }
    if (description.launch) {
      problems.push_back({where, "--set needs a YAML pipeline, not a launch: string"});
      continue;
    }
    const std::string name = text.substr(0, dot);
    const std::string property = text.substr(dot + 1, equals - dot - 1);
    const std::string value = text.substr(equals + 1);
    ElementDescription* element = description.find(name);
    if (!element) {
      std::string known;
      for (const auto& e : description.elements) known += (known.empty() ? "" : ", ") + e.name;
      problems.push_back({where, "no element named '" + name + "'; the elements are: " + known});
      continue;
    }
    bool replaced = false;
    for (auto& setting : element->properties) {
      if (setting.name == property) {
        setting.value = value;
        setting.where = where;
        setting.key_where = where;
        replaced = true;
      }
    }
    if (!replaced) element->properties.push_back({property, value, where, where});
  }
  return problems;
}

}  // namespace vguide
