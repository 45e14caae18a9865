// Checks a description against the GStreamer registry before anything is
// created: factories, properties and their values, link names, pads and
// whether the formats on either side of a link can ever match.
#pragma once

#include "description.h"
#include "variables.h"

#include <gst/gst.h>

#include <string>
#include <vector>

namespace vguide {

// Every problem found, in file order per kind; empty means the description
// can be built. Needs gst_init.
std::vector<Diagnostic> validate(const PipelineDescription& description);

// Up to three registered element factory names closest to `name`.
std::vector<std::string> closest_factory_names(const std::string& name);

// The properties a description may set on elements of `factory`.
std::vector<std::string> writable_properties(GstElementFactory* factory);

struct CheckedDescription {
  PipelineDescription description;
  std::vector<Diagnostic> problems;  // loading, --set and validation, in file order
};

// Load a YAML file, apply --set overrides and validate: what `vguide
// validate` reports and what `vguide run` checks before it starts.
CheckedDescription load_and_validate(const std::string& path, const Variables& variables,
                                     const std::vector<std::string>& overrides = {});

}  // namespace vguide
