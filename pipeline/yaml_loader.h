// YAML text -> PipelineDescription. The loader checks the file's shape and
// expands chains, tee branches and the `source:` shorthand; whether the
// elements and properties exist is for validate().
#pragma once

#include "description.h"
#include "variables.h"

#include <string>
#include <vector>

namespace vguide {

struct LoadResult {
  PipelineDescription description;
  std::vector<Diagnostic> problems;  // shape, syntax and variable problems
};

LoadResult load_pipeline_file(const std::string& path, const Variables& variables);
// `file` is only used in locations.
LoadResult load_pipeline_text(const std::string& text, const std::string& file,
                              const Variables& variables);

}  // namespace vguide
