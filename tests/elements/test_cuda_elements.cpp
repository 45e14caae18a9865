// The CUDA elements (built when the plugin has CUDA): vgcudabinarize is a
// drop-in for vgbinarize (both modes), vgcudalanefinder for vglanefinder, and
// vglandingdetector's `device` property. Without
// a CUDA device the tests check the clear errors and the CPU fallback, and the
// GPU comparisons skip with a message; with one they compare the detections.
#include "element_test.h"

#include "cuda_binarize.h"
#include "road/road.h"
#include "scene/scene.h"

#include <gst/app/gstappsink.h>
#include <gst/app/gstappsrc.h>
#include <gst/cuda/gstcudabufferpool.h>
#include <gst/cuda/gstcudacontext.h>
#include <gst/cuda/gstcudaloader.h>
#include <gst/cuda/gstcudamemory.h>
#include <gst/cuda/gstcudautils.h>

#include <dlfcn.h>

#include <cmath>
#include <cstring>
#include <functional>
#include <glib/gstdio.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <unistd.h>
#include <string>
#include <vector>

using namespace vgtest;

namespace {

bool have_device() { return vg::cuda::device_problem().empty(); }

struct Found {
  double x, y;
};

// Runs `description` (ending in "appsink name=out"), returns every frame's
// detections, and the first error ("" when none).
std::vector<std::vector<Found>> run_pipeline(const std::string& description, std::string& error,
                                             const std::function<void(GstElement*)>& at_end = {}) {
  std::vector<std::vector<Found>> frames;
  error.clear();
  GError* parse_error = nullptr;
  GstElement* pipeline = gst_parse_launch(description.c_str(), &parse_error);
  if (!pipeline) {
    error = parse_error ? parse_error->message : "parse failed";
    g_clear_error(&parse_error);
    return frames;
  }
  GstElement* sink = gst_bin_get_by_name(GST_BIN(pipeline), "out");
  GstBus* bus = gst_element_get_bus(pipeline);
  gst_element_set_state(pipeline, GST_STATE_PLAYING);
  // An error stops the stream without an EOS: watch the bus between samples.
  for (int idle = 0; idle < 300;) {
    if (GstMessage* m = gst_bus_pop_filtered(bus, GST_MESSAGE_ERROR)) {
      GError* e = nullptr;
      gst_message_parse_error(m, &e, nullptr);
      error = e ? e->message : "error";
      g_clear_error(&e);
      gst_message_unref(m);
      break;
    }
    GstSample* sample = gst_app_sink_try_pull_sample(GST_APP_SINK(sink), 100 * GST_MSECOND);
    if (!sample) {
      if (gst_app_sink_is_eos(GST_APP_SINK(sink))) break;
      ++idle;
      continue;
    }
    idle = 0;
    std::vector<Found> here;
    if (const VgAnalysisMeta* meta = gst_buffer_get_vg_analysis_meta(gst_sample_get_buffer(sample)))
      for (guint i = 0; i < vg_analysis_meta_n_detections(meta); ++i) {
        const VgDetection* d = vg_analysis_meta_get_detection(meta, i);
        here.push_back({d->x, d->y});
      }
    frames.push_back(here);
    gst_sample_unref(sample);
  }
  gst_object_unref(bus);
  if (at_end) at_end(pipeline);  // its elements' counts, before it stops
  gst_element_set_state(pipeline, GST_STATE_NULL);
  gst_object_unref(sink);
  gst_object_unref(pipeline);
  return frames;
}

// The repository's root: where it was built, or VGUIDE_SOURCE_ROOT (the
// device check runs these tests from a bundle in another checkout).
std::string source_root() {
  const char* moved = g_getenv("VGUIDE_SOURCE_ROOT");
  return moved && *moved ? moved : VGUIDE_SOURCE_ROOT;
}
const std::string kClip = source_root() + "/media/clips/landing-cross.mp4";
// FFmpeg's H.264 decoder, or OpenH264's where it is missing (the device
// check's bundle): both decode the clip to the same bytes.
std::string h264_decoder() {
  GstElementFactory* f = gst_element_factory_find("avdec_h264");
  if (f) gst_object_unref(f);
  return f ? "avdec_h264" : "openh264dec";
}
std::string clip_into(const std::string& detector) {
  return "filesrc location=\"" + kClip + "\" ! qtdemux ! h264parse ! " + h264_decoder() + " ! videoconvert ! " + detector +
         " ! appsink name=out sync=false";
}

// The bundled clip through both chains: the same pads, frame by frame
// (centre within 0.25 px).
void expect_same_pads(const std::string& cpu_chain, const std::string& gpu_chain) {
  std::string error;
  const auto cpu = run_pipeline(clip_into(cpu_chain), error);
  ASSERT_EQ(error, "");
  const auto gpu = run_pipeline(clip_into(gpu_chain), error);
  ASSERT_EQ(error, "");
  ASSERT_EQ(cpu.size(), gpu.size());
  for (size_t i = 0; i < cpu.size(); ++i) {
    ASSERT_EQ(cpu[i].size(), gpu[i].size()) << "frame " << i;
    for (size_t k = 0; k < cpu[i].size(); ++k) {
      EXPECT_NEAR(cpu[i][k].x, gpu[i][k].x, 0.25) << "frame " << i;
      EXPECT_NEAR(cpu[i][k].y, gpu[i][k].y, 0.25) << "frame " << i;
    }
  }
}

// Every property of the CPU element is on its CUDA twin, with the same type
// and default; returns how many there are.
guint expect_twin_properties(const char* cpu_name, const char* gpu_name) {
  GstElement* cpu = gst_element_factory_make(cpu_name, nullptr);
  GstElement* gpu = gst_element_factory_make(gpu_name, nullptr);
  EXPECT_NE(gpu, nullptr) << "the plugin was built with CUDA: " << gpu_name << " must be registered";
  if (!cpu || !gpu) return 0;
  guint n = 0;
  GParamSpec** specs = g_object_class_list_properties(G_OBJECT_GET_CLASS(cpu), &n);
  for (guint i = 0; i < n; ++i) {
    GParamSpec* b = g_object_class_find_property(G_OBJECT_GET_CLASS(gpu), specs[i]->name);
    EXPECT_NE(b, nullptr) << gpu_name << " lacks " << specs[i]->name;
    if (!b) continue;
    EXPECT_EQ(specs[i]->value_type, b->value_type) << specs[i]->name;
    EXPECT_EQ(g_param_values_cmp(specs[i], g_param_spec_get_default_value(specs[i]), g_param_spec_get_default_value(b)),
              0)
        << specs[i]->name;
  }
  g_free(specs);
  EXPECT_NE(g_object_class_find_property(G_OBJECT_GET_CLASS(gpu), "device-id"), nullptr) << gpu_name;
  gst_object_unref(cpu);
  gst_object_unref(gpu);
  return n;
}

}  // namespace

TEST(CudaBinarize, WithoutADeviceStartingFailsPointingToTheCpuElement) {
  if (have_device()) GTEST_SKIP() << "a CUDA device answers: the error path is not reachable here";
  std::string error;
  run_pipeline("videotestsrc num-buffers=2 ! vgcudabinarize ! appsink name=out", error);
  EXPECT_NE(error.find("no CUDA"), std::string::npos) << error;
  EXPECT_NE(error.find("use vgbinarize"), std::string::npos) << error;
}

TEST(CudaBinarize, HasEveryVgbinarizePropertyWithItsDefaultLaneModeIncluded) {
  // (The GPU's widest blur is 31 px, vgbinarize's range is wider; the defaults agree.)
  EXPECT_GE(expect_twin_properties("vgbinarize", "vgcudabinarize"), 15u);
  GstElement* gpu = gst_element_factory_make("vgcudabinarize", nullptr);
  ASSERT_NE(gpu, nullptr);
  EXPECT_NE(g_object_class_find_property(G_OBJECT_GET_CLASS(gpu), "white-s-max"), nullptr);
  EXPECT_NE(g_object_class_find_property(G_OBJECT_GET_CLASS(gpu), "yellow-h-min"), nullptr);
  gst_object_unref(gpu);
}

TEST(CudaBinarize, LanesModeWithoutADeviceFailsPointingToTheCpuElement) {
  if (have_device()) GTEST_SKIP() << "a CUDA device answers: see LanesModeGivesVgbinarizesMask";
  std::string error;
  run_pipeline("videotestsrc num-buffers=2 ! vgcudabinarize mode=lanes ! appsink name=out", error);
  EXPECT_NE(error.find("no CUDA"), std::string::npos) << error;
  EXPECT_NE(error.find("use vgbinarize"), std::string::npos) << error;
}

TEST(CudaBinarize, LanesModeGivesVgbinarizesMask) {
  if (!have_device()) GTEST_SKIP() << "no CUDA device: skipped (" << vg::cuda::device_problem() << ")";
  vgroad::RoadScene scene;
  scene.tree_shadows = true;
  const cv::Mat road = vgroad::render_road(scene, 5, 30);
  cv::Mat masks[2];
  int k = 0;
  for (const char* description : {"vgbinarize mode=lanes gradient-min=60", "vgcudabinarize mode=lanes gradient-min=60"}) {
    auto h = vgtest::harness(description);
    gst_harness_set_src_caps_str(h.get(), vgtest::caps_for(GST_VIDEO_FORMAT_BGR, road.cols, road.rows).c_str());
    GstBuffer* in = gst_buffer_new_allocate(nullptr, road.total() * road.elemSize(), nullptr);
    gst_buffer_fill(in, 0, road.data, road.total() * road.elemSize());
    vgtest::BufferPtr out(gst_harness_push_and_pull(h.get(), in));
    ASSERT_TRUE(out);
    const VgAnalysisMeta* meta = gst_buffer_get_vg_analysis_meta(out.get());
    ASSERT_NE(meta, nullptr);
    GstBuffer* mask = nullptr;
    gint w = 0, h_px = 0, stride = 0;
    ASSERT_TRUE(vg_analysis_meta_get_mask(meta, &mask, &w, &h_px, &stride, nullptr, nullptr));
    GstMapInfo map;
    ASSERT_TRUE(gst_buffer_map(mask, &map, GST_MAP_READ));
    masks[k++] = cv::Mat(h_px, w, CV_8U, map.data, size_t(stride)).clone();
    gst_buffer_unmap(mask, &map);
  }
  EXPECT_GT(cv::countNonZero(masks[0]), 1000);
  EXPECT_EQ(cv::countNonZero(masks[0] != masks[1]), 0);
}

