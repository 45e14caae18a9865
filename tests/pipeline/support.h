// Helpers for the pipeline tests: temporary files and running the vguide
// binary as a user would.
#pragma once

#include <gst/gst.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

namespace vguide_test {

inline void init_gstreamer() { gst_init(nullptr, nullptr); }

// A directory that is removed with everything in it.
class TempDir {
 public:
  TempDir() {
    char pattern[] = "/tmp/vguide-test-XXXXXX";
    path_ = mkdtemp(pattern);
  }
  ~TempDir() { std::system(("rm -rf '" + path_ + "'").c_str()); }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;

  const std::string& path() const { return path_; }
  std::string file(const std::string& name) const { return path_ + "/" + name; }

  // Writes `text` to NAME and returns its path.
  std::string write(const std::string& name, const std::string& text) const {
    std::ofstream(file(name), std::ios::binary) << text;
    return file(name);
  }

 private:
  std::string path_;
};

struct CommandResult {
  int exit_code = -1;
  std::string output;  // stdout and stderr together
};

// Runs a shell command line, capturing what it prints.
CommandResult run_command(const std::string& command_line);

// Runs the vguide binary of this build with these arguments (each quoted).
CommandResult run_vguide(const std::vector<std::string>& arguments);

// Lines of `text` containing `needle`.
int count_lines_with(const std::string& text, const std::string& needle);

// The number after "vguide: frames: " in a run's summary, -1 if none.
long frames_in_summary(const std::string& output);

// Encodes `frames` frames of 320x240 test video to PATH with `muxer`
// (mp4mux, matroskamux); false (with a message) when no H.264 encoder.
bool encode_test_video(const std::string& path, const std::string& muxer, int frames);

}  // namespace vguide_test
