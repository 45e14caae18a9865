// The YAML shapes a pipeline file can take, and variables.
#include "support.h"
#include "variables.h"
#include "yaml_loader.h"

using namespace vguide;

namespace {

LoadResult load(const std::string& text, Variables variables = {}) {
  variables.use_environment = false;
  return load_pipeline_text(text, "test.yaml", variables);
}

std::vector<std::string> factories(const PipelineDescription& description) {
  std::vector<std::string> names;
  for (const auto& element : description.elements) names.push_back(element.factory);
  return names;
}

std::vector<std::string> links(const PipelineDescription& description) {
  std::vector<std::string> written;
  for (const auto& link : description.links) {
    written.push_back(link.from + (link.from_pad.empty() ? "" : "." + link.from_pad) + " -> " + link.to +
                      (link.to_pad.empty() ? "" : "." + link.to_pad));
  }
  return written;
}

using Names = std::vector<std::string>;

}  // namespace

TEST(YamlLoader, ChainOfFactoryNamesIsLinkedInOrder) {
  const LoadResult result = load("pipeline: [videotestsrc, videoconvert, fakesink]\n");
  ASSERT_TRUE(result.problems.empty());
  EXPECT_EQ(factories(result.description), (Names{"videotestsrc", "videoconvert", "fakesink"}));
  EXPECT_EQ(links(result.description),
            (Names{"videotestsrc0 -> videoconvert0", "videoconvert0 -> fakesink0"}));
}

TEST(YamlLoader, ElementMapKeepsNamePropertiesAndPutsCapsFilterAfterIt) {
  const LoadResult result = load(
      "pipeline:\n"
      "  - element: videotestsrc\n"
      "    name: camera\n"
      "    properties: {pattern: ball, num-buffers: 10}\n"
      "    caps: 'video/x-raw,width=320'\n"
      "  - fakesink\n");
  ASSERT_TRUE(result.problems.empty());
  const auto& d = result.description;
  EXPECT_EQ(factories(d), (Names{"videotestsrc", "capsfilter", "fakesink"}));
  EXPECT_EQ(d.elements[0].name, "camera");
  ASSERT_EQ(d.elements[0].properties.size(), 2u);
  EXPECT_EQ(d.elements[0].properties[0].name, "pattern");
  EXPECT_EQ(d.elements[0].properties[0].value, "ball");
  EXPECT_EQ(d.elements[0].properties[0].where.line, 4);
  EXPECT_EQ(d.elements[1].properties[0].value, "video/x-raw,width=320");
  EXPECT_EQ(links(d), (Names{"camera -> capsfilter0", "capsfilter0 -> fakesink0"}));
}

TEST(YamlLoader, TeeBranchesEachStartWithAQueue) {
  const LoadResult result = load(
      "pipeline:\n"
      "  - videotestsrc\n"
      "  - tee:\n"
      "      name: t\n"
      "      branches:\n"
      "        screen: [fakesink]\n"
      "        file: [queue, {element: fakesink, name: out}]\n");
  ASSERT_TRUE(result.problems.empty());
  EXPECT_EQ(factories(result.description),
            (Names{"videotestsrc", "tee", "queue", "fakesink", "queue", "fakesink"}));
  // A branch that starts with its own queue gets no second one.
  EXPECT_EQ(links(result.description),
            (Names{"videotestsrc0 -> t", "t -> t_screen", "t_screen -> fakesink0", "t -> queue0",
                   "queue0 -> out"}));
}

TEST(YamlLoader, BranchWhenEmptyIsDropped) {
  const std::string text =
      "pipeline:\n"
      "  - videotestsrc\n"
      "  - tee:\n"
      "      branches:\n"
      "        always: [fakesink]\n"
      "        video:\n"
      "          when: '${video:-on}'\n"
      "          pipeline: [{element: fakesink, name: recorder}]\n";
  EXPECT_NE(load(text).description.find("recorder"), nullptr);
  Variables off;
  off.values["video"] = "";
  EXPECT_EQ(load(text, off).description.find("recorder"), nullptr);
  off.values["video"] = "false";
  EXPECT_EQ(load(text, off).description.find("recorder"), nullptr);
}

TEST(YamlLoader, FileSourceDecodesAndLinksOnlyVideo) {
  const LoadResult result = load("source: {file: clip.mp4}\npipeline: [videoconvert, fakesink]\n");
  ASSERT_TRUE(result.problems.empty());
  const auto& d = result.description;
  EXPECT_EQ(factories(d), (Names{"filesrc", "decodebin", "videoconvert", "fakesink"}));
  EXPECT_EQ(d.elements[0].properties[0].value, "clip.mp4");
  EXPECT_TRUE(d.elements[1].link_video_pads_only);
}

TEST(YamlLoader, CameraImagesAndTestSourcesExpand) {
  EXPECT_EQ(factories(load("source: {camera: /dev/video0}\npipeline: [fakesink]\n").description),
            (Names{"v4l2src", "fakesink"}));
  EXPECT_EQ(factories(load("source: {images: 'f/%05d.png'}\npipeline: [fakesink]\n").description),
            (Names{"multifilesrc", "pngdec", "fakesink"}));
  EXPECT_EQ(factories(load("source: {images: 'f/%05d.JPG', start-index: 3}\npipeline: [fakesink]\n")
                          .description),
            (Names{"multifilesrc", "jpegdec", "fakesink"}));
  const LoadResult test =
      load("source:\n  test: {pattern: ball, num-buffers: 100, width: 320, height: 240}\npipeline: [fakesink]\n");
  ASSERT_TRUE(test.problems.empty());
  EXPECT_EQ(factories(test.description), (Names{"videotestsrc", "capsfilter", "fakesink"}));
  EXPECT_EQ(test.description.elements[1].properties[0].value, "video/x-raw,width=(int)320,height=(int)240");
}