TEST(LandingDetectorDevice, CudaWithoutADeviceIsAnErrorAndAutoRunsOnTheCpu) {
  if (have_device()) GTEST_SKIP() << "a CUDA device answers: see GpuAndCpuFindTheSamePads";
  std::string error;
  run_pipeline(clip_into("vglandingdetector device=cuda"), error);
  EXPECT_NE(error.find("device=cuda"), std::string::npos) << error;
  EXPECT_NE(error.find("device=cpu"), std::string::npos) << error;

  const auto cpu = run_pipeline(clip_into("vglandingdetector device=cpu"), error);
  ASSERT_EQ(error, "");
  const auto autod = run_pipeline(clip_into("vglandingdetector device=auto"), error);
  ASSERT_EQ(error, "");
  ASSERT_EQ(autod.size(), cpu.size());
  ASSERT_GT(cpu.size(), 100u);
  for (size_t i = 0; i < cpu.size(); ++i) EXPECT_EQ(autod[i].size(), cpu[i].size()) << "frame " << i;
}

// The bundled clip through the CPU's chain and the GPU's: the masks differ
// only where a pixel sits at the threshold, and the GPU's rings are the
// filled regions' moments, the CPU's to a tenth of a pixel, so nearly every
// frame with a pad (`fraction` of them) gives the same detection to a
// quarter pixel, and every frame where both found it the same to a pixel.
// With the tracker after the detector, each frame's search starts from the
// last frame's detection: the chains' tenths of a pixel carry over from
// frame to frame (under the CUDA emulator, 135 of 150 frames within a
// quarter pixel, all within 0.65 px), so a tracked chain is held to 0.9.
static void expect_nearly_every_pad_the_same(const std::string& cpu_chain, const std::string& gpu_chain,
                                             double fraction = 0.98) {
  std::string error;
  const auto cpu = run_pipeline(clip_into(cpu_chain), error);
  ASSERT_EQ(error, "");
  const auto gpu = run_pipeline(clip_into(gpu_chain), error);
  ASSERT_EQ(error, "");
  ASSERT_EQ(gpu.size(), cpu.size());
  int same = 0, with_pad = 0, both = 0;
  double worst = 0;
  for (size_t i = 0; i < cpu.size(); ++i) {
    if (cpu[i].empty()) continue;
    ++with_pad;
    if (gpu[i].size() != cpu[i].size()) continue;
    ++both;
    const double d = std::hypot(gpu[i][0].x - cpu[i][0].x, gpu[i][0].y - cpu[i][0].y);
    worst = std::max(worst, d);
    same += d <= 0.25;
  }
  std::printf("%s: %d of %d frames with a pad within 0.25 px of the CPU's, %d with as many, the farthest %.3f px\n",
              gpu_chain.c_str(), same, with_pad, both, worst);
  EXPECT_GT(with_pad, int(cpu.size() / 2));
  EXPECT_GE(same, int(fraction * with_pad)) << same << " of " << with_pad;
  EXPECT_GE(both, int(0.98 * with_pad)) << both << " of " << with_pad;
  EXPECT_LE(worst, 1.0);
}

TEST(LandingDetectorDevice, GpuAndCpuFindTheSamePads) {
  if (const std::string problem = vg::cuda::device_problem(); !problem.empty())
    GTEST_SKIP() << "no CUDA device: skipped (" << problem << ")";
  expect_nearly_every_pad_the_same("vglandingdetector device=cpu", "vglandingdetector device=cuda");
}

// The same with every frame joined and matched by the joiner and the
// matcher themselves (the segment stage's decision not handed on): on the
// CUDA chain, the lines kept on the GPU from the joiner to the matcher.
TEST(LandingDetectorDevice, GpuAndCpuFindTheSamePadsJoiningAndMatchingEveryFrame) {
  if (const std::string problem = vg::cuda::device_problem(); !problem.empty())
    GTEST_SKIP() << "no CUDA device: skipped (" << problem << ")";
  expect_nearly_every_pad_the_same("vglandingdetector device=cpu share-decision=false",
                                   "vglandingdetector device=cuda share-decision=false");
}

// Pipelined (a thread and a queue a stage), the CUDA chain finds what it
// finds in turn: the same pads in every frame, to a hundredth of a pixel
// (the same kernels on the same frames; only the threads differ).
TEST(LandingDetectorDevice, PipelinedCudaFindsWhatItFindsInTurn) {
  if (const std::string problem = vg::cuda::device_problem(); !problem.empty())
    GTEST_SKIP() << "no CUDA device: skipped (" << problem << ")";
  std::string error;
  const auto in_turn = run_pipeline(clip_into("vglandingdetector device=cuda"), error);
  ASSERT_EQ(error, "");
  const auto piped = run_pipeline(clip_into("vglandingdetector device=cuda pipelined=true"), error);
  ASSERT_EQ(error, "");
  ASSERT_EQ(piped.size(), in_turn.size());
  int with_pad = 0;
  for (size_t i = 0; i < in_turn.size(); ++i) {
    ASSERT_EQ(piped[i].size(), in_turn[i].size()) << "frame " << i;
    for (size_t k = 0; k < in_turn[i].size(); ++k) {
      EXPECT_NEAR(piped[i][k].x, in_turn[i][k].x, 0.01) << "frame " << i;
      EXPECT_NEAR(piped[i][k].y, in_turn[i][k].y, 0.01) << "frame " << i;
    }
    with_pad += in_turn[i].empty() ? 0 : 1;
  }
  EXPECT_GT(with_pad, int(in_turn.size() / 2));
}

// With the tracker downstream, the frames after the first are searched in
// its region (the CUDA chain's rings there from the mask on the device):
// the same pads as the CPU chain's, tracked the same way.
TEST(LandingDetectorDevice, TrackedGpuAndCpuFindTheSamePads) {
  if (const std::string problem = vg::cuda::device_problem(); !problem.empty())
    GTEST_SKIP() << "no CUDA device: skipped (" << problem << ")";
  expect_nearly_every_pad_the_same("vglandingdetector device=cpu ! vgposeestimator",
                                   "vglandingdetector device=cuda ! vgposeestimator", 0.9);
}

// A tracked frame's ring is left on the GPU by vgcudaellipsefinder, pending
// on the meta (vgcudarefit.h): a CPU segment stage after it reads it (the
// fit copied back, or, where the refit fails, the CPU's search of the
// tracker's region) and finds the CPU chain's pads.
TEST(LandingDetectorDevice, ATrackedRingLeftOnTheGpuIsTheCpusRingForACpuStageAfter) {
  if (const std::string problem = vg::cuda::device_problem(); !problem.empty())
    GTEST_SKIP() << "no CUDA device: skipped (" << problem << ")";
  expect_nearly_every_pad_the_same(
      "vgbinarize ! vgellipsefinder ! vgsegmentfinder ! vglinejoiner ! vgpatternmatcher ! vgposeestimator",
      "vgcudabinarize ! vgcudaellipsefinder ! vgsegmentfinder ! vglinejoiner ! vgpatternmatcher ! "
      "vgposeestimator",
      0.9);
  // ... and those rings were the GPU's fits (GpuWaits.ATrackedFrame... counts them).
}

// ---- vgcudalanefinder ------------------------------------------------------

TEST(CudaLaneFinder, HasEveryVglanefinderPropertyWithItsDefault) {
  EXPECT_GT(expect_twin_properties("vglanefinder", "vgcudalanefinder"), 20u);
}

TEST(CudaLaneFinder, WithoutADeviceStartingFailsPointingToVglanefinder) {
  if (have_device()) GTEST_SKIP() << "a CUDA device answers: the error path is not reachable here";
  std::string error;
  run_pipeline("videotestsrc num-buffers=2 ! video/x-raw,format=BGR,width=960,height=540 ! vgcudalanefinder ! "
               "appsink name=out",
               error);
  EXPECT_NE(error.find("no CUDA"), std::string::npos) << error;
  EXPECT_NE(error.find("use vglanefinder"), std::string::npos) << error;
}

TEST(CudaLaneFinder, GpuAndCpuFindTheSameLanes) {
  if (!have_device()) GTEST_SKIP() << "no CUDA device: skipped (" << vg::cuda::device_problem() << ")";
  vgroad::RoadScene scene;
  scene.radius_m = -400;
  scene.tree_shadows = true;
  const char* props = " camera-height=1.3 camera-pitch=2 focal-length=900";
  auto cpu = vgtest::harness((std::string("vglanefinder") + props).c_str());
  auto gpu = vgtest::harness((std::string("vgcudalanefinder") + props).c_str());
  for (auto* h : {cpu.get(), gpu.get()})
    gst_harness_set_src_caps_str(h, vgtest::caps_for(GST_VIDEO_FORMAT_BGR, scene.size.width, scene.size.height).c_str());
  for (int f = 0; f < 8; ++f) {
    scene.travelled_m = 2.5 * f;
    const cv::Mat road = vgroad::render_road(scene, 5, 30);
    double offsets[2] = {0, 0};
    guint counts[2] = {0, 0};
    int k = 0;
    for (auto* h : {cpu.get(), gpu.get()}) {
      GstBuffer* in = gst_buffer_new_allocate(nullptr, road.total() * road.elemSize(), nullptr);
      gst_buffer_fill(in, 0, road.data, road.total() * road.elemSize());
      GST_BUFFER_PTS(in) = f * GST_SECOND / 30;
      vgtest::BufferPtr out(gst_harness_push_and_pull(h, in));
      ASSERT_TRUE(out);
      const VgAnalysisMeta* meta = gst_buffer_get_vg_analysis_meta(out.get());
      ASSERT_NE(meta, nullptr);
      counts[k] = vg_analysis_meta_n_lanes(meta);
      if (counts[k]) offsets[k] = vg_analysis_meta_get_lanes(meta, 0)->offset_m;
      ++k;
    }
    EXPECT_EQ(counts[0], 1u) << "frame " << f;
    EXPECT_EQ(counts[1], counts[0]) << "frame " << f;
    EXPECT_EQ(offsets[1], offsets[0]) << "frame " << f;
  }
}

