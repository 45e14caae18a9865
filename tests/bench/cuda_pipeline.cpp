// The whole landing chain as GStreamer runs it, CPU beside GPU in one run:
// vglandingdetector device=cpu and device=cuda on the same rendered I420
// frames (a pad of a quarter of the height, mild noise), at 1280x720,
// 1920x1080 and 3840x2160; of the detector alone (pad probes on its sink
// and src: the source and the sink are not counted) its latency (ms from a
// frame's entry to its exit) and its throughput (frames out a second, from
// the first counted frame's exit to the last's),
// - with the frame in system memory (the CUDA chain uploads it, once, in
//   vgcudabinarize: counted), and
// - with the frame already in CUDA memory (cudaupload before the detector:
//   its upload not counted), when nvcodec's cudaupload is there,
// - each with the stages one after another in one thread, and pipelined
//   (vglandingdetector pipelined=true: a queue and a thread a stage, up to
//   five frames in work at once),
// and whether the chains find the pad on every frame, each stage's time a
// frame (probes on the stages inside the detector); then at 1920x1080
// the final descent's close range (a pad larger than the view: the frame
// search every frame) and a tracked approach (vgposeestimator after the
// detector), in turn (and the tracked one from CUDA memory, and
// pipelined); and those two with the segment stage's decision not
// handed on (share-decision=false: the joiner and the matcher join and
// match again).
//
//   ninja -C build tests/bench/bench-cuda-pipeline && build/tests/bench/bench-cuda-pipeline [--frames N] [--cpu]
//       [--decision: the decision's rows alone]
//
// Issue 4's targets (one H100): 1920x1080 >= 2000 frames/s with upload,
// 3840x2160 >= 600. Without a CUDA device it says so and exits 0; --cpu
// runs the CPU rows alone (anywhere: a check of the harness).
#include "cuda_binarize.h"
#include "scene/scene.h"

#include <gst/app/gstappsrc.h>
#include <gst/gst.h>
#include <gst/video/video.h>
#include <opencv2/imgproc.hpp>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <initializer_list>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

