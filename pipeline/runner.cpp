#include "runner.h"

#include "gst_ptr.h"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <map>
#include <mutex>
#include <numeric>
#include <regex>
#include <sys/stat.h>

namespace vguide {

namespace {

using Clock = std::chrono::steady_clock;

std::vector<GstElement*> all_elements(GstElement* pipeline) {
  std::vector<GstElement*> elements;
  IteratorPtr iterator(gst_bin_iterate_recurse(GST_BIN(pipeline)));
  GValue item = G_VALUE_INIT;
  while (gst_iterator_next(iterator.get(), &item) == GST_ITERATOR_OK) {
    elements.push_back(GST_ELEMENT(g_value_get_object(&item)));  // the pipeline keeps them
    g_value_reset(&item);
  }
  g_value_unset(&item);
  return elements;
}

// A guint64 property's value; false when the element has no such property.
bool uint64_property(GstElement* element, const char* name, uint64_t& value) {
  GParamSpec* property = g_object_class_find_property(G_OBJECT_GET_CLASS(element), name);
  if (!property || G_PARAM_SPEC_VALUE_TYPE(property) != G_TYPE_UINT64 || !(property->flags & G_PARAM_READABLE))
    return false;
  guint64 read = 0;
  g_object_get(element, name, &read, nullptr);
  value = read;
  return true;
}

std::string string_property(GstElement* element, const char* name) {
  GParamSpec* property = g_object_class_find_property(G_OBJECT_GET_CLASS(element), name);
  if (!property || G_PARAM_SPEC_VALUE_TYPE(property) != G_TYPE_STRING) return {};
  gchar* value = nullptr;
  g_object_get(element, name, &value, nullptr);
  return take_string(value);
}

bool is_flagged(GstElement* element, GstElementFlags flag) {
  return GST_OBJECT_FLAG_IS_SET(element, flag);
}

std::string directory_of(const std::string& path) {
  const auto slash = path.rfind('/');
  if (slash == std::string::npos) return ".";
  return slash == 0 ? "/" : path.substr(0, slash);
}

bool is_directory(const std::string& path) {
  struct stat info {};
  return stat(path.c_str(), &info) == 0 && S_ISDIR(info.st_mode);
}

// An image sequence "dir/frame%04d.png": its first file, as multifilesrc
// will name it.
std::string first_of_sequence(GstElement* element, const std::string& pattern) {
  static const std::regex number("%(0?[0-9]*)[dui]");
  std::smatch match;
  if (!std::regex_search(pattern, match, number)) return pattern;
  gint index = 0;  // "index" reads 0 until the element starts
  g_object_get(element, "start-index", &index, nullptr);
  char formatted[32];
  std::snprintf(formatted, sizeof formatted, ("%" + match.str(1) + "d").c_str(), index);
  return match.prefix().str() + formatted + match.suffix().str();
}

}  // namespace

std::vector<std::string> check_inputs_and_outputs(GstElement* pipeline) {
  std::vector<std::string> problems;
  for (GstElement* element : all_elements(pipeline)) {
    const std::string location = string_property(element, "location");
    if (is_flagged(element, GST_ELEMENT_FLAG_SOURCE)) {
      const std::string device = string_property(element, "device");
      if (!device.empty() && access(device.c_str(), F_OK) != 0) {
        problems.push_back("camera not found: " + device);
      }
      if (location.empty() || location.find("://") != std::string::npos) continue;
      const bool sequence = g_object_class_find_property(G_OBJECT_GET_CLASS(element), "start-index");
      const std::string path = sequence ? first_of_sequence(element, location) : location;
      if (access(path.c_str(), R_OK) != 0) {
        problems.push_back(std::string(sequence ? "first image not found: " : "input file not found: ") + path);
      } else if (is_directory(path)) {
        problems.push_back("input is a directory, not a file: " + path);
      }
    } else if (is_flagged(element, GST_ELEMENT_FLAG_SINK) && !location.empty() && location != "-") {
      const std::string directory = directory_of(location);
      if (!is_directory(directory)) {
        problems.push_back("cannot write " + location + ": the directory " + directory + " does not exist");
      } else if (access(directory.c_str(), W_OK) != 0 ||
                 (access(location.c_str(), F_OK) == 0 && access(location.c_str(), W_OK) != 0)) {
        problems.push_back("cannot write " + location + ": permission denied");
      }
    }
  }
  return problems;
}

namespace {

std::atomic<int> interrupts{0};

void on_interrupt(int) {
  // A third Ctrl-C leaves even if stopping the pipeline hangs.
  if (interrupts.fetch_add(1) >= 2) _exit(130);
}

// Installs the SIGINT handler for one run and puts back the previous one.
class InterruptGuard {
 public:
  InterruptGuard() {
    interrupts = 0;
    struct sigaction action {};
    action.sa_handler = on_interrupt;
    sigemptyset(&action.sa_mask);
    sigaction(SIGINT, &action, &previous_);
  }
  ~InterruptGuard() { sigaction(SIGINT, &previous_, nullptr); }
  InterruptGuard(const InterruptGuard&) = delete;
  InterruptGuard& operator=(const InterruptGuard&) = delete;

