#include "support.h"

#include <sys/wait.h>

#include <cstdio>
#include <memory>
#include <regex>

namespace vguide_test {

std::string shell_quote(const std::string& word) {
  std::string quoted = "'";
  for (char c : word) quoted += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return quoted + "'";
}

CommandResult run_command(const std::string& command_line) {
  CommandResult result;
  FILE* pipe = popen((command_line + " 2>&1").c_str(), "r");
  if (!pipe) return result;
  char buffer[4096];
  size_t got = 0;
  while ((got = fread(buffer, 1, sizeof buffer, pipe)) > 0) result.output.append(buffer, got);
  const int status = pclose(pipe);
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  return result;
}

CommandResult run_vguide(const std::vector<std::string>& arguments) {
  std::string command_line = shell_quote(VGUIDE_BINARY);
  for (const auto& argument : arguments) command_line += " " + shell_quote(argument);
  return run_command(command_line);
}

int count_lines_with(const std::string& text, const std::string& needle) {
  int count = 0;
  size_t start = 0;
  while (start < text.size()) {
    size_t end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    if (text.substr(start, end - start).find(needle) != std::string::npos) ++count;
    start = end + 1;
  }
  return count;
}

long frames_in_summary(const std::string& output) {
  std::smatch match;
  static const std::regex frames("vguide: frames: ([0-9]+)");
  return std::regex_search(output, match, frames) ? std::stol(match[1]) : -1;
}

bool encode_test_video(const std::string& path, const std::string& muxer, int frames) {
  init_gstreamer();
  GstElementFactory* encoder = gst_element_factory_find("openh264enc");
  if (!encoder) return false;
  gst_object_unref(encoder);
  const std::string launch = "videotestsrc pattern=ball num-buffers=" + std::to_string(frames) +
                             " ! video/x-raw,width=320,height=240,framerate=25/1 ! videoconvert"
                             " ! openh264enc ! h264parse ! " + muxer + " ! filesink location=" + path;
  GError* error = nullptr;
  GstElement* pipeline = gst_parse_launch(launch.c_str(), &error);
  if (error) {
    ADD_FAILURE() << error->message;
    g_error_free(error);
    return false;
  }
  gst_element_set_state(pipeline, GST_STATE_PLAYING);
  GstBus* bus = gst_element_get_bus(pipeline);
  GstMessage* message = gst_bus_timed_pop_filtered(bus, 60 * GST_SECOND,
                                                   GstMessageType(GST_MESSAGE_EOS | GST_MESSAGE_ERROR));
  const bool ok = message && GST_MESSAGE_TYPE(message) == GST_MESSAGE_EOS;
  if (message) gst_message_unref(message);
  gst_object_unref(bus);
  gst_element_set_state(pipeline, GST_STATE_NULL);
  gst_object_unref(pipeline);
  EXPECT_TRUE(ok) << "encoding the test video failed";
  return ok;
}

}  // namespace vguide_test
