// `vguide validate` finds each fault with the right line and column, all at
// once; property values are converted by the property's own type.
#include "property_value.h"
#include "support.h"
#include "validate.h"

using namespace vguide;
using vguide_test::TempDir;

namespace {

class Validation : public ::testing::Test {
 protected:
  void SetUp() override { vguide_test::init_gstreamer(); }

  // Writes the YAML to a file and returns its problems, formatted.
  std::vector<std::string> problems_of(const std::string& yaml, Variables variables = {}) {
    const std::string path = directory_.write("pipeline.yaml", yaml);
    variables.use_environment = false;
    std::vector<std::string> formatted;
    for (const auto& problem : load_and_validate(path, variables).problems) {
      // Locations relative to the file, for readable expectations.
      Diagnostic relative = problem;
      relative.where.file = "pipeline.yaml";
      formatted.push_back(format_diagnostic(relative));
    }
    return formatted;
  }

  static bool starts_with(const std::string& text, const std::string& prefix) {
    return text.rfind(prefix, 0) == 0;
  }

  TempDir directory_;
};

}  // namespace

TEST_F(Validation, AcceptsAValidChain) {
  EXPECT_TRUE(problems_of("pipeline:\n  - videotestsrc\n  - videoconvert\n  - fakesink\n").empty());
}

TEST_F(Validation, UnknownFactorySuggestsTheClosestNames) {
  const auto problems = problems_of("pipeline:\n  - videotestsrc\n  - videoconvrt\n  - fakesink\n");
  ASSERT_EQ(problems.size(), 1u);
  EXPECT_TRUE(starts_with(problems[0], "pipeline.yaml:3:5: no element 'videoconvrt'; did you mean videoconvert"))
      << problems[0];
}

TEST_F(Validation, UnknownPropertyListsTheElementsRealOnes) {
  const auto problems = problems_of(
      "pipeline:\n"
      "  - element: videotestsrc\n"
      "    properties:\n"
      "      colour: red\n"
      "  - fakesink\n");
  ASSERT_EQ(problems.size(), 1u);
  EXPECT_TRUE(starts_with(problems[0], "pipeline.yaml:4:7: 'colour' is not a property of videotestsrc"))
      << problems[0];
  EXPECT_NE(problems[0].find("num-buffers"), std::string::npos);
  EXPECT_NE(problems[0].find("pattern"), std::string::npos);
}

TEST_F(Validation, ValueThatDoesNotFitItsTypeOrRange) {
  const auto problems = problems_of(
      "pipeline:\n"
      "  - element: videotestsrc\n"
      "    properties: {pattern: balls, num-buffers: -7}\n"
      "  - {element: fakesink, properties: {sync: perhaps}}\n");
  ASSERT_EQ(problems.size(), 3u);
  EXPECT_TRUE(starts_with(problems[0], "pipeline.yaml:3:27: 'balls' is not a valid value for 'pattern'"))
      << problems[0];
  EXPECT_NE(problems[0].find("ball (18)"), std::string::npos);
  EXPECT_TRUE(starts_with(problems[1], "pipeline.yaml:3:47: '-7' is out of range for 'num-buffers'"))
      << problems[1];
  EXPECT_NE(problems[1].find("from -1 to 2147483647"), std::string::npos);
  EXPECT_TRUE(starts_with(problems[2], "pipeline.yaml:4:44: 'perhaps' is not a valid value for 'sync'"))
      << problems[2];
}

TEST_F(Validation, LinkToANameThatDoesNotExist) {
  const auto problems = problems_of(
      "elements:\n"
      "  - {element: videotestsrc, name: camera}\n"
      "  - {element: fakesink, name: out}\n"
      "links:\n"
      "  - camra -> out\n");
  ASSERT_EQ(problems.size(), 1u);
  EXPECT_TRUE(starts_with(problems[0], "pipeline.yaml:5:5: no element named 'camra'")) << problems[0];
  EXPECT_NE(problems[0].find("camera"), std::string::npos);
}

