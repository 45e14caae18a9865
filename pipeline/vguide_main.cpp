// vguide: run, check and print pipelines from YAML files or gst-launch
// strings. See README.md in this folder.
#include "build.h"
#include "calibrate_command.h"
#include "runner.h"
#include "validate.h"

#include <gst/gst.h>
#include <sys/stat.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

namespace {

// Exit statuses, as documented in README.md.
constexpr int kExitOk = 0;
constexpr int kExitRunFailed = 1;  // a runtime error, a missing input, an unwritable output
constexpr int kExitInvalid = 2;    // bad command line, invalid pipeline file or launch string

const char* const kUsage =
    "usage: vguide COMMAND ...\n"
    "\n"
    "  vguide run FILE.yaml [--set NAME.PROPERTY=VALUE ...] [--var NAME=VALUE ...]\n"
    "      validate the pipeline file, then run it to the end of the stream\n"
    "  vguide launch 'GST-LAUNCH STRING'\n"
    "      run a gst-launch-1.0 style pipeline with vguide's progress and summary\n"
    "  vguide validate FILE.yaml [--set ...] [--var ...]\n"
    "      check the file; print FILE:LINE:COLUMN: messages; exit 0 if valid, 2 if not\n"
    "  vguide print FILE.yaml [--set ...] [--var ...]\n"
    "      print the equivalent gst-launch string (vguide launch runs it the same way)\n"
    "  vguide elements\n"
    "      list the elements of the vguide plugin\n"
    "  vguide calibrate --out CAMERA.yaml [--board 9x6] [--square SIZE] PHOTO|DIR ...\n"
    "      calibrate a camera from chessboard photos, for vgundistort\n"
    "\n"
    "Variables ${NAME} and ${NAME:-default} in the file come from --var, then\n"
    "the environment. While running, the first Ctrl-C ends the stream cleanly\n"
    "(files are completed), a second one stops at once.\n"
    "Exit status: 0 success, 1 run failed, 2 invalid input or usage, 130 stopped.\n";

bool is_directory(const std::string& path) {
  struct stat info {};
  return stat(path.c_str(), &info) == 0 && S_ISDIR(info.st_mode);
}

// Lets ./build/pipeline/vguide find the plugin of the same build tree
// without any environment set up.
void add_build_tree_plugins() {
#ifdef VGUIDE_PLUGIN_BUILD_DIR
  const std::string directory = VGUIDE_PLUGIN_BUILD_DIR;
  if (!is_directory(directory)) return;
  const char* current = std::getenv("GST_PLUGIN_PATH");
  const std::string path = current ? current : "";
  if (("" + std::string(":") + path + ":").find(":" + directory + ":") != std::string::npos) return;
  const std::string updated = path.empty() ? directory : directory + ":" + path;
  setenv("GST_PLUGIN_PATH", updated.c_str(), 1);
#endif
}

struct Arguments {
  std::string file;
  std::vector<std::string> sets;
  vguide::Variables variables;
  std::string error;
};

// FILE [--set N.P=V] [--var N=V], each option also as --opt=VALUE.
Arguments parse_file_arguments(const std::vector<std::string>& words) {
  Arguments arguments;
  for (size_t i = 0; i < words.size(); ++i) {
    const std::string& word = words[i];
    std::string option;
    std::string value;
    for (const char* name : {"--set", "--var"}) {
      if (word == name) {
        if (i + 1 == words.size()) {
          arguments.error = std::string(name) + " needs a value";
          return arguments;
        }
        option = name;
        value = words[++i];
      } else if (word.rfind(std::string(name) + "=", 0) == 0) {
        option = name;
        value = word.substr(std::strlen(name) + 1);
      }
    }
    if (option == "--set") {
      arguments.sets.push_back(value);
    } else if (option == "--var") {
      const auto equals = value.find('=');
      if (equals == std::string::npos || equals == 0) {
        arguments.error = "--var expects NAME=VALUE, not '" + value + "'";
        return arguments;
      }
      arguments.variables.values[value.substr(0, equals)] = value.substr(equals + 1);
    } else if (word.rfind("--", 0) == 0) {
      arguments.error = "unknown option " + word;
      return arguments;
    } else if (arguments.file.empty()) {
      arguments.file = word;
    } else {
      arguments.error = "one pipeline file at a time (got '" + arguments.file + "' and '" + word + "')";
      return arguments;
    }
  }
  if (arguments.file.empty() && arguments.error.empty()) arguments.error = "which pipeline file?";
  return arguments;
}

// Loads and validates; prints the problems. False when there were any.
bool load_checked(const Arguments& arguments, vguide::CheckedDescription& checked) {
  checked = vguide::load_and_validate(arguments.file, arguments.variables, arguments.sets);
  for (const auto& problem : checked.problems) {
    std::fprintf(stderr, "%s\n", vguide::format_diagnostic(problem).c_str());
  }
  return checked.problems.empty();
}

int run_built(vguide::BuildResult built) {
  if (!built.pipeline) {
    std::fprintf(stderr, "vguide: %s\n", built.error.c_str());
    return kExitInvalid;
  }
  const auto problems = vguide::check_inputs_and_outputs(built.pipeline.get());
  for (const auto& problem : problems) std::fprintf(stderr, "vguide: %s\n", problem.c_str());
  if (!problems.empty()) return kExitRunFailed;

  const vguide::RunReport report = vguide::run_pipeline(built.pipeline.get());
  std::fputs(vguide::format_summary(report).c_str(), stderr);
  if (!report.error.empty()) std::fprintf(stderr, "vguide: %s\n", report.error.c_str());
  return report.exit_code;
}

int command_run(const Arguments& arguments) {
  vguide::CheckedDescription checked;
  if (!load_checked(arguments, checked)) return kExitInvalid;
  return run_built(vguide::build_pipeline(checked.description));
}

int command_launch(const std::vector<std::string>& words) {
  std::string launch;
  for (const auto& word : words) launch += (launch.empty() ? "" : " ") + word;
  if (launch.empty()) {
    std::fprintf(stderr, "vguide: launch needs a pipeline string\n");
    return kExitInvalid;
  }
  vguide::BuildResult built = vguide::parse_launch(launch);
  if (!built.pipeline) built.error = "invalid launch string: " + built.error;
  return run_built(std::move(built));
}

int command_validate(const Arguments& arguments) {
  vguide::CheckedDescription checked;
  if (!load_checked(arguments, checked)) return kExitInvalid;
  std::fprintf(stderr, "%s: valid\n", arguments.file.c_str());
  return kExitOk;
}

int command_print(const Arguments& arguments) {
  vguide::CheckedDescription checked;
  if (!load_checked(arguments, checked)) return kExitInvalid;
  std::printf("%s\n", vguide::to_launch_string(checked.description).c_str());
  return kExitOk;
}

int command_elements() {
  GstRegistry* registry = gst_registry_get();
  GstPlugin* plugin = gst_registry_find_plugin(registry, "vguide");
  if (!plugin) {
    const char* path = std::getenv("GST_PLUGIN_PATH");
    std::fprintf(stderr, "vguide: the vguide plugin was not found (GST_PLUGIN_PATH=%s)\n", path ? path : "");
    return kExitRunFailed;
  }
  gst_object_unref(plugin);
  GList* features = gst_registry_get_feature_list_by_plugin(registry, "vguide");
  std::vector<std::string> lines;
  for (GList* item = features; item; item = item->next) {
    if (!GST_IS_ELEMENT_FACTORY(item->data)) continue;
    auto* factory = GST_ELEMENT_FACTORY(item->data);
    const gchar* long_name = gst_element_factory_get_metadata(factory, GST_ELEMENT_METADATA_LONGNAME);
    const gchar* description = gst_element_factory_get_metadata(factory, GST_ELEMENT_METADATA_DESCRIPTION);
    char line[512];
    std::snprintf(line, sizeof line, "%-18s %s: %s", GST_OBJECT_NAME(factory), long_name ? long_name : "",
                  description ? description : "");
    lines.push_back(line);
  }
  gst_plugin_feature_list_free(features);
  std::sort(lines.begin(), lines.end());
  for (const auto& line : lines) std::printf("%s\n", line.c_str());
  return kExitOk;
}

}  // namespace

int main(int argc, char** argv) {
  add_build_tree_plugins();
  gst_init(nullptr, nullptr);

  const std::vector<std::string> words(argv + std::min(argc, 2), argv + argc);
  const std::string command = argc > 1 ? argv[1] : "";
  if (command == "--help" || command == "-h" || command == "help") {
    std::fputs(kUsage, stdout);
    return kExitOk;
  }
  if (command == "launch") return command_launch(words);
  if (command == "elements") return command_elements();
  if (command == "calibrate") return vguide::command_calibrate(words);
  if (command == "run" || command == "validate" || command == "print") {
    const Arguments arguments = parse_file_arguments(words);
    if (!arguments.error.empty()) {
      std::fprintf(stderr, "vguide %s: %s\n%s", command.c_str(), arguments.error.c_str(), kUsage);
      return kExitInvalid;
    }
    if (command == "run") return command_run(arguments);
    if (command == "validate") return command_validate(arguments);
    return command_print(arguments);
  }
  if (command.empty()) {
    std::fprintf(stderr, "vguide: which command?\n%s", kUsage);
  } else {
    std::fprintf(stderr, "vguide: unknown command '%s'\n%s", command.c_str(), kUsage);
  }
  return kExitInvalid;
}