 private:
  struct sigaction previous_ {};
};

// Counts frames and times their processing. A buffer's arrival at the start
// pad is matched by its timestamp with its arrival at the end pad. Both
// probes see a frame before the element behind the pad processes it, so the
// time covers every element from the start pad's element up to, not
// including, the sink. Frames are counted at the start pad, which carries
// raw video, when there is one (the end may be a filesink after a muxer).
class FrameTimer {
 public:
  explicit FrameTimer(bool count_at_start) : count_at_start_(count_at_start) {}

  void started(GstBuffer* buffer) {
    const GstClockTime pts = GST_BUFFER_PTS(buffer);
    std::lock_guard<std::mutex> lock(mutex_);
    if (count_at_start_) count(buffer);
    if (!GST_CLOCK_TIME_IS_VALID(pts)) return;
    if (in_flight_.size() > 1000) in_flight_.erase(in_flight_.begin());  // never reached the end
    in_flight_[pts] = Clock::now();
  }
  void ended(GstBuffer* buffer) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!count_at_start_) count(buffer);
    auto found = in_flight_.find(GST_BUFFER_PTS(buffer));
    if (found == in_flight_.end()) return;
    processing_ms_.push_back(std::chrono::duration<double, std::milli>(Clock::now() - found->second).count());
    in_flight_.erase(found);
  }
  uint64_t frames() {
    std::lock_guard<std::mutex> lock(mutex_);
    return frames_;
  }
  // The end time of the latest frame counted, to tell a truncated file.
  GstClockTime last_end() {
    std::lock_guard<std::mutex> lock(mutex_);
    return last_end_;
  }
  std::vector<double> processing_ms() {
    std::lock_guard<std::mutex> lock(mutex_);
    return processing_ms_;
  }

 private:
  void count(GstBuffer* buffer) {
    ++frames_;
    const GstClockTime pts = GST_BUFFER_PTS(buffer);
    if (!GST_CLOCK_TIME_IS_VALID(pts)) return;
    const GstClockTime duration = GST_BUFFER_DURATION_IS_VALID(buffer) ? GST_BUFFER_DURATION(buffer) : 0;
    last_end_ = std::max(last_end_, pts + duration);
  }

  const bool count_at_start_;
  std::mutex mutex_;
  std::map<GstClockTime, Clock::time_point> in_flight_;
  std::vector<double> processing_ms_;
  uint64_t frames_ = 0;
  GstClockTime last_end_ = 0;
};

GstPadProbeReturn on_start_buffer(GstPad*, GstPadProbeInfo* info, gpointer timer) {
  static_cast<FrameTimer*>(timer)->started(GST_PAD_PROBE_INFO_BUFFER(info));
  return GST_PAD_PROBE_OK;
}