// ---- vgcudasegmentfinder ---------------------------------------------------

TEST(CudaSegmentFinder, HasEveryVgsegmentfinderPropertyWithItsDefault) {
  EXPECT_GT(expect_twin_properties("vgsegmentfinder", "vgcudasegmentfinder"), 15u);
}

TEST(CudaSegmentFinder, WithoutADeviceStartingFailsPointingToVgsegmentfinder) {
  if (have_device()) GTEST_SKIP() << "a CUDA device answers: the error path is not reachable here";
  std::string error;
  run_pipeline("videotestsrc num-buffers=2 ! vgcudasegmentfinder scope=frame ! appsink name=out", error);
  EXPECT_NE(error.find("no CUDA"), std::string::npos) << error;
  EXPECT_NE(error.find("use vgsegmentfinder"), std::string::npos) << error;
}

TEST(CudaSegmentFinder, GpuAndCpuChainsFindTheSamePads) {
  if (!have_device()) GTEST_SKIP() << "no CUDA device: skipped (" << vg::cuda::device_problem() << ")";
  // The bundled clip through the whole chain, the segment stage swapped:
  // the frame search runs on the frames where the rings match nothing.
  auto chain = [](const char* segments) {
    return std::string("vgbinarize ! vgellipsefinder ! ") + segments + " ! vglinejoiner ! vgpatternmatcher";
  };
  expect_same_pads(chain("vgsegmentfinder"), chain("vgcudasegmentfinder"));
}

// ---- vgcudaellipsefinder ---------------------------------------------------

TEST(CudaEllipseFinder, HasEveryVgellipsefinderPropertyWithItsDefault) {
  EXPECT_GE(expect_twin_properties("vgellipsefinder", "vgcudaellipsefinder"), 9u);
}

TEST(CudaEllipseFinder, WithoutADeviceStartingFailsPointingToVgellipsefinder) {
  if (have_device()) GTEST_SKIP() << "a CUDA device answers: the error path is not reachable here";
  std::string error;
  run_pipeline("videotestsrc num-buffers=2 ! vgbinarize ! vgcudaellipsefinder ! appsink name=out", error);
  EXPECT_NE(error.find("no CUDA"), std::string::npos) << error;
  EXPECT_NE(error.find("use vgellipsefinder"), std::string::npos) << error;
}

TEST(CudaEllipseFinder, GpuAndCpuChainsFindTheSamePads) {
  if (!have_device()) GTEST_SKIP() << "no CUDA device: skipped (" << vg::cuda::device_problem() << ")";
  auto chain = [](const char* rings) {
    return std::string("vgbinarize ! ") + rings + " ! vgsegmentfinder ! vglinejoiner ! vgpatternmatcher";
  };
  // Its rings are the filled regions' moments, the contours' fits to a
  // tenth of a pixel: nearly every frame the same (under the emulator, one
  // frame of the clip 0.28 px off).
  expect_nearly_every_pad_the_same(chain("vgellipsefinder"), chain("vgcudaellipsefinder"));
}

// ---- vgcudapatternmatcher --------------------------------------------------

TEST(CudaPatternMatcher, HasEveryVgpatternmatcherPropertyWithItsDefault) {
  EXPECT_GE(expect_twin_properties("vgpatternmatcher", "vgcudapatternmatcher"), 9u);
}

TEST(CudaPatternMatcher, WithoutADeviceStartingFailsPointingToVgpatternmatcher) {
  if (have_device()) GTEST_SKIP() << "a CUDA device answers: the error path is not reachable here";
  std::string error;
  run_pipeline("videotestsrc num-buffers=2 ! vgbinarize ! vgellipsefinder ! vgsegmentfinder ! vglinejoiner ! "
               "vgcudapatternmatcher ! appsink name=out",
               error);
  EXPECT_NE(error.find("no CUDA"), std::string::npos) << error;
  EXPECT_NE(error.find("use vgpatternmatcher"), std::string::npos) << error;
}

TEST(CudaPatternMatcher, GpuAndCpuChainsFindTheSamePads) {
  if (!have_device()) GTEST_SKIP() << "no CUDA device: skipped (" << vg::cuda::device_problem() << ")";
  // far-ring-radius past every ring of the clip: each ring's figure is also
  // compared with the drawing, on the GPU in the one chain.
  auto chain = [](const char* patterns) {
    return std::string("vgbinarize ! vgellipsefinder ! vgsegmentfinder ! vglinejoiner ! ") + patterns +
           " far-ring-radius=1000";
  };
  expect_same_pads(chain("vgpatternmatcher"), chain("vgcudapatternmatcher"));
}

// ---- vgcudalinejoiner ------------------------------------------------------

TEST(CudaLineJoiner, HasEveryVglinejoinerPropertyWithItsDefault) {
  EXPECT_GE(expect_twin_properties("vglinejoiner", "vgcudalinejoiner"), 6u);
}

TEST(CudaLineJoiner, WithoutADeviceStartingFailsPointingToVglinejoiner) {
  if (have_device()) GTEST_SKIP() << "a CUDA device answers: the error path is not reachable here";
  std::string error;
  run_pipeline("videotestsrc num-buffers=2 ! vgbinarize ! vgellipsefinder ! vgsegmentfinder ! vgcudalinejoiner ! "
               "appsink name=out",
               error);
  EXPECT_NE(error.find("no CUDA"), std::string::npos) << error;
  EXPECT_NE(error.find("use vglinejoiner"), std::string::npos) << error;
}

TEST(CudaLineJoiner, GpuAndCpuChainsFindTheSamePads) {
  if (!have_device()) GTEST_SKIP() << "no CUDA device: skipped (" << vg::cuda::device_problem() << ")";
  // The segment stage's decision not handed on: every frame is joined here.
  auto chain = [](const char* joiner) {
    return std::string("vgbinarize ! vgellipsefinder ! vgsegmentfinder share-decision=false ! ") + joiner +
           " ! vgpatternmatcher";
  };
  expect_same_pads(chain("vglinejoiner"), chain("vgcudalinejoiner"));
}

TEST(CudaLineJoiner, ItsPendingLinesReadByCpuStagesAreTheCpusLines) {
  // After vgcudabinarize the frame's gray is on the GPU, so the joiner leaves
  // its lines pending on the meta; here the CPU matcher (and a tee's two
  // branches) read them: the same pads as the CPU chain's, frame by frame.
  if (!have_device()) GTEST_SKIP() << "no CUDA device: skipped (" << vg::cuda::device_problem() << ")";
  auto chain = [](const char* binarize, const char* joiner) {
    return std::string(binarize) + " ! vgellipsefinder ! vgsegmentfinder share-decision=false ! " + joiner +
           " ! tee name=t t. ! queue ! vgoverlay ! fakesink t. ! queue ! vgpatternmatcher";
  };
  expect_same_pads(chain("vgbinarize", "vglinejoiner"), chain("vgcudabinarize", "vgcudalinejoiner"));
}

// ---- CUDA memory in --------------------------------------------------------

namespace {

bool sink_accepts(const char* factory, const char* caps_text) {
  GstElement* e = gst_element_factory_make(factory, nullptr);
  EXPECT_NE(e, nullptr) << factory;
  if (!e) return false;
  GstPad* sink = gst_element_get_static_pad(e, "sink");
  GstCaps* caps = gst_caps_from_string(caps_text);
  const bool ok = gst_pad_query_accept_caps(sink, caps);
  gst_caps_unref(caps);
  gst_object_unref(sink);
  gst_object_unref(e);
  return ok;
}

}  // namespace

TEST(CudaMemoryIn, EveryCudaTwinTakesCudaMemoryAndSystemMemoryTheCpuElementsSystemMemoryOnly) {
  const char* cuda_nv12 = "video/x-raw(memory:CUDAMemory),format=NV12,width=640,height=480,framerate=30/1";
  const char* system_nv12 = "video/x-raw,format=NV12,width=640,height=480,framerate=30/1";
  for (const char* twin : {"vgcudabinarize", "vgcudaellipsefinder", "vgcudasegmentfinder", "vgcudalinejoiner",
                           "vgcudapatternmatcher", "vgcudalanefinder"}) {
    EXPECT_TRUE(sink_accepts(twin, cuda_nv12)) << twin;
    EXPECT_TRUE(sink_accepts(twin, system_nv12)) << twin;
    EXPECT_FALSE(sink_accepts(twin, "video/x-raw(memory:CUDAMemory),format=YUY2,width=640,height=480,"
                                    "framerate=30/1"))
        << twin << ": the formats are the CPU element's";
  }
  for (const char* cpu : {"vgbinarize", "vgellipsefinder", "vgsegmentfinder", "vglinejoiner", "vgpatternmatcher"}) {
    EXPECT_FALSE(sink_accepts(cpu, cuda_nv12)) << cpu << ": a CPU element takes system memory (add cudadownload)";
    EXPECT_TRUE(sink_accepts(cpu, system_nv12)) << cpu;
  }
  // What reads no pixels takes the frame where it lies: a CUDA chain fed by
  // cudaupload keeps its tracker and its sink, nothing copied down for them.
  for (const char* meta_only : {"vgposeestimator", "vgdetectionsink"}) {
    EXPECT_TRUE(sink_accepts(meta_only, cuda_nv12)) << meta_only;
    EXPECT_TRUE(sink_accepts(meta_only, system_nv12)) << meta_only;
  }
}