namespace {

using Clock = std::chrono::steady_clock;

// One stage's time a frame, from its sink pad to its src pad (a stage takes
// one buffer at a time, on its own thread when pipelined), its warm-up left out.
struct StageClock {
  std::string name;  // its factory's
  Clock::time_point in;
  double us = 0;
  int frames = 0, skip = 10;
};

struct Timing {
  // Pipelined, the detector's sink and src probes run in different threads.
  std::mutex lock;
  std::map<GstClockTime, Clock::time_point> entered;  // by pts
  double busy_us = 0;
  Clock::time_point first_out, last_out;  // the counted frames' first and last exit
  int frames = 0, found = 0;
  int skip = 0;  // warm-up frames left out
  guint64 gpu_waits = 0;  // the CUDA stages' gpu-waits, summed (every frame's, warm-up included)
  std::vector<std::pair<std::string, guint64>> stage_waits;  // each stage's (its factory's name)
  int pushed = 0;         // the frames those are over
  guint64 taken = 0;      // frames whose detections the matcher took from the segment stage (frames-taken)
  guint64 allocations = 0;  // the CUDA stages' gpu-allocations, summed (warm-up included)
  guint64 refits = -1;      // tracked rings refitted on the GPU and left there (refits-on-gpu), -1: none has it
  std::vector<std::unique_ptr<StageClock>> stages;  // in the detector's order
};

GstPadProbeReturn on_stage_in(GstPad*, GstPadProbeInfo*, gpointer data) {
  static_cast<StageClock*>(data)->in = Clock::now();
  return GST_PAD_PROBE_OK;
}

GstPadProbeReturn on_stage_out(GstPad*, GstPadProbeInfo*, gpointer data) {
  auto* c = static_cast<StageClock*>(data);
  if (c->skip > 0) {
    --c->skip;
    return GST_PAD_PROBE_OK;
  }
  c->us += std::chrono::duration<double, std::micro>(Clock::now() - c->in).count();
  ++c->frames;
  return GST_PAD_PROBE_OK;
}

// A clock on each landing stage inside `det` (its vg* elements, not its queues).
void clock_stages(GstElement* det, Timing& t) {
  if (!GST_IS_BIN(det)) return;
  GstIterator* it = gst_bin_iterate_sorted(GST_BIN(det));  // sinks first
  GValue item = G_VALUE_INIT;
  std::vector<GstElement*> found;
  while (gst_iterator_next(it, &item) == GST_ITERATOR_OK) {
    GstElement* e = GST_ELEMENT(g_value_get_object(&item));
    GstElementFactory* f = gst_element_get_factory(e);
    if (f && g_str_has_prefix(GST_OBJECT_NAME(f), "vg")) found.insert(found.begin(), e);
    g_value_reset(&item);
  }
  g_value_unset(&item);
  gst_iterator_free(it);
  for (GstElement* e : found) {
    auto c = std::make_unique<StageClock>();
    c->name = GST_OBJECT_NAME(gst_element_get_factory(e));
    GstPad* sink = gst_element_get_static_pad(e, "sink");
    GstPad* src = gst_element_get_static_pad(e, "src");
    if (sink && src) {
      gst_pad_add_probe(sink, GST_PAD_PROBE_TYPE_BUFFER, on_stage_in, c.get(), nullptr);
      gst_pad_add_probe(src, GST_PAD_PROBE_TYPE_BUFFER, on_stage_out, c.get(), nullptr);
      t.stages.push_back(std::move(c));
    }
    if (sink) gst_object_unref(sink);
    if (src) gst_object_unref(src);
  }
}

// The gpu-waits of every element in `bin` that has the property (the CUDA
// stages inside vglandingdetector), each into `each` too.
guint64 gpu_waits_in(GstBin* bin, std::vector<std::pair<std::string, guint64>>& each, guint64& taken,
                     guint64& allocations, guint64& refits) {
  guint64 total = 0;
  each.clear();
  taken = allocations = 0;
  refits = guint64(-1);
  GstIterator* it = gst_bin_iterate_recurse(bin);
  GValue item = G_VALUE_INIT;
  while (gst_iterator_next(it, &item) == GST_ITERATOR_OK) {
    GObject* e = G_OBJECT(g_value_get_object(&item));
    if (g_object_class_find_property(G_OBJECT_GET_CLASS(e), "gpu-waits")) {
      guint64 w = 0;
      g_object_get(e, "gpu-waits", &w, nullptr);
      total += w;
      GstElementFactory* f = GST_IS_ELEMENT(e) ? gst_element_get_factory(GST_ELEMENT(e)) : nullptr;
      each.emplace_back(f ? GST_OBJECT_NAME(f) : G_OBJECT_TYPE_NAME(e), w);
      guint64 a = 0;
      g_object_get(e, "gpu-allocations", &a, nullptr);
      allocations += a;
    }
    // The ellipse stage's tracked rings left on the GPU.
    if (g_object_class_find_property(G_OBJECT_GET_CLASS(e), "refits-on-gpu")) g_object_get(e, "refits-on-gpu", &refits, nullptr);
    // The matcher's frames-taken (the segment stage's decision taken).
    GstElementFactory* f = GST_IS_ELEMENT(e) ? gst_element_get_factory(GST_ELEMENT(e)) : nullptr;
    if (f && g_str_has_suffix(GST_OBJECT_NAME(f), "patternmatcher")) g_object_get(e, "frames-taken", &taken, nullptr);
    g_value_reset(&item);
  }
  g_value_unset(&item);
  gst_iterator_free(it);
  return total;
}

GstPadProbeReturn on_sink(GstPad*, GstPadProbeInfo* info, gpointer data) {
  auto* t = static_cast<Timing*>(data);
  const Clock::time_point now = Clock::now();
  std::lock_guard<std::mutex> hold(t->lock);
  t->entered[GST_BUFFER_PTS(GST_PAD_PROBE_INFO_BUFFER(info))] = now;
  return GST_PAD_PROBE_OK;
}

GstPadProbeReturn on_src(GstPad*, GstPadProbeInfo* info, gpointer data) {
  auto* t = static_cast<Timing*>(data);
  GstBuffer* buffer = GST_PAD_PROBE_INFO_BUFFER(info);
  std::lock_guard<std::mutex> hold(t->lock);
  const auto it = t->entered.find(GST_BUFFER_PTS(buffer));
  if (it == t->entered.end()) return GST_PAD_PROBE_OK;
  const Clock::time_point now = Clock::now();
  const double us = std::chrono::duration<double, std::micro>(now - it->second).count();
  t->entered.erase(it);
  if (t->skip > 0) {
    --t->skip;
    return GST_PAD_PROBE_OK;
  }
  if (t->frames == 0) t->first_out = now;
  t->last_out = now;
  t->busy_us += us;
  ++t->frames;
  // A detection is a region-of-interest meta on the buffer (the detector adds one each).
  if (gst_buffer_get_meta(buffer, GST_VIDEO_REGION_OF_INTEREST_META_API_TYPE)) ++t->found;
  return GST_PAD_PROBE_OK;
}

// Runs `frames` copies of the I420 frame through `chain`; false with `error`.
bool run(const std::string& chain, const cv::Mat& i420, int width, int height, int frames, Timing& t,
         std::string& error) {
  const std::string description = "appsrc name=src format=time caps=video/x-raw,format=I420,width=" +
                                  std::to_string(width) + ",height=" + std::to_string(height) +
                                  ",framerate=30/1 ! " + chain + " ! fakesink sync=false";
  GError* parse_error = nullptr;
  GstElement* pipeline = gst_parse_launch(description.c_str(), &parse_error);
  if (!pipeline) {
    error = parse_error ? parse_error->message : "parse failed";
    g_clear_error(&parse_error);
    return false;
  }
  GstElement* src = gst_bin_get_by_name(GST_BIN(pipeline), "src");
  GstElement* det = gst_bin_get_by_name(GST_BIN(pipeline), "det");
  GstPad* sink_pad = gst_element_get_static_pad(det, "sink");
  GstPad* src_pad = gst_element_get_static_pad(det, "src");
  gst_pad_add_probe(sink_pad, GST_PAD_PROBE_TYPE_BUFFER, on_sink, &t, nullptr);
  gst_pad_add_probe(src_pad, GST_PAD_PROBE_TYPE_BUFFER, on_src, &t, nullptr);
  // The detector picks its stages (the CUDA twins for device=cuda) on its
  // way to READY: clocked after that.
  gst_element_set_state(pipeline, GST_STATE_READY);
  clock_stages(det, t);
  gst_element_set_state(pipeline, GST_STATE_PLAYING);
  const gsize bytes = i420.total();
  for (int i = 0; i < frames; ++i) {
    GstBuffer* b = gst_buffer_new_allocate(nullptr, bytes, nullptr);
    gst_buffer_fill(b, 0, i420.data, bytes);
    GST_BUFFER_PTS(b) = GstClockTime(i) * (GST_SECOND / 30);
    GST_BUFFER_DURATION(b) = GST_SECOND / 30;
    if (gst_app_src_push_buffer(GST_APP_SRC(src), b) != GST_FLOW_OK) break;
  }
  gst_app_src_end_of_stream(GST_APP_SRC(src));
  GstBus* bus = gst_element_get_bus(pipeline);
  GstMessage* m = gst_bus_timed_pop_filtered(bus, 300 * GST_SECOND, GstMessageType(GST_MESSAGE_EOS | GST_MESSAGE_ERROR));
  bool ok = m && GST_MESSAGE_TYPE(m) == GST_MESSAGE_EOS;
  if (m && GST_MESSAGE_TYPE(m) == GST_MESSAGE_ERROR) {
    GError* e = nullptr;
    gst_message_parse_error(m, &e, nullptr);
    error = e ? e->message : "error";
    g_clear_error(&e);
  } else if (!m) {
    error = "no end of stream within 300 s";
  }
  if (m) gst_message_unref(m);
  gst_object_unref(bus);
  t.gpu_waits = gpu_waits_in(GST_BIN(pipeline), t.stage_waits, t.taken, t.allocations, t.refits);
  t.pushed = frames;
  gst_element_set_state(pipeline, GST_STATE_NULL);
  gst_object_unref(sink_pad);
  gst_object_unref(src_pad);
  gst_object_unref(det);
  gst_object_unref(src);
  gst_object_unref(pipeline);
  return ok;
}

}  // namespace

