// The vguide command as a user runs it: exit statuses, summaries, the print
// and launch round trip, bad input, and Ctrl-C.
#include "support.h"

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <sstream>
#include <thread>

using vguide_test::frames_in_summary;
using vguide_test::run_vguide;
using vguide_test::TempDir;

namespace {

const char* const kTwentyFrames =
    "source:\n"
    "  test: {pattern: ball, num-buffers: 20, width: 160, height: 120}\n"
    "pipeline:\n"
    "  - videoconvert\n"
    "  - {element: identity, name: work}\n"
    "  - tee:\n"
    "      name: t\n"
    "      branches:\n"
    "        a: [{element: fakesink, name: sink}]\n"
    "        b: [fakesink]\n";

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

}  // namespace

TEST(Cli, RunsATestSourceToTheEndAndSummarises) {
  TempDir directory;
  const auto result = run_vguide({"run", directory.write("twenty.yaml", kTwentyFrames)});
  EXPECT_EQ(result.exit_code, 0) << result.output;
  EXPECT_EQ(frames_in_summary(result.output), 20) << result.output;
  EXPECT_NE(result.output.find("frames with a detection: n/a"), std::string::npos) << result.output;
  EXPECT_NE(result.output.find("processing time per frame: mean"), std::string::npos) << result.output;
}

TEST(Cli, PrintGivesALaunchStringThatRunsTheSame) {
  TempDir directory;
  const std::string file = directory.write("twenty.yaml", kTwentyFrames);
  const auto printed = run_vguide({"print", file});
  ASSERT_EQ(printed.exit_code, 0) << printed.output;
  std::string launch = printed.output.substr(0, printed.output.find('\n'));
  EXPECT_EQ(launch,
            "videotestsrc pattern=ball num-buffers=20 ! video/x-raw,width=(int)160,height=(int)120 ! "
            "videoconvert ! identity name=work ! tee name=t ! queue name=t_a ! fakesink name=sink  "
            "t. ! queue name=t_b ! fakesink");
  const auto from_file = run_vguide({"run", file});
  const auto from_launch = run_vguide({"launch", launch});
  EXPECT_EQ(from_launch.exit_code, 0) << from_launch.output;
  EXPECT_EQ(frames_in_summary(from_launch.output), frames_in_summary(from_file.output));
}

TEST(Cli, SetAndVarChangeWhatRuns) {
  TempDir directory;
  const std::string file = directory.write(
      "frames.yaml",
      "pipeline:\n"
      "  - {element: videotestsrc, name: src, properties: {num-buffers: '${count:-20}'}}\n"
      "  - fakesink\n");
  EXPECT_EQ(frames_in_summary(run_vguide({"run", file, "--var", "count=7"}).output), 7);
  EXPECT_EQ(frames_in_summary(run_vguide({"run", file, "--set", "src.num-buffers=4"}).output), 4);
  const auto bad = run_vguide({"run", file, "--set", "src.num-buffers=many"});
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.output.find("--set src.num-buffers=many: 'many' is not a valid value"), std::string::npos)
      << bad.output;
}

TEST(Cli, ValidateExitsZeroOrTwoWithMessages) {
  TempDir directory;
  EXPECT_EQ(run_vguide({"validate", directory.write("good.yaml", kTwentyFrames)}).exit_code, 0);
  const auto bad = run_vguide(
      {"validate", directory.write("bad.yaml", "pipeline:\n  - videotestsrc\n  - fakesinc\n")});
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.output.find("bad.yaml:3:5: no element 'fakesinc'; did you mean fakesink"), std::string::npos)
      << bad.output;
}

TEST(Cli, InvalidFileStartsNothing) {
  TempDir directory;
  const auto result = run_vguide({"run", directory.write("bad.yaml", "pipeline: {videotestsrc: 1}\n")});
  EXPECT_EQ(result.exit_code, 2);
  EXPECT_EQ(frames_in_summary(result.output), -1) << result.output;
}

TEST(Cli, MissingInputFileIsOneLineNamingIt) {
  TempDir directory;
  const auto result = run_vguide(
      {"run", directory.write("missing.yaml",
                              "source: {file: /nonexistent/flight.mp4}\npipeline: [videoconvert, fakesink]\n")});
  EXPECT_EQ(result.exit_code, 1);
  EXPECT_EQ(result.output, "vguide: input file not found: /nonexistent/flight.mp4\n");
}