TEST(CudaMemoryIn, ACudaTwinRefusingAFormatSaysItTakesSystemOrCudaMemory) {
  // Caps it cannot take, forced on it (a harness's caps event: in a
  // pipeline the caps query would refuse them before): the error names both
  // memories. The caps come after start, which needs a device.
  if (!have_device()) GTEST_SKIP() << "no CUDA device: skipped (" << vg::cuda::device_problem() << ")";
  auto h = vgtest::harness("vgcudaellipsefinder");
  gst_harness_set_src_caps_str(h.get(), vgtest::caps_for(GST_VIDEO_FORMAT_YUY2, 64, 48).c_str());
  const cv::Mat gray(48, 64, CV_8UC1, cv::Scalar(255));
  EXPECT_EQ(gst_harness_push(h.get(), vgtest::make_buffer(gray, GST_VIDEO_FORMAT_YUY2)), GST_FLOW_NOT_NEGOTIATED);
  const std::string error = vgtest::first_error(vgtest::bus_of(h.get()));
  EXPECT_NE(error.find("cannot take"), std::string::npos) << error;
  EXPECT_NE(error.find("system or CUDA memory"), std::string::npos) << error;
}

// ---- GPU waits ---------------------------------------------------------------

// Every CUDA twin tells how often it waited for the GPU (its host waits a
// frame: bench-cuda-pipeline prints them), read-only and none before it ran;
// on a GPU, a CUDA chain's binarize waits for nothing.
TEST(GpuWaits, EveryCudaTwinCountsItsWaitsForTheGpu) {
  for (const char* twin : {"vgcudabinarize", "vgcudaellipsefinder", "vgcudasegmentfinder", "vgcudalinejoiner",
                           "vgcudapatternmatcher", "vgcudalanefinder"}) {
    GstElement* e = gst_element_factory_make(twin, nullptr);
    ASSERT_NE(e, nullptr) << twin;
    for (const char* count : {"gpu-waits", "gpu-allocations"}) {
      GParamSpec* spec = g_object_class_find_property(G_OBJECT_GET_CLASS(e), count);
      ASSERT_NE(spec, nullptr) << twin << " " << count;
      EXPECT_EQ(spec->value_type, G_TYPE_UINT64) << twin;
      EXPECT_TRUE(spec->flags & G_PARAM_READABLE) << twin;
      EXPECT_FALSE(spec->flags & G_PARAM_WRITABLE) << twin << " " << count << ": a count, not a setting";
      guint64 n = 1;
      g_object_get(e, count, &n, nullptr);
      EXPECT_EQ(n, 0u) << twin << " " << count << " before it ran";
    }
    guint64 waits = 1;
    g_object_get(e, "gpu-waits", &waits, nullptr);
    EXPECT_EQ(waits, 0u) << twin;
    gst_object_unref(e);
  }
}

namespace {

// The uint64 count `property` of the elements in `bin` (bins' included)
// that have it, summed; only those made by `factory` when it is given.
guint64 count_in(GstBin* bin, const char* property, const char* factory = nullptr) {
  guint64 total = 0;
  GstIterator* it = gst_bin_iterate_recurse(bin);
  GValue item = G_VALUE_INIT;
  while (gst_iterator_next(it, &item) == GST_ITERATOR_OK) {
    GstElement* e = GST_ELEMENT(g_value_get_object(&item));
    GstElementFactory* f = gst_element_get_factory(e);
    const bool wanted = factory ? f && !std::strcmp(GST_OBJECT_NAME(f), factory)
                                : g_object_class_find_property(G_OBJECT_GET_CLASS(e), property) != nullptr;
    if (wanted) {
      guint64 n = 0;
      g_object_get(e, property, &n, nullptr);
      total += n;
    }
    g_value_reset(&item);
  }
  g_value_unset(&item);
  gst_iterator_free(it);
  return total;
}

// Plays `description` to its end and gives the gpu-waits of its elements
// `names`, in that order (empty when it did not reach its end).
std::vector<guint64> gpu_waits_after(const std::string& description, const std::vector<std::string>& names) {
  std::vector<guint64> waits;
  GError* parse_error = nullptr;
  GstElement* pipeline = gst_parse_launch(description.c_str(), &parse_error);
  EXPECT_NE(pipeline, nullptr) << (parse_error ? parse_error->message : "");
  g_clear_error(&parse_error);
  if (!pipeline) return waits;
  gst_element_set_state(pipeline, GST_STATE_PLAYING);
  GstBus* bus = gst_element_get_bus(pipeline);
  GstMessage* m = gst_bus_timed_pop_filtered(bus, 60 * GST_SECOND, GstMessageType(GST_MESSAGE_EOS | GST_MESSAGE_ERROR));
  const bool ended = m && GST_MESSAGE_TYPE(m) == GST_MESSAGE_EOS;
  EXPECT_TRUE(ended) << description;
  if (m) gst_message_unref(m);
  gst_object_unref(bus);
  for (const std::string& name : ended ? names : std::vector<std::string>{}) {
    GstElement* e = gst_bin_get_by_name(GST_BIN(pipeline), name.c_str());
    guint64 w = G_MAXUINT64;
    if (e) g_object_get(e, "gpu-waits", &w, nullptr);
    EXPECT_NE(e, nullptr) << name;
    if (e) gst_object_unref(e);
    waits.push_back(w);
  }
  gst_element_set_state(pipeline, GST_STATE_NULL);
  gst_object_unref(pipeline);
  return waits;
}

// Plays `description` to its end; the gpu-waits (or another count,
// `property`) of its elements (bins' included) made by `factory`, summed,
// and in `frames` how many buffers reached the element named "out" (-1 when
// the pipeline did not end).
guint64 factory_gpu_waits_after(const std::string& description, const char* factory, int& frames,
                                const char* property = "gpu-waits") {
  frames = -1;
  GError* parse_error = nullptr;
  GstElement* pipeline = gst_parse_launch(description.c_str(), &parse_error);
  EXPECT_NE(pipeline, nullptr) << (parse_error ? parse_error->message : "");
  g_clear_error(&parse_error);
  if (!pipeline) return 0;
  GstElement* out = gst_bin_get_by_name(GST_BIN(pipeline), "out");
  GstPad* pad = out ? gst_element_get_static_pad(out, "sink") : nullptr;
  int seen = 0;
  if (pad)
    gst_pad_add_probe(pad, GST_PAD_PROBE_TYPE_BUFFER,
                      [](GstPad*, GstPadProbeInfo*, gpointer data) {
                        ++*static_cast<int*>(data);
                        return GST_PAD_PROBE_OK;
                      },
                      &seen, nullptr);
  gst_element_set_state(pipeline, GST_STATE_PLAYING);
  GstBus* bus = gst_element_get_bus(pipeline);
  GstMessage* m = gst_bus_timed_pop_filtered(bus, 120 * GST_SECOND, GstMessageType(GST_MESSAGE_EOS | GST_MESSAGE_ERROR));
  const bool ended = m && GST_MESSAGE_TYPE(m) == GST_MESSAGE_EOS;
  EXPECT_TRUE(ended) << description;
  if (m) gst_message_unref(m);
  gst_object_unref(bus);
  const guint64 total = count_in(GST_BIN(pipeline), property, factory);
  if (ended) frames = seen;
  if (pad) gst_object_unref(pad);
  if (out) gst_object_unref(out);
  gst_element_set_state(pipeline, GST_STATE_NULL);
  gst_object_unref(pipeline);
  return total;
}

}  // namespace

TEST(GpuWaits, TrackedFramesCostTheSegmentStageAboutAWaitAFrame) {
  // The bundled clip, tracked (vgposeestimator's search region and
  // predicted ring): a tracked frame's two tries' patches are one run, and a
  // frame search after a frame search is queued ahead, so the segment stage
  // waits about once a frame (before: once more for each second try, 26 of
  // the cross clip's 139 tracked frames, and for each frame search).
  if (!have_device()) GTEST_SKIP() << "no CUDA device: skipped (" << vg::cuda::device_problem() << ")";
  int frames = 0;
  const guint64 waits = factory_gpu_waits_after(
      "filesrc location=\"" + kClip + "\" ! qtdemux ! h264parse ! " + h264_decoder() +
          " ! videoconvert ! vglandingdetector device=cuda ! vgposeestimator ! fakesink name=out sync=false",
      "vgcudasegmentfinder", frames);
  ASSERT_GT(frames, 100);
  std::printf("vgcudasegmentfinder: %llu waits in %d frames\n", static_cast<unsigned long long>(waits), frames);
  EXPECT_GE(waits, guint64(frames) * 9 / 10) << "the rings' patches are waited for, most frames";
  // Each run of frames that fall back to the frame search still waits on
  // its first frame for the rings' patches and then for the gate (with the
  // search queued before it): one more, a few a clip.
  EXPECT_LE(waits, guint64(frames) * 5 / 4) << "the second tries or the frame searches waited for alone";
}