TEST(YamlLoader, BarePathSourceChoosesByItself) {
  EXPECT_EQ(factories(load("source: 'shots/%04d.jpg'\npipeline: [fakesink]\n").description)[0], "multifilesrc");
  EXPECT_EQ(factories(load("source: /dev/video2\npipeline: [fakesink]\n").description)[0], "v4l2src");
  EXPECT_EQ(factories(load("source: flight.mkv\npipeline: [fakesink]\n").description)[0], "filesrc");
}

TEST(YamlLoader, LinksNameRequestPads) {
  const LoadResult result = load(
      "elements:\n"
      "  - {element: videotestsrc, name: a}\n"
      "  - {element: compositor, name: mix}\n"
      "  - {element: fakesink, name: out}\n"
      "links:\n"
      "  - a.src -> mix.sink_%u\n"
      "  - mix -> out\n");
  ASSERT_TRUE(result.problems.empty());
  EXPECT_EQ(links(result.description), (Names{"a.src -> mix.sink_%u", "mix -> out"}));
}

TEST(YamlLoader, LaunchKeyHoldsAGstLaunchString) {
  const LoadResult result = load("launch: 'videotestsrc ! fakesink'\n");
  ASSERT_TRUE(result.problems.empty());
  ASSERT_TRUE(result.description.launch.has_value());
  EXPECT_EQ(*result.description.launch, "videotestsrc ! fakesink");
}

TEST(YamlLoader, SyntaxErrorHasLineAndColumn) {
  const LoadResult result = load("pipeline: [videotestsrc, fakesink\n  oops: 1\n");
  ASSERT_EQ(result.problems.size(), 1u);
  EXPECT_EQ(result.problems[0].where.line, 2);
  EXPECT_EQ(result.problems[0].where.column, 7);  // yaml-cpp points at the ':' it did not expect
  EXPECT_NE(result.problems[0].message.find("YAML syntax error"), std::string::npos);
}

TEST(YamlLoader, PropertiesThatAreNotAMapAreReportedWhereTheyAre) {
  const LoadResult result = load(
      "pipeline:\n"
      "  - element: fakesink\n"
      "    properties: [sync, false]\n");
  ASSERT_EQ(result.problems.size(), 1u);
  EXPECT_EQ(format_diagnostic(result.problems[0]),
            "test.yaml:3:17: properties: must be a map of NAME: VALUE, not a list");
}

TEST(YamlLoader, UnknownKeysAndDuplicateNamesAreReported) {
  const LoadResult result = load(
      "pipeline:\n"
      "  - {element: identity, name: x, propertis: {}}\n"
      "  - {element: fakesink, name: x}\n");
  ASSERT_EQ(result.problems.size(), 2u);
  EXPECT_EQ(result.problems[0].where.line, 2);
  EXPECT_EQ(result.problems[0].where.column, 34);
  EXPECT_EQ(result.problems[1].where.line, 3);
  EXPECT_NE(result.problems[1].message.find("'x' is used by another element"), std::string::npos);
}

TEST(Variables, CommandLineBeforeEnvironmentThenDefault) {
  setenv("VGUIDE_TEST_COLOUR", "from-environment", 1);
  Variables variables;
  EXPECT_EQ(substitute_variables("${VGUIDE_TEST_COLOUR}", variables).text, "from-environment");
  variables.values["VGUIDE_TEST_COLOUR"] = "from-command-line";
  EXPECT_EQ(substitute_variables("a-${VGUIDE_TEST_COLOUR}-b", variables).text, "a-from-command-line-b");
  EXPECT_EQ(substitute_variables("${VGUIDE_TEST_UNSET:-fallback}.mkv", variables).text, "fallback.mkv");
  EXPECT_EQ(substitute_variables("cost $$5", variables).text, "cost $5");
  unsetenv("VGUIDE_TEST_COLOUR");
}

TEST(Variables, EmptyValueStaysEmptyInsteadOfTheDefault) {
  Variables variables;
  variables.values["video"] = "";
  EXPECT_EQ(substitute_variables("${video:-out.mkv}", variables).text, "");
}

TEST(Variables, UnsetWithoutDefaultIsAnErrorAtTheValue) {
  const LoadResult result = load(
      "pipeline:\n"
      "  - element: filesrc\n"
      "    properties: {location: '${input}'}\n"
      "  - fakesink\n");
  ASSERT_EQ(result.problems.size(), 1u);
  EXPECT_EQ(result.problems[0].where.line, 3);
  EXPECT_EQ(result.problems[0].where.column, 28);
  EXPECT_NE(result.problems[0].message.find("variable 'input' is not set"), std::string::npos);
}

TEST(Variables, SubstitutedIntoValuesFromTheCommandLine) {
  Variables variables;
  variables.values["n"] = "7";
  const LoadResult result = load(
      "pipeline:\n  - {element: videotestsrc, properties: {num-buffers: '${n:-20}'}}\n  - fakesink\n",
      variables);
  ASSERT_TRUE(result.problems.empty());
  EXPECT_EQ(result.description.elements[0].properties[0].value, "7");
}