TEST_F(Validation, PadsWhoseCapsCanNeverIntersect) {
  const auto problems = problems_of("pipeline:\n  - videotestsrc\n  - audioconvert\n  - fakesink\n");
  ASSERT_EQ(problems.size(), 1u);
  EXPECT_TRUE(starts_with(problems[0], "pipeline.yaml:3:5: cannot link videotestsrc0 (videotestsrc) to "
                                       "audioconvert0 (audioconvert)"))
      << problems[0];
}

TEST_F(Validation, CapsKeyIsCheckedAgainstTheNeighbours) {
  const auto problems = problems_of(
      "pipeline:\n  - {element: videotestsrc, caps: 'audio/x-raw'}\n  - fakesink\n");
  ASSERT_EQ(problems.size(), 1u);
  EXPECT_TRUE(starts_with(problems[0], "pipeline.yaml:2:35: cannot link videotestsrc0")) << problems[0];
}

TEST_F(Validation, RequestPadTemplatesAreAcceptedAndUnknownPadsAreNot) {
  EXPECT_TRUE(problems_of("elements:\n"
                          "  - {element: videotestsrc, name: a}\n"
                          "  - {element: compositor, name: mix}\n"
                          "  - fakesink\n"
                          "links:\n"
                          "  - a.src -> mix.sink_%u\n"
                          "  - mix -> fakesink0\n")
                  .empty());
  const auto problems = problems_of(
      "elements:\n  - {element: videotestsrc, name: a}\n  - fakesink\nlinks:\n  - a.video -> fakesink0\n");
  ASSERT_EQ(problems.size(), 1u);
  EXPECT_TRUE(starts_with(problems[0], "pipeline.yaml:5:5: a (videotestsrc) has no output pad 'video'"))
      << problems[0];
}

TEST_F(Validation, UnsetVariableIsReportedAtItsValue) {
  const auto problems = problems_of(
      "source:\n  file: ${input}\npipeline: [videoconvert, fakesink]\n");
  ASSERT_EQ(problems.size(), 1u);
  EXPECT_TRUE(starts_with(problems[0], "pipeline.yaml:2:9: variable 'input' is not set")) << problems[0];
}

TEST_F(Validation, ReportsEveryProblemAtOnceInFileOrder) {
  const auto problems = problems_of(
      "pipeline:\n"
      "  - videotestsrcc\n"                                   // 2: unknown factory
      "  - {element: videoconvert, properties: {dither: 9}}\n" // 3: out of range / bad enum
      "  - element: identity\n"
      "    properties: [1]\n"                                  // 5: wrong shape
      "  - {element: fakesink, properties: {location: '${nowhere}'}}\n");  // 6: unset variable
  ASSERT_EQ(problems.size(), 4u);
  EXPECT_TRUE(starts_with(problems[0], "pipeline.yaml:2:")) << problems[0];
  EXPECT_TRUE(starts_with(problems[1], "pipeline.yaml:3:")) << problems[1];
  EXPECT_TRUE(starts_with(problems[2], "pipeline.yaml:5:")) << problems[2];
  EXPECT_TRUE(starts_with(problems[3], "pipeline.yaml:6:")) << problems[3];
}

TEST_F(Validation, YamlThatIsNotYaml) {
  const auto problems = problems_of("pipeline: [videotestsrc\n  - : ]]\n");
  ASSERT_EQ(problems.size(), 1u);
  EXPECT_TRUE(starts_with(problems[0], "pipeline.yaml:2:")) << problems[0];
  EXPECT_NE(problems[0].find("YAML syntax error"), std::string::npos);
}

TEST_F(Validation, BadLaunchStringIsReportedAtTheLaunchKey) {
  const auto problems = problems_of("launch: 'videotestsrc ! nosuchthing ! fakesink'\n");
  ASSERT_EQ(problems.size(), 1u);
  EXPECT_TRUE(starts_with(problems[0], "pipeline.yaml:1:9: launch: ")) << problems[0];
  EXPECT_NE(problems[0].find("nosuchthing"), std::string::npos);
}