TEST(GpuWaits, ATrackedFrameCostsTheWholeChainAboutOneWait) {
  // A tracked frame's ring stays on the GPU from the ellipse stage to the
  // segment stage (refitted and fitted there, its patch planned there): the
  // ellipse stage waits for nothing, the segment stage's one wait lands the
  // ring too, and the joiner and the matcher take its decision. So the
  // chain waits about once a tracked frame (before: twice), a few more for
  // the clip's untracked frames and frame searches.
  if (!have_device()) GTEST_SKIP() << "no CUDA device: skipped (" << vg::cuda::device_problem() << ")";
  const std::string chain = "filesrc location=\"" + kClip + "\" ! qtdemux ! h264parse ! " + h264_decoder() +
                            " ! videoconvert ! vglandingdetector device=cuda ! vgposeestimator ! fakesink name=out "
                            "sync=false";
  int frames = 0, again = 0, mixed_frames = 0;
  const guint64 ellipse = factory_gpu_waits_after(chain, "vgcudaellipsefinder", frames);
  const guint64 all = factory_gpu_waits_after(chain, nullptr, again);
  const guint64 refits = factory_gpu_waits_after(chain, "vgcudaellipsefinder", again, "refits-on-gpu");
  ASSERT_GT(frames, 100);
  ASSERT_EQ(again, frames);
  std::printf("a tracked CUDA chain: %llu waits in %d frames, the ellipse stage's %llu; %llu rings refitted on the "
              "GPU\n", static_cast<unsigned long long>(all), frames, static_cast<unsigned long long>(ellipse),
              static_cast<unsigned long long>(refits));
  EXPECT_LE(ellipse, guint64(frames) / 8) << "the tracked frames' rings are waited for by the ellipse stage";
  EXPECT_GE(refits, guint64(frames) * 4 / 5) << "the tracked frames' rings were not the GPU's fits";
  EXPECT_LE(all, guint64(frames) * 5 / 4) << "a tracked frame waits more than once";
  EXPECT_GE(all, guint64(frames) * 9 / 10) << "the segment stage's patches are waited for, most frames";
  // A CPU segment stage after it reads the GPU's rings too (one wait there,
  // on its thread: counted by no element).
  const guint64 mixed_refits = factory_gpu_waits_after(
      "filesrc location=\"" + kClip + "\" ! qtdemux ! h264parse ! " + h264_decoder() +
          " ! videoconvert ! vgcudabinarize ! vgcudaellipsefinder ! vgsegmentfinder ! vglinejoiner ! "
          "vgpatternmatcher ! vgposeestimator ! fakesink name=out sync=false",
      "vgcudaellipsefinder", mixed_frames, "refits-on-gpu");
  EXPECT_EQ(mixed_frames, frames);
  EXPECT_GE(mixed_refits, guint64(frames) * 4 / 5) << "a CPU stage after: the rings were not the GPU's fits";
}

TEST(GpuDecisions, ATrackedFramesTriesAreDecidedOnTheGpu) {
  // A tracked frame's first try (the ring's ink outlines' sides) and its
  // second (the Hough's lines too: 26 of the cross clip's 139 tracked
  // frames, bench-tracked-tries) are joined and matched on the GPU behind
  // the ring's patch (cuda/cuda_decision.h), and vgcudasegmentfinder takes
  // that decision (decisions-on-gpu): on most frames of the bundled clip.
  // The pads are the CPU chain's (TrackedGpuAndCpuFindTheSamePads).
  if (!have_device()) GTEST_SKIP() << "no CUDA device: skipped (" << vg::cuda::device_problem() << ")";
  int frames = 0;
  const guint64 decisions = factory_gpu_waits_after(
      "filesrc location=\"" + kClip + "\" ! qtdemux ! h264parse ! " + h264_decoder() +
          " ! videoconvert ! vglandingdetector device=cuda ! vgposeestimator ! fakesink name=out sync=false",
      "vgcudasegmentfinder", frames, "decisions-on-gpu");
  ASSERT_GT(frames, 100);
  std::printf("vgcudasegmentfinder: %llu tries decided on the GPU in %d frames\n",
              static_cast<unsigned long long>(decisions), frames);
  // Under the emulator 122 tries, 93 first tries and 29 second ones (46
  // tracked frames have a ring under 1.1 times far-ring-radius: their
  // figures are compared on the CPU).
  EXPECT_GE(decisions, guint64(frames) * 2 / 3) << "the tracked frames' tries were decided on the CPU";
  // Untracked, nothing is decided there.
  int untracked_frames = 0;
  const guint64 untracked = factory_gpu_waits_after(
      "filesrc location=\"" + kClip + "\" ! qtdemux ! h264parse ! " + h264_decoder() +
          " ! videoconvert ! vglandingdetector device=cuda ! fakesink name=out sync=false",
      "vgcudasegmentfinder", untracked_frames, "decisions-on-gpu");
  EXPECT_EQ(untracked_frames, frames);
  EXPECT_EQ(untracked, 0u);
}

TEST(GpuWaits, TheJoinerWaitsForNothingAndTheMatcherOnceForBoth) {
  // The lines stay on the GPU from vgcudalinejoiner to vgcudapatternmatcher:
  // the joiner leaves them pending on the meta, the matcher reads them on the
  // device, and its one wait a frame lands the joiner's copy back too (the
  // segment stage's decision, when there is one, not handed on).
  if (!have_device()) GTEST_SKIP() << "no CUDA device: skipped (" << vg::cuda::device_problem() << ")";
  constexpr int kFrames = 20;
  const std::vector<guint64> waits = gpu_waits_after(
      "videotestsrc num-buffers=" + std::to_string(kFrames) +
          " pattern=ball ! video/x-raw,format=I420,width=640,height=480 ! vgcudabinarize ! vgcudaellipsefinder ! "
          "vgcudasegmentfinder share-decision=false ! vgcudalinejoiner name=join ! vgcudapatternmatcher name=match ! "
          "fakesink",
      {"join", "match"});
  ASSERT_EQ(waits.size(), 2u);
  EXPECT_EQ(waits[0], 0u) << "the joiner's lines left pending on the meta, on the GPU";
  // One a frame, and at most two more: a copy-back block that grows (the
  // far rings' blurred figures, the first time they come) lands the copies
  // queued into it first (Downloads::stage).
  EXPECT_GE(waits[1], guint64(kFrames)) << "one wait a frame for the matcher's rules and the joiner's lines";
  EXPECT_LE(waits[1], guint64(kFrames) + 2) << "one wait a frame for the matcher's rules and the joiner's lines";
}

// A rendered scene as a source of `frames` I420 copies of it, for a
// pipeline description: written once to a PNG (in `png`, for the caller to
// remove) and decoded once (imagefreeze repeats it), so the source is never
// the slowest part. Empty when the PNG cannot be written.
std::string scene_source(const vg::media::SceneParams& p, int frames, const char* tag, std::string& png) {
  png = std::string(g_get_tmp_dir()) + "/vguide-" + tag + "-" + std::to_string(getpid()) + ".png";
  if (!cv::imwrite(png, vg::media::render_scene(p).image)) return "";
  return "filesrc location=\"" + png + "\" ! pngdec ! videoconvert ! video/x-raw,format=I420 ! imagefreeze num-buffers=" +
         std::to_string(frames) + " ! video/x-raw,framerate=30/1 ! ";
}

// Whether every queue in `bin` (its bins' too) holds as many frames as it
// may (and there is one).
bool queues_full(GstBin* bin) {
  GstIterator* it = gst_bin_iterate_recurse(bin);
  GValue item = G_VALUE_INIT;
  bool all = true, any = false;
  while (gst_iterator_next(it, &item) == GST_ITERATOR_OK) {
    auto* e = GST_ELEMENT(g_value_get_object(&item));
    GstElementFactory* f = gst_element_get_factory(e);
    if (f && std::strcmp(GST_OBJECT_NAME(f), "queue") == 0) {
      guint level = 0, most = 0;
      g_object_get(e, "current-level-buffers", &level, "max-size-buffers", &most, nullptr);
      any = true;
      all = all && level >= most;
    }
    g_value_reset(&item);
  }
  g_value_unset(&item);
  gst_iterator_free(it);
  return any && all;
}

// The CUDA elements' GPU allocations (gpu-allocations), summed, at each
// frame's exit from `description` (its sink named out). With `fill`, the
// sink holds frame `kFillFrame` until every queue upstream has been full for
// a second (at most 60 s): the most frames the pipeline can have alive at
// once are alive then, and the pools keep what they used. Frame 25, not an
// earlier one: a tracked pipelined chain's ellipse stage runs up to 13
// frames ahead of the tracker (4 queues of 2 frames, 5 stage threads), and
// only the frames it searched after the tracker's first search region hold
// a refit slot; held at frame 5, some of the frames alive were searched
// before it, and the chain's peak (one refit slot more: its event, three
// device buffers and two page-locked ones, 6 allocations) came after the
// warm-up.
constexpr size_t kFillFrame = 25;
std::vector<guint64> gpu_allocations_by_frame(const std::string& description, bool fill = false) {
  std::vector<guint64> counts;
  GError* parse_error = nullptr;
  GstElement* pipeline = gst_parse_launch(description.c_str(), &parse_error);
  EXPECT_NE(pipeline, nullptr) << (parse_error ? parse_error->message : "");
  g_clear_error(&parse_error);
  if (!pipeline) return counts;
  struct Probe {
    GstBin* bin;
    std::vector<guint64>* counts;
    bool fill;
  } probe{GST_BIN(pipeline), &counts, fill};
  GstElement* out = gst_bin_get_by_name(GST_BIN(pipeline), "out");
  EXPECT_NE(out, nullptr);
  GstPad* pad = out ? gst_element_get_static_pad(out, "sink") : nullptr;
  if (pad)
    gst_pad_add_probe(pad, GST_PAD_PROBE_TYPE_BUFFER,
                      [](GstPad*, GstPadProbeInfo*, gpointer data) {
                        auto* p = static_cast<Probe*>(data);
                        p->counts->push_back(count_in(p->bin, "gpu-allocations"));
                        if (p->fill && p->counts->size() == kFillFrame) {
                          for (int full = 0, waited = 0; full < 10 && waited < 600; ++waited) {
                            g_usleep(100 * 1000);
                            full = queues_full(p->bin) ? full + 1 : 0;
                          }
                        }
                        return GST_PAD_PROBE_OK;
                      },
                      &probe, nullptr);
  gst_element_set_state(pipeline, GST_STATE_PLAYING);
  GstBus* bus = gst_element_get_bus(pipeline);
  GstMessage* m = gst_bus_timed_pop_filtered(bus, 120 * GST_SECOND, GstMessageType(GST_MESSAGE_EOS | GST_MESSAGE_ERROR));
  EXPECT_TRUE(m && GST_MESSAGE_TYPE(m) == GST_MESSAGE_EOS) << description;
  if (m) gst_message_unref(m);
  gst_object_unref(bus);
  gst_element_set_state(pipeline, GST_STATE_NULL);
  if (pad) gst_object_unref(pad);
  if (out) gst_object_unref(out);
  gst_object_unref(pipeline);
  return counts;
}

