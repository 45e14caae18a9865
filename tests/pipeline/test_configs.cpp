// Every ready pipeline in configs/ validates (once the vguide plugin exists).
#include "support.h"
#include "validate.h"

#include <dirent.h>

#include <algorithm>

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
