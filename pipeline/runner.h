// Runs a built pipeline to its end: checks inputs and outputs first, shows
// progress, turns bus errors into one line, handles Ctrl-C, and measures.
#pragma once

#include <gst/gst.h>

#include <cstdint>
#include <string>
#include <vector>

namespace vguide {

// Missing input files, camera devices, and outputs that cannot be written,
// one line each ("input file not found: PATH"); looked up before starting.
std::vector<std::string> check_inputs_and_outputs(GstElement* pipeline);

enum class Progress { Automatic, Bar, Lines, None };

struct RunOptions {
  Progress progress = Progress::Automatic;  // a bar when stderr is a terminal
  double line_interval_s = 3.0;             // for Progress::Lines
};

struct RunReport {
  int exit_code = 0;  // 0 at end of stream, 1 on an error, 130 on a second Ctrl-C
  std::string error;  // "error from ELEMENT: message"
  uint64_t frames = 0;
  bool counted_detections = false;  // a vgdetectionsink reported
  uint64_t frames_with_detection = 0;
  std::vector<double> processing_ms;  // one per frame timed
  std::string timed_between;          // "vglandingdetector0.sink -> vgdetectionsink0.sink"
  double wall_s = 0;
  // The CUDA elements' gpu-waits and gpu-allocations, summed at the end
  // (the elements inside bins included); cuda_elements is 0 without any.
  unsigned cuda_elements = 0;
  uint64_t gpu_waits = 0;
  uint64_t gpu_allocations = 0;
};

// Sets the pipeline to PLAYING and waits for end of stream or an error.
// SIGINT is handled while it runs: the first sends end-of-stream, so that
// files are finished; the second stops at once.
RunReport run_pipeline(GstElement* pipeline, const RunOptions& options = {});

// The summary printed at the end, a few lines.
std::string format_summary(const RunReport& report);

}  // namespace vguide