namespace {

// A 720p frame with a cross pad (200 px across) among three distractors, in
// noise: the allocations' and the copies' scene.
vg::media::SceneParams cross_pad_720p() {
  vg::media::SceneParams p;
  p.frame = {1280, 720};
  p.pattern = vg::Pattern::Cross;
  p.diameter_px = 200.f;
  p.noise_sigma = 3.f;
  p.distractors = 3;
  return p;
}

}  // namespace

TEST(GpuAllocations, AfterTheFirstFramesACudaChainAllocatesNothing) {
  // Issue 4: no allocation a frame. The stages' buffers grow to the frame's
  // size and the frames in flight, then are reused: on a repeated frame,
  // in turn and pipelined (a queue and a thread a stage), with the segment
  // stage's decision taken and without (the CUDA join's per-frame slots),
  // and tracked (the refits' per-frame slots), nothing is allocated after
  // the first frames.
  if (!have_device()) GTEST_SKIP() << "no CUDA device: skipped (" << vg::cuda::device_problem() << ")";
  // A pipelined chain's frames alive at once grow until its queues are
  // full, which on a loaded machine may be late (under the CUDA emulator
  // with two CPU hogs, 4 to 18 allocations after frame 40, each frame alive
  // more holding a mask, a gray and their events): its sink holds a frame
  // until they are full (gpu_allocations_by_frame's `fill`), and after that
  // no chain allocates.
  constexpr int kFrames = 90, kWarm = 40;
  static_assert(kFillFrame < size_t(kWarm), "the pipelined chains fill within the warm-up");
  const vg::media::SceneParams p = cross_pad_720p();
  // Decoded once: the detector, not the source, is the slowest part, so a
  // pipelined detector's queues fill (its most frames in flight) within
  // the warm-up.
  std::string png;
  const std::string source = scene_source(p, kFrames, "alloc-pad", png);
  ASSERT_NE(source, "") << png;
  std::vector<std::pair<std::string, std::vector<guint64>>> runs;
  for (const char* detector : {"vglandingdetector device=cuda", "vglandingdetector device=cuda pipelined=true",
                               "vglandingdetector device=cuda share-decision=false",
                               "vglandingdetector device=cuda pipelined=true share-decision=false",
                               // tracked: each frame's refit in a slot of its own, left on the GPU
                               "vglandingdetector device=cuda ! vgposeestimator",
                               "vglandingdetector device=cuda pipelined=true ! vgposeestimator"})
    runs.emplace_back(detector, gpu_allocations_by_frame(source + detector + " ! fakesink name=out sync=false",
                                                         std::strstr(detector, "pipelined=true") != nullptr));
  g_remove(png.c_str());
  for (const auto& [detector, counts] : runs) {
    ASSERT_EQ(counts.size(), size_t(kFrames)) << detector;
    std::printf("%s: %llu GPU allocations by frame %d, %llu by frame %d\n", detector.c_str(),
                static_cast<unsigned long long>(counts[kWarm - 1]), kWarm,
                static_cast<unsigned long long>(counts.back()), kFrames);
    EXPECT_GT(counts.back(), 0u) << detector << ": the first frame allocates";
    EXPECT_EQ(counts.back(), counts[kWarm - 1]) << detector << ": allocated after frame " << kWarm;
  }
}

TEST(GpuWaits, ThePadsTheRingsFindCostTheJoinerAndTheMatcherNoWait) {
  // The segment stage decides whether the rings' segments match a pattern
  // (its join and match, with the defaults); the default joiner and matcher
  // take that decision: no work on the GPU, no wait, and the pad on every
  // frame.
  if (!have_device()) GTEST_SKIP() << "no CUDA device: skipped (" << vg::cuda::device_problem() << ")";
  constexpr int kFrames = 12;
  vg::media::SceneParams p;
  p.frame = {640, 480};
  p.pattern = vg::Pattern::Triangles;
  p.diameter_px = 160.f;
  p.rotation_deg = 30.f;
  p.noise_sigma = 3.f;
  std::string png, error;
  const std::string source = scene_source(p, kFrames, "ring-pad", png);
  ASSERT_NE(source, "") << png;
  const auto frames = run_pipeline(
      source + "vgcudabinarize ! vgcudaellipsefinder ! vgcudasegmentfinder ! vgcudalinejoiner name=join ! "
               "vgcudapatternmatcher name=match ! appsink name=out sync=false",
      error, [](GstElement* done) {
        for (const char* name : {"join", "match"}) {
          GstElement* e = gst_bin_get_by_name(GST_BIN(done), name);
          if (!e) {
            ADD_FAILURE() << "no " << name;
            continue;
          }
          guint64 waits = 1, taken = 0;
          g_object_get(e, "gpu-waits", &waits, "frames-taken", &taken, nullptr);
          gst_object_unref(e);
          EXPECT_EQ(waits, 0u) << name;
          EXPECT_EQ(taken, guint64(kFrames)) << name << ": the segment stage's decision taken every frame";
        }
      });
  g_remove(png.c_str());
  ASSERT_EQ(error, "");
  ASSERT_EQ(frames.size(), size_t(kFrames));
  for (size_t i = 0; i < frames.size(); ++i) EXPECT_EQ(frames[i].size(), 1u) << "frame " << i;
}

TEST(GpuWaits, AFrameSearchAfterAFrameSearchIsQueuedAheadAndWaitedForOnce) {
  // A pad too close for rings: every frame falls back to the frame search
  // (behind its gate). After the first, vgcudasegmentfinder queues both at
  // the frame's start, and one wait (the gate's, or the rings') lands all.
  if (!have_device()) GTEST_SKIP() << "no CUDA device: skipped (" << vg::cuda::device_problem() << ")";
  constexpr int kFrames = 12;
  vg::media::SceneParams p;
  p.frame = {640, 480};
  p.diameter_px = 1.5f * 480.f;
  p.center = {330.f, 250.f};
  p.noise_sigma = 3.f;
  std::string png, error;
  const std::string source = scene_source(p, kFrames, "close-pad", png);
  ASSERT_NE(source, "") << png;
  const auto frames = run_pipeline(source + "vgcudabinarize ! vgcudaellipsefinder ! vgcudasegmentfinder name=seg ! "
                                            "vgcudalinejoiner ! vgcudapatternmatcher ! appsink name=out sync=false",
                                   error, [](GstElement* done) {
                                     GstElement* seg = gst_bin_get_by_name(GST_BIN(done), "seg");
                                     guint64 waits = 0;
                                     g_object_get(seg, "gpu-waits", &waits, nullptr);
                                     gst_object_unref(seg);
                                     // The first frame: its gate's wait lands the search queued before it
                                     // (and its rings' patches, if any, one more); then one a frame.
                                     EXPECT_LE(waits, guint64(kFrames + 1)) << "the frame search waited for alone";
                                     EXPECT_GE(waits, guint64(kFrames)) << "a wait a frame at least";
                                   });
  g_remove(png.c_str());
  ASSERT_EQ(error, "");
  ASSERT_EQ(frames.size(), size_t(kFrames));
  for (size_t i = 0; i < frames.size(); ++i) EXPECT_EQ(frames[i].size(), 1u) << "frame " << i << ": the close pad";
}

TEST(GpuWaits, ACudaChainsBinarizeWaitsForNothing) {
  if (!have_device()) GTEST_SKIP() << "no CUDA device: skipped (" << vg::cuda::device_problem() << ")";
  const std::vector<guint64> waits = gpu_waits_after(
      "videotestsrc num-buffers=20 pattern=ball ! video/x-raw,format=I420,width=640,height=480 ! "
      "vgcudabinarize name=bin ! vgcudaellipsefinder name=rings ! fakesink",
      {"bin", "rings"});
  ASSERT_EQ(waits.size(), 2u);
  EXPECT_EQ(waits[0], 0u) << "a frame in system memory: its work queued, the next stage's stream waits for it";
  EXPECT_GE(waits[1], 20u) << "the ring stage waits for its rings, every frame";
}

