// Every ready pipeline in configs/ validates (once the vguide plugin exists).
#include "support.h"
#include "validate.h"

#include <dirent.h>

#include <algorithm>
#include <fstream>
#include <iterator>
#include <regex>

namespace {

std::vector<std::string> config_files() {
  std::vector<std::string> files;
  const std::string directory = VGUIDE_CONFIGS_DIR;
  if (DIR* listing = opendir(directory.c_str())) {
    while (dirent* entry = readdir(listing)) {
      const std::string name = entry->d_name;
      if (name.size() > 5 && name.compare(name.size() - 5, 5, ".yaml") == 0) files.push_back(directory + "/" + name);
    }
    closedir(listing);
  }
  std::sort(files.begin(), files.end());
  return files;
}

}  // namespace

TEST(Configs, ThereAreReadyPipelines) {
  const auto files = config_files();
  for (const char* name : {"landing-file.yaml", "landing-camera.yaml", "landing-images.yaml"}) {
    EXPECT_TRUE(std::any_of(files.begin(), files.end(),
                            [&](const std::string& file) { return file.find(name) != std::string::npos; }))
        << name;
  }
}

TEST(Configs, EveryConfigValidates) {
  vguide_test::init_gstreamer();
  GstElementFactory* detector = gst_element_factory_find("vglandingdetector");
  if (!detector) GTEST_SKIP() << "the vguide elements are not built yet (no vglandingdetector in the registry)";
  gst_object_unref(detector);
  for (const auto& file : config_files()) {
    const auto checked = vguide::load_and_validate(file, {});
    std::string messages;
    for (const auto& problem : checked.problems) messages += vguide::format_diagnostic(problem) + "\n";
    EXPECT_TRUE(checked.problems.empty()) << messages;
    // With the recording switched off as documented.
    vguide::Variables no_video;
    no_video.values["video"] = "";
    EXPECT_TRUE(vguide::load_and_validate(file, no_video).problems.empty()) << file;
  }
}

TEST(Configs, EmptyVideoVariableRecordsNone) {
  vguide::Variables no_video;
  no_video.values["video"] = "";
  const auto with = vguide::load_and_validate(VGUIDE_CONFIGS_DIR "/landing-file.yaml", {});
  const auto without = vguide::load_and_validate(VGUIDE_CONFIGS_DIR "/landing-file.yaml", no_video);
  EXPECT_NE(with.description.find("video-file"), nullptr);
  EXPECT_EQ(without.description.find("video-file"), nullptr);
}

namespace {

bool have_vguide_elements() {
  vguide_test::init_gstreamer();
  GstElementFactory* detector = gst_element_factory_find("vglandingdetector");
  if (!detector) return false;
  gst_object_unref(detector);
  return true;
}

int count_lines(const std::string& path) {
  std::ifstream in(path);
  int lines = 0;
  for (std::string line; std::getline(in, line);) ++lines;
  return lines;
}

const std::string kClip = VGUIDE_SOURCE_ROOT "/media/clips/landing-triangles.mp4";

}  // namespace

TEST(Configs, LandingFileProcessesTheBundledClip) {
  if (!have_vguide_elements()) GTEST_SKIP() << "the vguide elements are not built yet";
  vguide_test::TempDir directory;
  const std::string jsonl = directory.file("landing.jsonl");
  const std::string video = directory.file("landing.mkv");
  const auto result = vguide_test::run_vguide({"run", VGUIDE_CONFIGS_DIR "/landing-file.yaml", "--var",
                                               "input=" + kClip, "--var", "output=" + jsonl, "--var",
                                               "video=" + video});
  ASSERT_EQ(result.exit_code, 0) << result.output;
  const long frames = vguide_test::frames_in_summary(result.output);
  EXPECT_GT(frames, 0) << result.output;
  EXPECT_EQ(count_lines(jsonl), frames);
  EXPECT_EQ(vguide_test::count_lines_with(result.output, "frames with a detection: n/a"), 0) << result.output;
  // The recording plays back with every frame.
  const auto replay = vguide_test::run_vguide({"launch", "filesrc location=" + video + " ! decodebin ! fakesink"});
  EXPECT_EQ(replay.exit_code, 0) << replay.output;
  EXPECT_EQ(vguide_test::frames_in_summary(replay.output), frames) << replay.output;
}