GstPadProbeReturn on_end_buffer(GstPad*, GstPadProbeInfo* info, gpointer timer) {
  static_cast<FrameTimer*>(timer)->ended(GST_PAD_PROBE_INFO_BUFFER(info));
  return GST_PAD_PROBE_OK;
}

PadPtr first_pad(GstElement* element, GstPadDirection direction) {
  GST_OBJECT_LOCK(element);
  GList* pads = direction == GST_PAD_SINK ? element->sinkpads : element->srcpads;
  GstPad* pad = pads ? GST_PAD(gst_object_ref(pads->data)) : nullptr;
  GST_OBJECT_UNLOCK(element);
  return PadPtr(pad);
}

bool is_analyzer(GstElement* element) {
  const gchar* klass = gst_element_get_metadata(element, GST_ELEMENT_METADATA_KLASS);
  return klass && std::string(klass).find("Analyzer") != std::string::npos;
}

// Where frames are counted and timed to: the detection sink, else a sink.
GstElement* find_end_sink(GstElement* pipeline) {
  GstElement* any_sink = nullptr;
  for (GstElement* element : all_elements(pipeline)) {
    if (GST_OBJECT_PARENT(element) != GST_OBJECT(pipeline)) continue;
    GstElementFactory* factory = gst_element_get_factory(element);
    if (factory && g_str_equal(GST_OBJECT_NAME(factory), "vgdetectionsink")) return element;
    if (is_flagged(element, GST_ELEMENT_FLAG_SINK) && 
        (!any_sink || g_strcmp0(GST_OBJECT_NAME(element), GST_OBJECT_NAME(any_sink)) < 0)) {
      any_sink = element;
    }
  }
  return any_sink;
}

// Where timing starts: walking upstream from the end sink, the sink pad of
// the most upstream analyzer; without one, the most upstream pad reached.
PadPtr find_start_pad(GstElement* end_sink) {
  PadPtr start;
  PadPtr analyzer_start;
  GstElement* element = end_sink;
  for (int steps = 0; steps < 100; ++steps) {
    PadPtr sink_pad = first_pad(element, GST_PAD_SINK);
    if (!sink_pad) {
      if (element != end_sink) start = first_pad(element, GST_PAD_SRC);
      break;
    }
    if (element != end_sink) {
      start.reset(GST_PAD(gst_object_ref(sink_pad.get())));
      if (is_analyzer(element)) analyzer_start.reset(GST_PAD(gst_object_ref(sink_pad.get())));
    }
    PadPtr peer(gst_pad_get_peer(sink_pad.get()));
    if (!peer) break;
    GstElement* upstream = gst_pad_get_parent_element(peer.get());
    if (!upstream) break;
    element = upstream;
    gst_object_unref(upstream);  // still held by its bin
  }
  return analyzer_start ? std::move(analyzer_start) : std::move(start);
}

std::string pad_label(GstPad* pad) {
  GstObject* parent = GST_OBJECT_PARENT(pad);
  return std::string(parent ? GST_OBJECT_NAME(parent) : "?") + "." + GST_OBJECT_NAME(pad);
}

std::string clock_text(double seconds) {
  const int total = static_cast<int>(seconds + 0.5);
  char text[32];
  std::snprintf(text, sizeof text, "%d:%02d", total / 60, total % 60);
  return text;
}

// The progress bar on a terminal, or a plain line every few seconds.
class ProgressDisplay {
 public:
  ProgressDisplay(GstElement* pipeline, const RunOptions& options)
      : pipeline_(pipeline), line_interval_s_(options.line_interval_s) {
    mode_ = options.progress;
    if (mode_ == Progress::Automatic) mode_ = isatty(STDERR_FILENO) ? Progress::Bar : Progress::Lines;
  }