namespace {

// The CUDA emulator's copy counters (vgCudaEmulatorCopies, in its
// libcuda.so.1): the bytes copied up and down since the process began.
// Null on a real driver, which has no such counters.
using CopiesFn = void (*)(unsigned long long*, unsigned long long*, unsigned long long*, unsigned long long*);
CopiesFn emulator_copies() {
  void* lib = dlopen("libcuda.so.1", RTLD_NOW | RTLD_NOLOAD);
  auto* f = lib ? reinterpret_cast<CopiesFn>(dlsym(lib, "vgCudaEmulatorCopies")) : nullptr;
  if (lib) dlclose(lib);  // NOLOAD's reference only: the library stays loaded
  return f;
}

// A rendered scene as one NV12 frame (Y plane, then interleaved UV).
std::vector<uint8_t> nv12_scene(const vg::media::SceneParams& p) {
  const cv::Mat bgr = vg::media::render_scene(p).image;
  cv::Mat i420;
  cv::cvtColor(bgr, i420, cv::COLOR_BGR2YUV_I420);
  const size_t luma = size_t(bgr.cols) * bgr.rows, chroma = luma / 4;
  std::vector<uint8_t> nv12(luma + 2 * chroma);
  std::memcpy(nv12.data(), i420.data, luma);
  for (size_t k = 0; k < chroma; ++k) {
    nv12[luma + 2 * k] = i420.data[luma + k];
    nv12[luma + 2 * k + 1] = i420.data[luma + chroma + k];
  }
  return nv12;
}

struct CopiedFrame {
  std::vector<Found> pads;
  unsigned long long up = 0, down = 0;  // the copies' bytes since the stream began, as it reached the sink
};

// `frames` frames of the NV12 frames `clip` (in turn) through `chain` (its sink named
// out), from appsrc in system memory or (`context` given) in
// CUDA memory of that context, shared with the chain through the
// "gst.cuda.context" context. Each frame's pads and the emulator's copy
// counts as it reached the sink, and the CUDA elements' waits in all
// (`waits`). Empty, with `error`, when it failed.
std::vector<CopiedFrame> run_nv12(const std::vector<std::vector<uint8_t>>& clip, cv::Size size, int frames,
                                  const std::string& chain,
                                  GstCudaContext* context, CopiesFn copies, std::string& error, guint64& waits) {
  std::vector<CopiedFrame> out;
  const std::string format = "format=NV12,width=" + std::to_string(size.width) + ",height=" +
                             std::to_string(size.height) + ",framerate=30/1";
  const std::string caps = context ? "video/x-raw(memory:CUDAMemory)," + format : "video/x-raw," + format;
  GError* parse_error = nullptr;
  GstElement* pipeline =
      gst_parse_launch(("appsrc name=src format=time caps=\"" + caps + "\" ! " + chain).c_str(), &parse_error);
  if (!pipeline) {
    error = parse_error ? parse_error->message : "parse failed";
    g_clear_error(&parse_error);
    return out;
  }
  if (context) {
    GstContext* shared = gst_context_new_cuda_context(context);
    gst_element_set_context(pipeline, shared);
    gst_context_unref(shared);
  }
  struct Probe {
    std::vector<CopiedFrame>* out;
    CopiesFn copies;
  } probe{&out, copies};
  GstElement* sink = gst_bin_get_by_name(GST_BIN(pipeline), "out");
  GstPad* pad = gst_element_get_static_pad(sink, "sink");
  gst_pad_add_probe(pad, GST_PAD_PROBE_TYPE_BUFFER,
                    [](GstPad*, GstPadProbeInfo* info, gpointer data) {
                      auto* p = static_cast<Probe*>(data);
                      CopiedFrame f;
                      if (p->copies) p->copies(&f.up, &f.down, nullptr, nullptr);
                      if (const VgAnalysisMeta* meta = gst_buffer_get_vg_analysis_meta(GST_PAD_PROBE_INFO_BUFFER(info)))
                        for (guint i = 0; i < vg_analysis_meta_n_detections(meta); ++i) {
                          const VgDetection* d = vg_analysis_meta_get_detection(meta, i);
                          f.pads.push_back({d->x, d->y});
                        }
                      p->out->push_back(f);
                      return GST_PAD_PROBE_OK;
                    },
                    &probe, nullptr);
  gst_object_unref(pad);
  GstElement* src = gst_bin_get_by_name(GST_BIN(pipeline), "src");
  GstBufferPool* pool = nullptr;
  GstVideoInfo info;
  gst_video_info_set_format(&info, GST_VIDEO_FORMAT_NV12, size.width, size.height);
  if (context) {
    GstCaps* pool_caps = gst_caps_from_string(caps.c_str());
    pool = gst_cuda_buffer_pool_new(context);
    GstStructure* config = gst_buffer_pool_get_config(pool);
    gst_buffer_pool_config_set_params(config, pool_caps, guint(info.size), 0, 0);
    gst_buffer_pool_config_add_option(config, GST_BUFFER_POOL_OPTION_VIDEO_META);
    gst_caps_unref(pool_caps);
    if (!gst_buffer_pool_set_config(pool, config) || !gst_buffer_pool_set_active(pool, TRUE)) error = "no CUDA buffer pool";
  }
  gst_element_set_state(pipeline, GST_STATE_PLAYING);
  for (int i = 0; i < frames && error.empty(); ++i) {
    const std::vector<uint8_t>& nv12 = clip[size_t(i) % clip.size()];
    GstBuffer* buffer = nullptr;
    if (pool) {
      // Written on the device, as cudaupload writes it: the memory's host
      // copy is then stale, and a stage that maps it for the CPU has it
      // copied down.
      if (gst_buffer_pool_acquire_buffer(pool, &buffer, nullptr) != GST_FLOW_OK) {
        error = "no buffer from the CUDA pool";
        break;
      }
      GstVideoFrame frame;
      if (!gst_video_frame_map(&frame, &info, buffer, GstMapFlags(GST_MAP_WRITE | GST_MAP_CUDA))) {
        error = "could not map a CUDA memory on the device for writing";
        gst_buffer_unref(buffer);
        break;
      }
      if (!gst_cuda_context_push(context)) error = "could not make the CUDA context current";
      const uint8_t* from = nv12.data();
      for (guint plane = 0; plane < 2 && error.empty(); ++plane) {
        CUDA_MEMCPY2D copy{};
        copy.srcMemoryType = CU_MEMORYTYPE_HOST;
        copy.srcHost = from;
        copy.srcPitch = size_t(size.width);
        copy.dstMemoryType = CU_MEMORYTYPE_DEVICE;
        copy.dstDevice = CUdeviceptr(GST_VIDEO_FRAME_PLANE_DATA(&frame, plane));
        copy.dstPitch = size_t(GST_VIDEO_FRAME_PLANE_STRIDE(&frame, plane));
        copy.WidthInBytes = size_t(size.width);
        copy.Height = size_t(plane == 0 ? size.height : size.height / 2);
        if (CuMemcpy2D(&copy) != CUDA_SUCCESS) error = "could not copy a frame into CUDA memory";
        from += copy.Height * copy.srcPitch;
      }
      if (error.empty() || error != "could not make the CUDA context current") gst_cuda_context_pop(nullptr);
      gst_video_frame_unmap(&frame);
      if (!error.empty()) {
        gst_buffer_unref(buffer);
        break;
      }
    } else {
      buffer = gst_buffer_new_memdup(nv12.data(), nv12.size());
    }
    GST_BUFFER_PTS(buffer) = gst_util_uint64_scale(GST_SECOND, guint64(i), 30);
    GST_BUFFER_DURATION(buffer) = GST_SECOND / 30;
    gst_app_src_push_buffer(GST_APP_SRC(src), buffer);
  }
  gst_app_src_end_of_stream(GST_APP_SRC(src));
  GstBus* bus = gst_element_get_bus(pipeline);
  GstMessage* m = gst_bus_timed_pop_filtered(bus, 300 * GST_SECOND, GstMessageType(GST_MESSAGE_EOS | GST_MESSAGE_ERROR));
  if (!m) {
    error = "no end of stream within 300 s";
  } else if (GST_MESSAGE_TYPE(m) == GST_MESSAGE_ERROR) {
    GError* e = nullptr;
    gst_message_parse_error(m, &e, nullptr);
    error = e ? e->message : "error";
    g_clear_error(&e);
  }
  if (m) gst_message_unref(m);
  gst_object_unref(bus);
  waits = count_in(GST_BIN(pipeline), "gpu-waits");
  gst_element_set_state(pipeline, GST_STATE_NULL);
  if (pool) {
    gst_buffer_pool_set_active(pool, FALSE);
    gst_object_unref(pool);
  }
  gst_object_unref(src);
  gst_object_unref(sink);
  gst_object_unref(pipeline);
  if (!error.empty()) out.clear();
  return out;
}

}  // namespace

