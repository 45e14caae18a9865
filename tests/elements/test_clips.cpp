// The bundled demo clips (media/clips/), decoded from H.264 as a user's
// pipeline would, through vglandingdetector: the pad found in nearly every
// frame at its true place, and nothing found that is not the pad.
#include <gst/app/gstappsink.h>
#include <gst/gst.h>
#include <gtest/gtest.h>
#include <vguide/vgmeta.h>

#include <cmath>
#include <fstream>
#include <regex>
#include <string>
#include <vector>

namespace {

struct Truth {
  std::string pattern;  // empty: no pad in the frame
  double x = 0, y = 0, radius = 0;
};

std::vector<Truth> read_truth(const std::string& path) {
  std::vector<Truth> out;
  std::ifstream in(path);
  std::string line;
  auto number = [](const std::string& l, const char* key) {
    std::smatch m;
    const std::regex re(std::string("\"") + key + "\":(-?[0-9.]+)");
    return std::regex_search(l, m, re) ? std::stod(m[1]) : NAN;
  };
  while (std::getline(in, line)) {
    Truth t;
    std::smatch m;
    if (std::regex_search(line, m, std::regex("\"pattern\":\"([a-z]+)\""))) t.pattern = m[1];
    t.x = number(line, "x");
    t.y = number(line, "y");
    t.radius = number(line, "radius_px");
    out.push_back(t);
  }
  return out;
}

struct ClipScore {
  int frames = 0, with_pad = 0, found = 0, false_detections = 0;
};

ClipScore run_clip(const std::string& clip, const std::vector<Truth>& truth) {
  const std::string description = "filesrc location=" + clip +
                                  " ! qtdemux ! h264parse ! avdec_h264 ! videoconvert ! vglandingdetector"
                                  " ! appsink name=out sync=false";
  GError* error = nullptr;
  GstElement* pipeline = gst_parse_launch(description.c_str(), &error);
  EXPECT_EQ(error, nullptr) << (error ? error->message : "");
  ClipScore score;
  if (!pipeline) return score;
  GstElement* sink = gst_bin_get_by_name(GST_BIN(pipeline), "out");
  EXPECT_NE(gst_element_set_state(pipeline, GST_STATE_PLAYING), GST_STATE_CHANGE_FAILURE);
  while (GstSample* sample = gst_app_sink_pull_sample(GST_APP_SINK(sink))) {
    const VgAnalysisMeta* meta = gst_buffer_get_vg_analysis_meta(gst_sample_get_buffer(sample));
    guint n = 0;
    const VgDetection* d = meta ? vg_analysis_meta_get_detections(meta, &n) : nullptr;
    const Truth t = size_t(score.frames) < truth.size() ? truth[size_t(score.frames)] : Truth{};
    bool hit = false;
    for (guint i = 0; i < n; ++i) {
      const bool right = !t.pattern.empty() && !hit && t.pattern == vg_pattern_to_string(d[i].pattern) &&
                         std::hypot(d[i].x - t.x, d[i].y - t.y) <= std::max(2.0, 0.25 * t.radius);
      hit = hit || right;
      score.false_detections += !right;
    }
    score.with_pad += !t.pattern.empty();
    score.found += hit;
    ++score.frames;
    gst_sample_unref(sample);
  }
  gst_element_set_state(pipeline, GST_STATE_NULL);
  gst_object_unref(sink);
  gst_object_unref(pipeline);
  return score;
}

class BundledClip : public ::testing::TestWithParam<const char*> {};

TEST_P(BundledClip, FindsThePadInNearlyEveryFrameAndNothingElse) {
  gst_init(nullptr, nullptr);
  const std::string base = std::string(VGUIDE_SOURCE_ROOT) + "/media/clips/landing-" + GetParam();
  const std::vector<Truth> truth = read_truth(base + ".truth.jsonl");
  ASSERT_EQ(truth.size(), 150u);
  const ClipScore s = run_clip(base + ".mp4", truth);
  EXPECT_EQ(s.frames, 150);
  // Measured 146/150 (triangles) and 150/150 (cross): the misses are frames
  // of motion blur and the pad growing past the frame.
  EXPECT_GE(s.found, int(0.95 * s.with_pad)) << s.found << "/" << s.with_pad;
  EXPECT_EQ(s.false_detections, 0);
}

INSTANTIATE_TEST_SUITE_P(Clips, BundledClip, ::testing::Values("triangles", "cross"));

}  // namespace