  void update(uint64_t frames, double elapsed_s) {
    if (mode_ == Progress::None) return;
    const double interval = mode_ == Progress::Bar ? 0.25 : line_interval_s_;
    if (elapsed_s - last_shown_s_ < interval) return;
    last_shown_s_ = elapsed_s;
    const double fps = elapsed_s > 0 ? frames / elapsed_s : 0;
    gint64 position = 0, duration = 0;
    const bool known = gst_element_query_position(pipeline_, GST_FORMAT_TIME, &position) &&
                       gst_element_query_duration(pipeline_, GST_FORMAT_TIME, &duration) &&
                       duration > 0 && position >= 0;
    const double fraction = known ? std::min(1.0, double(position) / double(duration)) : 0;
    char text[160];
    if (known && fraction > 0) {
      const double left_s = elapsed_s * (1 - fraction) / fraction;
      std::snprintf(text, sizeof text, "%3.0f%%  %llu frames  %.1f fps  %s left", fraction * 100,
                    static_cast<unsigned long long>(frames), fps, clock_text(left_s).c_str());
    } else {
      std::snprintf(text, sizeof text, "%llu frames  %.1f fps  %s elapsed",
                    static_cast<unsigned long long>(frames), fps, clock_text(elapsed_s).c_str());
    }
    if (mode_ == Progress::Lines) {
      std::fprintf(stderr, "vguide: %s\n", text);
      return;
    }
    const int width = 30;
    const int filled = static_cast<int>(fraction * width);
    std::string bar = known ? "[" + std::string(filled, '#') + std::string(width - filled, '.') + "] " : "";
    std::fprintf(stderr, "\r\033[K%s%s", bar.c_str(), text);
    shown_bar_ = true;
  }

  void finish() {
    if (shown_bar_) std::fprintf(stderr, "\r\033[K");
  }

 private:
  GstElement* pipeline_;
  double line_interval_s_;
  Progress mode_;
  double last_shown_s_ = 0;
  bool shown_bar_ = false;
};

}  // namespace

RunReport run_pipeline(GstElement* pipeline, const RunOptions& options) {
  RunReport report;
  InterruptGuard interrupt_guard;

  GstElement* end_sink = find_end_sink(pipeline);
  PadPtr end_pad = end_sink ? first_pad(end_sink, GST_PAD_SINK) : nullptr;
  PadPtr start_pad = end_sink ? find_start_pad(end_sink) : nullptr;
  FrameTimer timer(start_pad != nullptr);
  if (end_pad) gst_pad_add_probe(end_pad.get(), GST_PAD_PROBE_TYPE_BUFFER, on_end_buffer, &timer, nullptr);
  if (start_pad) {
    gst_pad_add_probe(start_pad.get(), GST_PAD_PROBE_TYPE_BUFFER, on_start_buffer, &timer, nullptr);
    report.timed_between = pad_label(start_pad.get()) + " -> " + pad_label(end_pad.get());
  }

  BusPtr bus(gst_element_get_bus(pipeline));
  ProgressDisplay progress(pipeline, options);
  const auto started = Clock::now();
  gst_element_set_state(pipeline, GST_STATE_PLAYING);  // a failure is posted on the bus

  bool done = false;
  bool interrupted = false;
  while (!done) {
    MessagePtr message(gst_bus_timed_pop(bus.get(), 100 * GST_MSECOND));
    const double elapsed_s = std::chrono::duration<double>(Clock::now() - started).count();
    if (interrupts >= 2) {
      report.exit_code = 130;
      report.error = "stopped by a second Ctrl-C";
      break;
    }
    if (interrupts == 1 && !interrupted) {
      interrupted = true;
      progress.finish();
      std::fprintf(stderr, "vguide: finishing the stream (Ctrl-C again to stop at once)\n");
      gst_element_send_event(pipeline, gst_event_new_eos());
    }
    progress.update(timer.frames(), elapsed_s);
    if (!message) continue;
    switch (GST_MESSAGE_TYPE(message.get())) {
      case GST_MESSAGE_EOS:
        done = true;
        break;
      case GST_MESSAGE_ERROR: {
        GError* raw_error = nullptr;
        gst_message_parse_error(message.get(), &raw_error, nullptr);
        ErrorPtr error(raw_error);
        report.error = std::string("error from ") + GST_OBJECT_NAME(GST_MESSAGE_SRC(message.get())) +
                       ": " + (error ? error->message : "unknown error");
        report.exit_code = 1;
        done = true;
        break;
      }
      case GST_MESSAGE_ELEMENT: {
        const GstStructure* structure = gst_message_get_structure(message.get());
        gint detections = 0;
        if (structure && gst_structure_has_name(structure, "vguide-detections") &&
            gst_structure_get_int(structure, "detections", &detections)) {
          report.counted_detections = true;
          if (detections > 0) ++report.frames_with_detection;
        }
        break;
      }
      default:
        break;
    }
  }
  progress.finish();

  // A file that stops decoding early can end with EOS rather than an error;
  // finishing well short of the duration the container announced means it
  // was cut.
  gint64 duration = 0;
  if (report.exit_code == 0 && !interrupted &&
      gst_element_query_duration(pipeline, GST_FORMAT_TIME, &duration) && duration > 0) {
    const GstClockTime reached = timer.last_end();
    const GstClockTime tolerance = std::max<GstClockTime>(GST_SECOND, duration / 10);
    if (reached > 0 && reached + tolerance < static_cast<GstClockTime>(duration)) {
      report.exit_code = 1;
      report.error = "the input ended at " + clock_text(reached / 1e9) + " of its " +
                     clock_text(duration / 1e9) + ": the file looks truncated";
    }
  }

  // The CUDA elements' counts since they started, read before they stop
  // (a start resets them).
  for (GstElement* element : all_elements(pipeline)) {
    uint64_t waits = 0, allocations = 0;
    if (!uint64_property(element, "gpu-waits", waits)) continue;
    ++report.cuda_elements;
    report.gpu_waits += waits;
    if (uint64_property(element, "gpu-allocations", allocations)) report.gpu_allocations += allocations;
  }
  gst_element_set_state(pipeline, GST_STATE_NULL);
  report.wall_s = std::chrono::duration<double>(Clock::now() - started).count();
  report.frames = timer.frames();
  report.processing_ms = timer.processing_ms();
  return report;
}