TEST(Configs, TruncatedClipKeepsEveryFrameBeforeTheCut) {
  if (!have_vguide_elements()) GTEST_SKIP() << "the vguide elements are not built yet";
  vguide_test::TempDir directory;
  // Half of a Matroska file decodes up to the cut and ends there.
  const std::string whole = directory.file("whole.mkv");
  ASSERT_EQ(vguide_test::run_vguide({"launch", "filesrc location=" + kClip + " ! qtdemux ! h264parse ! "
                                               "matroskamux ! filesink location=" + whole})
                .exit_code,
            0);
  std::ifstream in(whole, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string half = directory.write("half.mkv", bytes.substr(0, bytes.size() / 2));
  const std::string jsonl = directory.file("half.jsonl");
  const auto result = vguide_test::run_vguide({"run", VGUIDE_CONFIGS_DIR "/landing-file.yaml", "--var",
                                               "input=" + half, "--var", "output=" + jsonl, "--var", "video="});
  EXPECT_EQ(result.exit_code, 1) << result.output;
  EXPECT_NE(result.output.find("the file looks truncated"), std::string::npos) << result.output;
  const long frames = vguide_test::frames_in_summary(result.output);
  EXPECT_GT(frames, 10) << result.output;
  EXPECT_EQ(count_lines(jsonl), frames);
}

TEST(CudaConfigs, LandingCudaTracksThePadAndWaitsForTheGpuAboutOnceAFrame) {
  // configs/landing-cuda.yaml on the bundled clip: every frame's pad, the
  // pad tracked (vgposeestimator's search region), and so about one wait
  // for the GPU a frame (issue 4: the ring refitted on the GPU stays there
  // for the segment stage, whose one wait lands it; an untracked frame
  // waits twice, the first one and any after a loss).
  if (!have_vguide_elements()) GTEST_SKIP() << "the vguide elements are not built yet";
  vguide_test::TempDir directory;
  const std::string jsonl = directory.file("landing.jsonl");
  const auto result = vguide_test::run_vguide(
      {"run", VGUIDE_CONFIGS_DIR "/landing-cuda.yaml", "--var", "input=" + kClip, "--var", "output=" + jsonl});
  std::smatch match;
  static const std::regex no_device("no CUDA (driver|device)[^\n]*");
  if (result.exit_code != 0 && std::regex_search(result.output, match, no_device))
    GTEST_SKIP() << "no CUDA device: skipped (" << match.str(0) << ")";
  ASSERT_EQ(result.exit_code, 0) << result.output;
  const long frames = vguide_test::frames_in_summary(result.output);
  ASSERT_EQ(frames, 150) << result.output;
  EXPECT_EQ(vguide_test::count_lines_with(result.output, "frames with a detection: 150"), 1) << result.output;
  static const std::regex waits("GPU waits: ([0-9]+) \\(([0-9.]+) a frame\\), GPU allocations: ([0-9]+), in ([0-9]+) CUDA");
  ASSERT_TRUE(std::regex_search(result.output, match, waits)) << "no GPU figures in the summary:\n" << result.output;
  EXPECT_EQ(std::stoi(match[4]), 5) << "the detector's five CUDA stages";
  // Under the CUDA emulator: 173 waits in 150 frames (1.15 a frame); the
  // same chain untracked waits 315 times (2.10 a frame).
  EXPECT_LE(std::stol(match[1]), frames * 5 / 4) << result.output;
  EXPECT_GE(std::stol(match[1]), frames) << "the detections' copy back is a wait a frame at least";
  // Tracked: the frames after the first searched in a region.
  std::ifstream in(jsonl);
  long lines = 0, in_region = 0;
  for (std::string line; std::getline(in, line); ++lines)
    if (line.find("\"search_region\": [") != std::string::npos) ++in_region;
  EXPECT_EQ(lines, frames);
  EXPECT_GE(in_region, frames * 9 / 10) << "the pad was not tracked";
}