TEST(GpuCopies, ACudaChainCopiesDownItsFewResultsNotTheFrameNorTheMask) {
  // Issue 4: the frame goes up once (or not at all: CUDA memory in), the
  // mask, the edges, the segments and the lines stay on the GPU, and only
  // the few bytes of the results come back. Counted by the CUDA emulator's
  // copies (a GPU's driver counts none for us); a frame in CUDA memory
  // gives the same pads as in system memory.
  if (!have_device()) GTEST_SKIP() << "no CUDA device: skipped (" << vg::cuda::device_problem() << ")";
  const CopiesFn copies = emulator_copies();
  const vg::media::SceneParams p = cross_pad_720p();
  const std::vector<uint8_t> nv12 = nv12_scene(p);
  constexpr int kFrames = 12, kWarm = 4;
  ASSERT_TRUE(gst_cuda_load_library()) << "a device answers, but libgstcuda could not load the driver";
  gst_cuda_memory_init_once();  // the CUDA allocator, for the pool
  GstCudaContext* context = gst_cuda_context_new(0);
  ASSERT_NE(context, nullptr) << "a device answers, but libgstcuda made no context on it";
  for (const char* chain : {"vglandingdetector device=cuda", "vglandingdetector device=cuda ! vgposeestimator"}) {
    std::string error;
    const std::string tail = std::string(chain) + " ! fakesink name=out sync=false";
    guint64 system_waits = 0, device_waits = 0;
    const auto system = run_nv12({nv12}, p.frame, kFrames, tail, nullptr, copies, error, system_waits);
    ASSERT_EQ(error, "") << chain << ", system memory";
    const auto device = run_nv12({nv12}, p.frame, kFrames, tail, context, copies, error, device_waits);
    ASSERT_EQ(error, "") << chain << ", CUDA memory";
    ASSERT_EQ(system.size(), size_t(kFrames)) << chain;
    ASSERT_EQ(device.size(), size_t(kFrames)) << chain;
    for (int i = 0; i < kFrames; ++i) {
      ASSERT_EQ(system[i].pads.size(), 1u) << chain << ": frame " << i << ", system memory";
      ASSERT_EQ(device[i].pads.size(), 1u) << chain << ": frame " << i << ", CUDA memory";
      EXPECT_EQ(system[i].pads[0].x, device[i].pads[0].x) << chain << ": frame " << i;
      EXPECT_EQ(system[i].pads[0].y, device[i].pads[0].y) << chain << ": frame " << i;
    }
    // From CUDA memory the binarizer does not wait for its copy of the
    // frame (the buffer's release does, after the stages that waited for
    // its work). An untracked frame waits once more, for the gray's copy
    // down for the CPU's decision; a tracked one's window of the gray lands
    // with the rings' work, so it waits no more than from system memory
    // (under the emulator, 12 tracked frames: 13 waits from either; 25
    // before the window, 37 before the binarizer stopped waiting).
    const bool tracked = std::strstr(chain, "vgposeestimator") != nullptr;
    EXPECT_LE(device_waits, system_waits + (tracked ? 0 : guint64(kFrames)) + 2)
        << chain << ": a frame in CUDA memory waited more";
    if (!copies) continue;
    const size_t luma = size_t(p.frame.area());
    for (const auto* run : {&system, &device}) {
      const bool in_cuda_memory = run == &device;
      unsigned long long most_down = 0, most_up = 0;
      for (int i = kWarm; i < kFrames; ++i) {
        most_down = std::max(most_down, (*run)[i].down - (*run)[i - 1].down);
        most_up = std::max(most_up, (*run)[i].up - (*run)[i - 1].up);
      }
      std::printf("%s, %s: at most %llu bytes copied down and %llu up a frame after frame %d (the frame: %zu); "
                  "%llu GPU waits in %d frames\n",
                  chain, in_cuda_memory ? "CUDA memory" : "system memory", most_down, most_up, kWarm, nv12.size(),
                  static_cast<unsigned long long>(in_cuda_memory ? device_waits : system_waits), kFrames);
      if (!in_cuda_memory) {
        // The frame's luma goes up once (the binarizer's upload), with a few
        // KB of plans and parameters.
        EXPECT_GE(most_up, luma) << chain << ": the frame went up";
        EXPECT_LE(most_up, luma + 16 * 1024) << chain << ": more than the frame went up";
        // Down: the results alone, no mask, no gray. Tracked, 20.8 KB (the
        // refit, the patches' segments, both tries' decisions on the GPU,
        // the detections); untracked, 195 KB:
        // the small-ring search's grids as well (the local mean's and the
        // papers' at a quarter of the frame's side, 57,600 bytes each, for
        // the CPU's choice of its spots and papers).
        EXPECT_LE(most_down, tracked ? 24u * 1024 : 256u * 1024) << chain << ": the mask or the frame came down";
      } else {
        // From CUDA memory nothing goes up but plans and parameters. The
        // stages after the binarizer read the frame on the device; what
        // reads the gray on the host (the segment stage's decision: the
        // CPU's join refines the lines on it, its match samples it; the
        // small rings' fits) gets the gray the binarizer left there, copied
        // down once for all of them: untracked, the luma and the results,
        // never the frame (before session 24 libgstcuda copied its whole
        // NV12 allocation down, 1.84 MB a frame here). Tracked, none of the
        // gray: both tries' decisions are made on the GPU behind the
        // ring's patch (cuda/cuda_decision.h), and only their answers come
        // back with the results, 20,820 bytes here, as from system memory
        // (before session 26 the window about the ring the CPU's decision
        // read, 160,676 bytes; before session 25 the luma, 921,600).
        EXPECT_LE(most_up, 16u * 1024) << chain << ": a frame in CUDA memory went up";
        EXPECT_LE(most_down, (tracked ? 24u * 1024 : luma + 256u * 1024))
            << chain << ": more than the results (tracked) or the gray and the results (untracked) came down";
      }
    }
  }
  gst_object_unref(context);
  if (!copies) GTEST_SKIP() << "the pads compared; the copies are counted under the CUDA emulator only (a GPU's driver counts none)";
}

TEST(GpuCopies, AMovingPadInCudaMemoryGivesTheSamePadsWithNoneOrAWindowOfTheGrayCopiedDown) {
  // A tracked frame in CUDA memory has none of its gray copied down when
  // its tries are decided on the GPU (a ring past 1.1 times
  // far-ring-radius predicted, cuda/cuda_decision.h: the window about the
  // refit ring only when that decision is not taken), else only a window
  // about where the tracker expects the ring (vgcudasegmentfinder); the
  // rest comes down when the refit ring's read box reaches past it. A pad
  // that grows 10% a frame (from 40 px to over 900 px across, the last
  // rings' read boxes past the window) and drifts: the same pads as from
  // system memory (the whole gray), every frame; on the frames whose ring
  // was refitted on the GPU, far less than the gray copied down.
  if (!have_device()) GTEST_SKIP() << "no CUDA device: skipped (" << vg::cuda::device_problem() << ")";
  const CopiesFn copies = emulator_copies();
  const cv::Size size(1280, 720);
  const std::vector<vg::media::SceneParams> approach = vg::media::make_approach_sequence(vg::Pattern::Triangles, 48, size);
  constexpr int kFrames = 44;
  std::vector<std::vector<uint8_t>> clip;
  for (int i = 0; i < kFrames; ++i) clip.push_back(nv12_scene(approach[size_t(i)]));
  ASSERT_TRUE(gst_cuda_load_library()) << "a device answers, but libgstcuda could not load the driver";
  gst_cuda_memory_init_once();
  GstCudaContext* context = gst_cuda_context_new(0);
  ASSERT_NE(context, nullptr) << "a device answers, but libgstcuda made no context on it";
  const std::string chain = "vglandingdetector device=cuda ! vgposeestimator ! fakesink name=out sync=false";
  std::string error;
  guint64 system_waits = 0, device_waits = 0;
  const auto system = run_nv12(clip, size, kFrames, chain, nullptr, copies, error, system_waits);
  ASSERT_EQ(error, "") << "system memory";
  const auto device = run_nv12(clip, size, kFrames, chain, context, copies, error, device_waits);
  ASSERT_EQ(error, "") << "CUDA memory";
  gst_object_unref(context);
  ASSERT_EQ(system.size(), size_t(kFrames));
  ASSERT_EQ(device.size(), size_t(kFrames));
  int found = 0;
  for (int i = 0; i < kFrames; ++i) {
    ASSERT_EQ(system[i].pads.size(), device[i].pads.size()) << "frame " << i;
    for (size_t k = 0; k < system[i].pads.size(); ++k) {
      EXPECT_EQ(system[i].pads[k].x, device[i].pads[k].x) << "frame " << i;
      EXPECT_EQ(system[i].pads[k].y, device[i].pads[k].y) << "frame " << i;
    }
    found += system[i].pads.empty() ? 0 : 1;
  }
  EXPECT_GE(found, kFrames - 2) << "the approach's pad is found on (nearly) every frame";
  std::printf("moving pad: %d of %d frames with a pad; GPU waits: %llu from system memory, %llu from CUDA memory\n",
              found, kFrames, static_cast<unsigned long long>(system_waits),
              static_cast<unsigned long long>(device_waits));
  if (!copies)
    GTEST_SKIP() << "the pads compared; the copies are counted under the CUDA emulator only (a GPU's driver counts none)";
  // The frames whose ring was refitted on the GPU copy down a few KB from
  // system memory (the refit, the segments, the decisions, the detections:
  // 20.8 KB); the
  // rest (the first, and those whose refit failed: their rings searched on
  // the CPU, vgcudaellipsefinder) more, and from CUDA memory the whole gray.
  int refitted = 0, others = 0, no_gray = 0;
  unsigned long long window_bytes = 0, most = 0;
  for (int i = 1; i < kFrames; ++i) {
    const unsigned long long from_system = system[i].down - system[i - 1].down;
    const unsigned long long from_device = device[i].down - device[i - 1].down;
    if (from_system > 32 * 1024) {
      ++others;
      continue;
    }
    ++refitted;
    window_bytes += from_device - from_system;
    // Decided on the GPU: the results and the decisions' answers alone, as
    // from system memory.
    no_gray += from_device <= from_system + 1024;
    // Up to a pad 280 px across the window is well inside the frame.
    if (approach[size_t(i)].diameter_px <= 280.f) most = std::max(most, from_device);
  }
  std::printf("moving pad, CUDA memory: %d frames refitted on the GPU, %d of them with nothing of the gray copied "
              "down; %.0f bytes more than from system memory on average (at most %llu a frame with the results "
              "while the pad is under 280 px across; the gray: %d); %d other frames\n",
              refitted, no_gray, refitted ? double(window_bytes) / refitted : 0.0, most, size.area(), others);
  EXPECT_GE(refitted, 15);
  // Under the emulator 24 of 32 (the rest: rings too small, a failed
  // refit, and the last frames' pad past the frame).
  EXPECT_GE(no_gray, 20) << "the tracked decision on the GPU was not taken";
  EXPECT_LE(most, size_t(size.area()) / 2) << "a refitted frame had more than a window of its gray copied down";
  // Each other frame waits once more for its whole gray, and so does each
  // frame whose ring's read box reached past the window (the last frames,
  // the pad over 900 px across: a few; under the emulator 113 waits against
  // 86 and 24 other frames).
  EXPECT_LE(device_waits, system_waits + guint64(others) + 8)
      << "a refitted frame in CUDA memory waits as from system memory";
}