int main(int argc, char** argv) {
  int frames = 300;
  bool cpu_only = false, decision_only = false;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--frames") && i + 1 < argc) frames = std::max(20, std::atoi(argv[++i]));
    else if (!std::strcmp(argv[i], "--cpu")) cpu_only = true;
    else if (!std::strcmp(argv[i], "--decision")) decision_only = true;
  }
  if (const std::string missing = vg::cuda::device_missing(); !missing.empty() && !cpu_only) {
    std::printf("bench-cuda-pipeline: no CUDA device (%s); nothing measured (--cpu: the CPU rows alone)\n",
                missing.c_str());
    return 0;
  }
  g_setenv("GST_PLUGIN_PATH", VGUIDE_PLUGIN_DIR, FALSE);
  gst_init(&argc, &argv);
  GstElementFactory* upload = gst_element_factory_find("cudaupload");
  std::printf("vglandingdetector, %d I420 frames a run (the first 10 left out), the detector alone: latency "
              "(ms a frame spends in it) and throughput (frames out a second)\n",
              frames);
  std::printf("  size       device  frame in    stages      latency ms   frames/s   frames with the pad"
              "   GPU waits/frame\n");
  struct Variant {
    const char *device, *memory, *stages, *chain;
  };
  // One row a variant on `frames` copies of a frame; false when one failed.
  auto rows = [&](cv::Size size, const cv::Mat& i420, std::initializer_list<Variant> variants) {
    for (const Variant& v : variants) {
      if (cpu_only && std::strcmp(v.device, "cpu")) continue;
      if (!std::strcmp(v.memory, "CUDA") && !upload) {
        std::printf("  %4dx%-5d %-6s  %-10s  %-10s  (no cudaupload: nvcodec has no CUDA here)\n", size.width,
                    size.height, v.device, v.memory, v.stages);
        continue;
      }
      Timing t;
      t.skip = 10;
      std::string error;
      const int n = !std::strcmp(v.device, "cpu") ? std::min(frames, 60) : frames;  // the CPU is slow at 4K
      if (!run(v.chain, i420, size.width, size.height, n, t, error) || t.frames == 0) {
        std::printf("  %4dx%-5d %-6s  %-10s  %-10s  failed: %s\n", size.width, size.height, v.device, v.memory,
                    v.stages, error.c_str());
        return false;
      }
      const double ms = t.busy_us / 1000.0 / t.frames;
      const double span_s = std::chrono::duration<double>(t.last_out - t.first_out).count();
      const double fps = t.frames > 1 && span_s > 0 ? (t.frames - 1) / span_s : 0.0;
      // The CUDA stages' host waits for the GPU a frame (issue 4: one copy
      // of the detections a frame, no other synchronisation, is the aim).
      char waits[32] = "";
      if (std::strcmp(v.device, "cpu") && t.pushed > 0)
        std::snprintf(waits, sizeof(waits), "%.2f", double(t.gpu_waits) / t.pushed);
      std::printf("  %4dx%-5d %-6s  %-10s  %-10s %11.3f %10.0f   %d/%d %22s\n", size.width, size.height, v.device,
                  v.memory, v.stages, ms, fps, t.found, t.frames, waits);
      // Which stage waits (the joiner none: the matcher's wait lands its lines).
      if (std::strcmp(v.device, "cpu") && t.pushed > 0 && !t.stage_waits.empty()) {
        std::string each;
        for (const auto& [name, w] : t.stage_waits) {
          char one[96];
          std::snprintf(one, sizeof(one), "%s%s %.2f", each.empty() ? "" : ", ", name.c_str(), double(w) / t.pushed);
          each += one;
        }
        std::printf("             waits a frame: %s; GPU allocations: %llu in %d frames (issue 4: none a "
                    "frame once warm)\n",
                    each.c_str(), static_cast<unsigned long long>(t.allocations), t.pushed);
      }
      // Each stage's time a frame (in turn their sum is about the latency).
      if (!t.stages.empty()) {
        std::string each;
        for (const auto& c : t.stages) {
          char one[96];
          std::snprintf(one, sizeof(one), "%s%s %.3f", each.empty() ? "" : ", ", c->name.c_str(),
                        c->frames ? c->us / 1000.0 / c->frames : 0.0);
          each += one;
        }
        std::printf("             ms a frame: %s\n", each.c_str());
      }
      if (strstr(v.stages, "shared"))
        std::printf("             the segment stage's decision taken on %llu of %d frames\n",
                    static_cast<unsigned long long>(t.taken), t.pushed);
      if (t.refits != guint64(-1) && t.refits > 0)
        std::printf("             tracked rings refitted on the GPU and left there for the segment stage: %llu "
                    "of %d frames\n", static_cast<unsigned long long>(t.refits), t.pushed);
    }
    return true;
  };
  auto scene_i420 = [](cv::Size size, float diameter_px) {
    vg::media::SceneParams p;
    p.frame = size;
    p.pattern = vg::Pattern::Triangles;
    p.diameter_px = diameter_px;
    p.center = {0.55f * size.width, 0.45f * size.height};
    p.rotation_deg = 40.f;
    p.noise_sigma = 3.f;
    p.distractors = 4;
    cv::Mat i420;
    cv::cvtColor(vg::media::render_scene(p).image, i420, cv::COLOR_BGR2YUV_I420);
    return i420;
  };
  const cv::Size hd(1920, 1080);
  for (cv::Size size : {cv::Size(1280, 720), cv::Size(1920, 1080), cv::Size(3840, 2160)}) {
    if (decision_only) break;
    const cv::Mat i420 = scene_i420(size, 0.25f * float(size.height));
    if (!rows(size, i420,
              {{"cpu", "system", "in turn", "vglandingdetector name=det device=cpu"},
               {"cpu", "system", "pipelined", "vglandingdetector name=det device=cpu pipelined=true"},
               {"cuda", "system", "in turn", "vglandingdetector name=det device=cuda"},
               {"cuda", "system", "pipelined", "vglandingdetector name=det device=cuda pipelined=true"},
               {"cuda", "CUDA", "in turn", "cudaupload ! vglandingdetector name=det device=cuda"},
               {"cuda", "CUDA", "pipelined", "cudaupload ! vglandingdetector name=det device=cuda pipelined=true"}}))
      return 1;
  }
  // The final descent: a pad larger than the view (no whole ring: the frame
  // search every frame, queued ahead after the first), and a tracked
  // approach (vgposeestimator after the detector: its predicted ring and
  // search region, the ring refitted and its outlines tried first), at 1080p.
  if (!decision_only) std::printf("  close range (the pad 1.4 times the height: the frame search), 1920x1080:\n");
  if (!decision_only && !rows(hd, scene_i420(hd, 1.4f * float(hd.height)),
            {{"cpu", "system", "in turn", "vglandingdetector name=det device=cpu"},
             {"cuda", "system", "in turn", "vglandingdetector name=det device=cuda"},
             {"cuda", "CUDA", "in turn", "cudaupload ! vglandingdetector name=det device=cuda"}}))
    return 1;
  if (!decision_only) std::printf("  tracked (vgposeestimator after the detector), 1920x1080:\n");
  if (!decision_only && !rows(hd, scene_i420(hd, 0.25f * float(hd.height)),
            {{"cpu", "system", "in turn", "vglandingdetector name=det device=cpu ! vgposeestimator"},
             {"cuda", "system", "in turn", "vglandingdetector name=det device=cuda ! vgposeestimator"},
             // From CUDA memory a tracked frame copies none of its gray down: its first try is decided on
             // the GPU behind the ring's patch (cuda/cuda_decision.h), one wait a frame.
             {"cuda", "CUDA", "in turn", "cudaupload ! vglandingdetector name=det device=cuda ! vgposeestimator"},
             {"cuda", "system", "pipelined",
              "vglandingdetector name=det device=cuda pipelined=true ! vgposeestimator"},
             {"cuda", "CUDA", "pipelined",
              "cudaupload ! vglandingdetector name=det device=cuda pipelined=true ! vgposeestimator"}}))
    return 1;
  // The rows above hand the segment stage's fallback decision on to the
  // joiner and the matcher (vgsegmentfinder share-decision, the default):
  // the pads the rings find are joined and matched once. Here, side by side
  // in turn (for the ratio in one run), with it and without it (the joiner
  // and the matcher join and match again, as before).
  const cv::Mat decided = scene_i420(hd, 0.25f * float(hd.height));
  std::printf("  the segment stage's decision handed on (shared, the default) or not (share-decision=false), 1920x1080, "
              "in turn:\n");
  if (!rows(hd, decided,
            {{"cpu", "system", "shared", "vglandingdetector name=det device=cpu"},
             {"cpu", "system", "not shared", "vglandingdetector name=det device=cpu share-decision=false"},
             {"cuda", "system", "shared", "vglandingdetector name=det device=cuda"},
             {"cuda", "system", "not shared", "vglandingdetector name=det device=cuda share-decision=false"}}))
    return 1;
  std::printf("  the same, tracked:\n");
  if (!rows(hd, decided,
            {{"cpu", "system", "shared", "vglandingdetector name=det device=cpu ! vgposeestimator"},
             {"cpu", "system", "not shared", "vglandingdetector name=det device=cpu share-decision=false ! vgposeestimator"},
             {"cuda", "system", "shared", "vglandingdetector name=det device=cuda ! vgposeestimator"},
             {"cuda", "system", "not shared",
              "vglandingdetector name=det device=cuda share-decision=false ! vgposeestimator"}}))
    return 1;
  if (upload) gst_object_unref(upload);
  return 0;
}
