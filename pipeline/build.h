// A validated description (or a gst-launch string) -> a GstPipeline, and a
// description -> the equivalent gst-launch string.
#pragma once

#include "description.h"
#include "gst_ptr.h"

#include <string>

namespace vguide {

struct BuildResult {
  ElementPtr pipeline;  // a GstPipeline; null on error
  std::string error;
};

// Expects a description that validate() accepted; still reports what fails.
BuildResult build_pipeline(const PipelineDescription& description);

// gst_parse_launch_full with its errors (missing elements included) as text.
BuildResult parse_launch(const std::string& launch);

// The gst-launch string that builds the same graph: `vguide launch` of it
// does what `vguide run` of the description does.
std::string to_launch_string(const PipelineDescription& description);

}  // namespace vguide