TEST(Cli, CorruptFileStopsWithTheElementsMessage) {
  TempDir directory;
  const std::string video = directory.write("corrupt.mp4", std::string(50000, 'x'));
  const auto result = run_vguide({"launch", "filesrc location=" + video + " ! decodebin ! videoconvert ! fakesink"});
  EXPECT_EQ(result.exit_code, 1);
  EXPECT_EQ(vguide_test::count_lines_with(result.output, "vguide: error from "), 1) << result.output;
}

TEST(Cli, TruncatedVideoStopsWithNonZeroExitAndAMessage) {
  TempDir directory;
  for (const std::string muxer : {"mp4mux", "matroskamux"}) {
    const std::string whole = directory.file("whole-" + muxer);
    if (!vguide_test::encode_test_video(whole, muxer, 100)) GTEST_SKIP() << "no openh264enc to make a video";
    const std::string bytes = read_file(whole);
    const std::string half = directory.write("half-" + muxer, bytes.substr(0, bytes.size() / 2));
    const auto result = run_vguide(
        {"run", directory.write("half.yaml", "source: {file: " + half + "}\npipeline: [videoconvert, fakesink]\n")});
    EXPECT_NE(result.exit_code, 0) << muxer << ": " << result.output;
    const bool explained = result.output.find("vguide: error from ") != std::string::npos ||
                           result.output.find("the file looks truncated") != std::string::npos;
    EXPECT_TRUE(explained) << muxer << ": " << result.output;
  }
}

TEST(Cli, UnwritableOutputFailsBeforeTheFirstFrame) {
  TempDir directory;
  const auto result = run_vguide(
      {"launch", "videotestsrc num-buffers=5 ! filesink location=/nonexistent/dir/out.raw"});
  EXPECT_EQ(result.exit_code, 1);
  EXPECT_EQ(result.output, "vguide: cannot write /nonexistent/dir/out.raw: the directory /nonexistent/dir does not exist\n");
}

TEST(Cli, UsageErrorsAndHelp) {
  EXPECT_EQ(run_vguide({"--help"}).exit_code, 0);
  EXPECT_EQ(run_vguide({"frobnicate"}).exit_code, 2);
  EXPECT_EQ(run_vguide({"run"}).exit_code, 2);
  EXPECT_EQ(run_vguide({"launch", "videotestsrc ! ! fakesink"}).exit_code, 2);
}

TEST(Cli, ElementsListsTheVguidePlugin) {
  vguide_test::init_gstreamer();
  GstPlugin* plugin = gst_registry_find_plugin(gst_registry_get(), "vguide");
  if (!plugin) GTEST_SKIP() << "the vguide plugin is not built yet";
  gst_object_unref(plugin);
  const auto result = run_vguide({"elements"});
  EXPECT_EQ(result.exit_code, 0);
  EXPECT_NE(result.output.find("vgbinarize"), std::string::npos) << result.output;
}

// Ctrl-C ends the stream: the recording is finished and can be played back.
TEST(Cli, FirstInterruptFinishesTheFiles) {
  TempDir directory;
  vguide_test::init_gstreamer();
  GstElementFactory* encoder = gst_element_factory_find("openh264enc");
  if (!encoder) GTEST_SKIP() << "no openh264enc";
  gst_object_unref(encoder);
  const std::string recording = directory.file("live.mkv");
  const std::string log = directory.file("log.txt");
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    freopen(log.c_str(), "w", stderr);
    const std::string launch = "videotestsrc is-live=true ! video/x-raw,width=160,height=120 ! videoconvert ! "
                               "openh264enc ! h264parse ! matroskamux ! filesink location=" + recording;
    execl(VGUIDE_BINARY, VGUIDE_BINARY, "launch", launch.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  kill(child, SIGINT);
  int status = 0;
  waitpid(child, &status, 0);
  ASSERT_TRUE(WIFEXITED(status)) << read_file(log);
  EXPECT_EQ(WEXITSTATUS(status), 0) << read_file(log);
  const std::string output = read_file(log);
  EXPECT_NE(output.find("finishing the stream"), std::string::npos) << output;
  const long recorded = frames_in_summary(output);
  EXPECT_GT(recorded, 10) << output;

  const auto replay = run_vguide({"launch", "filesrc location=" + recording + " ! decodebin ! fakesink"});
  EXPECT_EQ(replay.exit_code, 0) << replay.output;
  EXPECT_EQ(frames_in_summary(replay.output), recorded) << replay.output;
}