std::string format_summary(const RunReport& report) {
  char line[256];
  std::string summary;
  const double fps = report.wall_s > 0 ? report.frames / report.wall_s : 0;
  std::snprintf(line, sizeof line, "vguide: frames: %llu in %.1f s (%.1f fps)\n",
                static_cast<unsigned long long>(report.frames), report.wall_s, fps);
  summary += line;
  if (report.counted_detections) {
    std::snprintf(line, sizeof line, "vguide: frames with a detection: %llu\n",
                  static_cast<unsigned long long>(report.frames_with_detection));
  } else {
    std::snprintf(line, sizeof line, "vguide: frames with a detection: n/a (no vgdetectionsink)\n");
  }
  summary += line;
  if (report.cuda_elements > 0) {
    // Issue 4's measure: how often the host waited for the GPU, a frame.
    std::snprintf(line, sizeof line,
                  "vguide: GPU waits: %llu (%.2f a frame), GPU allocations: %llu, in %u CUDA elements\n",
                  static_cast<unsigned long long>(report.gpu_waits),
                  report.frames > 0 ? double(report.gpu_waits) / double(report.frames) : 0.0,
                  static_cast<unsigned long long>(report.gpu_allocations), report.cuda_elements);
    summary += line;
  }
  if (report.processing_ms.empty()) {
    summary += "vguide: processing time per frame: not measured (no timestamped frames reached the sink)\n";
    return summary;
  }
  std::vector<double> sorted = report.processing_ms;
  std::sort(sorted.begin(), sorted.end());
  const double mean = std::accumulate(sorted.begin(), sorted.end(), 0.0) / sorted.size();
  const double p95 = sorted[std::min(sorted.size() - 1, static_cast<size_t>(0.95 * sorted.size()))];
  std::snprintf(line, sizeof line, "vguide: processing time per frame: mean %.2f ms, p95 %.2f ms (%s)\n",
                mean, p95, report.timed_between.c_str());
  summary += line;
  return summary;
}

}  // namespace vguide