TEST_F(Validation, SetOverridesAreValidatedToo) {
  const std::string path = directory_.write(
      "pipeline.yaml", "pipeline:\n  - {element: videotestsrc, name: src}\n  - fakesink\n");
  const auto checked = load_and_validate(path, {}, {"src.num-buffers=abc", "nobody.sync=true"});
  ASSERT_EQ(checked.problems.size(), 2u);
  EXPECT_EQ(checked.problems[0].where.file, "--set nobody.sync=true");
  EXPECT_EQ(checked.problems[1].where.file, "--set src.num-buffers=abc");
}

// --- conversion by the property's type ---------------------------------------

namespace {

class PropertyConversion : public ::testing::Test {
 protected:
  void SetUp() override { vguide_test::init_gstreamer(); }

  // Converts TEXT for FACTORY's PROPERTY; returns the error, empty if none.
  std::string convert(const char* factory, const char* property, const std::string& text, Value& value) {
    GstElement* element = gst_element_factory_make(factory, nullptr);
    EXPECT_NE(element, nullptr) << factory;
    gst_object_ref_sink(element);
    GParamSpec* spec = g_object_class_find_property(G_OBJECT_GET_CLASS(element), property);
    const std::string error = value_from_text(spec, text, value);
    gst_object_unref(element);
    return error;
  }
};

}  // namespace

TEST_F(PropertyConversion, EnumByNickOrValue) {
  Value by_nick, by_number;
  EXPECT_EQ(convert("videotestsrc", "pattern", "ball", by_nick), "");
  EXPECT_EQ(convert("videotestsrc", "pattern", "18", by_number), "");
  EXPECT_EQ(g_value_get_enum(by_nick.get()), 18);
  EXPECT_EQ(g_value_get_enum(by_number.get()), 18);
}

TEST_F(PropertyConversion, Fraction) {
  Value rate, too_wide;
  EXPECT_EQ(convert("videoparse", "framerate", "30000/1001", rate), "");
  EXPECT_EQ(gst_value_get_fraction_numerator(rate.get()), 30000);
  EXPECT_EQ(gst_value_get_fraction_denominator(rate.get()), 1001);
  EXPECT_NE(convert("videoparse", "pixel-aspect-ratio", "1000/1", too_wide).find("out of range"),
            std::string::npos);
}

TEST_F(PropertyConversion, Caps) {
  Value caps, broken;
  EXPECT_EQ(convert("capsfilter", "caps", "video/x-raw,format=GRAY8,width=64", caps), "");
  const GstStructure* structure = gst_caps_get_structure(GST_CAPS(g_value_get_boxed(caps.get())), 0);
  EXPECT_STREQ(gst_structure_get_string(structure, "format"), "GRAY8");
  EXPECT_NE(convert("capsfilter", "caps", "video/x-raw,width=(int)wide", broken), "");
}

TEST_F(PropertyConversion, Flags) {
  Value flags, unknown;
  EXPECT_EQ(convert("playbin", "flags", "video+audio", flags), "");
  EXPECT_EQ(g_value_get_flags(flags.get()), 0x3u);
  EXPECT_NE(convert("playbin", "flags", "video+teleport", unknown).find("flags joined with '+'"),
            std::string::npos);
}

TEST_F(PropertyConversion, BooleansAndIntegerRanges) {
  Value yes, no, in_range, too_big, not_a_number;
  EXPECT_EQ(convert("fakesink", "sync", "true", yes), "");
  EXPECT_EQ(convert("fakesink", "sync", "no", no), "");
  EXPECT_TRUE(g_value_get_boolean(yes.get()));
  EXPECT_FALSE(g_value_get_boolean(no.get()));
  EXPECT_EQ(convert("queue", "max-size-buffers", "5", in_range), "");
  EXPECT_NE(convert("videotestsrc", "num-buffers", "3000000000", too_big), "");
  EXPECT_NE(convert("videotestsrc", "num-buffers", "ten", not_a_number).find("expected an integer"),
            std::string::npos);
}

TEST_F(PropertyConversion, StringsAreTakenAsWritten) {
  Value path;
  EXPECT_EQ(convert("filesink", "location", "\"quoted\" name.mkv", path), "");
  EXPECT_STREQ(g_value_get_string(path.get()), "\"quoted\" name.mkv");
}
