// The segment stage's fallback decision handed on (plugins/elements/vgdecision.h):
// vglinejoiner and vgpatternmatcher take vgsegmentfinder's join and
// detections when their settings are the decision's, and the analysis that
// comes out is the one they would have made themselves, entry for entry.
#include "element_test.h"
#include "scene/scene.h"

#include <opencv2/imgproc.hpp>

#include <cstring>

using namespace vgtest;

namespace {

// Rendered frames: pads the rings find (the decision stands), a ring that
// holds no pad on a textured ground (no match, no frame search: it stands
// too), a pad too close for its ring beside an empty ring (no match, and
// the frame search adds segments: it does not stand) and an empty frame.
std::vector<cv::Mat> frames() {
  std::vector<cv::Mat> out;
  auto add = [&](vg::media::SceneParams p) {
    const cv::Mat image = vg::media::render_scene(p).image;
    cv::Mat gray = image;
    if (image.channels() == 3) cv::cvtColor(image, gray, cv::COLOR_BGR2GRAY);
    out.push_back(gray);
  };
  vg::media::SceneParams p;
  p.pattern = vg::Pattern::Cross;
  p.diameter_px = 160.f;
  p.rotation_deg = 20.f;
  p.noise_sigma = 3.f;
  add(p);
  p.pattern = vg::Pattern::Triangles;
  p.rotation_deg = 110.f;
  p.tilt_deg = 30.f;
  p.center = {280.f, 260.f};
  add(p);
  p.diameter_px = 50.f;  // a far ring: its figure compared with the drawing
  p.tilt_deg = 0.f;
  p.seed = 3;
  add(p);
  p = {};
  p.pattern = std::nullopt;
  p.distractors = 6;
  p.seed = 5;
  add(p);
  p = {};
  p.pattern = vg::Pattern::Cross;
  p.diameter_px = 1.5f * 480.f;  // the frame search finds it
  p.center = {330.f, 250.f};
  add(p);
  // ...beside an empty ring printed on its paper: a ring that matches
  // nothing, so a decision made and then searched past.
  cv::circle(out.back(), {560, 75}, 30, cv::Scalar(0), 8);
  out.push_back(cv::Mat(480, 640, CV_8UC1, cv::Scalar(255)));
  return out;
}

struct Outcome {
  guint ellipses = 0;
  bool join_taken = false, match_taken = false;  // this frame's
  std::vector<VgLine> lines;
  std::vector<VgIntersection> intersections;
  std::vector<VgDetection> detections;
  guint segments = 0;
};

Outcome outcome_of(GstBuffer* out) {
  Outcome o;
  const VgAnalysisMeta* meta = out ? gst_buffer_get_vg_analysis_meta(out) : nullptr;
  if (!meta) return o;
  o.segments = vg_analysis_meta_n_segments(meta);
  o.ellipses = vg_analysis_meta_n_ellipses(meta);
  for (guint i = 0; i < vg_analysis_meta_n_lines(meta); ++i) o.lines.push_back(*vg_analysis_meta_get_line(meta, i));
  for (guint i = 0; i < vg_analysis_meta_n_intersections(meta); ++i)
    o.intersections.push_back(*vg_analysis_meta_get_intersection(meta, i));
  for (guint i = 0; i < vg_analysis_meta_n_detections(meta); ++i)
    o.detections.push_back(*vg_analysis_meta_get_detection(meta, i));
  return o;
}

// Entry for entry, ids and coordinates to the bit.
void expect_same(const Outcome& a, const Outcome& b, const std::string& what) {
  EXPECT_EQ(a.segments, b.segments) << what;
  ASSERT_EQ(a.lines.size(), b.lines.size()) << what;
  for (size_t i = 0; i < a.lines.size(); ++i)
    EXPECT_EQ(std::memcmp(&a.lines[i], &b.lines[i], sizeof(VgLine)), 0) << what << ": line " << i;
  ASSERT_EQ(a.intersections.size(), b.intersections.size()) << what;
  for (size_t i = 0; i < a.intersections.size(); ++i)
    EXPECT_EQ(std::memcmp(&a.intersections[i], &b.intersections[i], sizeof(VgIntersection)), 0)
        << what << ": intersection " << i;
  ASSERT_EQ(a.detections.size(), b.detections.size()) << what;
  for (size_t i = 0; i < a.detections.size(); ++i)
    EXPECT_EQ(std::memcmp(&a.detections[i], &b.detections[i], sizeof(VgDetection)), 0) << what << ": detection " << i;
}

// frames-taken of the element named `name`, or of the first made by
// `name` (a factory) inside a bin.
guint64 taken(GstHarness* h, const char* name) {
  GstElement* e = gst_bin_get_by_name(GST_BIN(h->element), name);
  if (!e) {
    GstIterator* it = gst_bin_iterate_recurse(GST_BIN(h->element));
    GValue v = G_VALUE_INIT;
    while (!e && gst_iterator_next(it, &v) == GST_ITERATOR_OK) {
      GstElement* child = GST_ELEMENT(g_value_get_object(&v));
      GstElementFactory* f = gst_element_get_factory(child);
      if (f && !std::strcmp(GST_OBJECT_NAME(f), name)) e = GST_ELEMENT(gst_object_ref(child));
      g_value_reset(&v);
    }
    g_value_unset(&v);
    gst_iterator_free(it);
  }
  guint64 n = G_MAXUINT64;
  if (e) {
    g_object_get(e, "frames-taken", &n, nullptr);
    gst_object_unref(e);
  }
  return n;
}

struct ChainRun {
  std::vector<Outcome> outcomes;
  guint64 joins_taken = 0, matches_taken = 0;
};

// Every frame through `chain` (its joiner named j or the first vglinejoiner,
// its matcher m or the first vgpatternmatcher), I420, 30 frames a second.
ChainRun run_chain(const std::string& chain, const std::vector<cv::Mat>& gray, const char* joiner = "j",
                   const char* matcher = "m") {
  ChainRun r;
  auto h = harness(chain.c_str());
  gst_harness_set_src_caps_str(h.get(), caps_for(GST_VIDEO_FORMAT_I420, gray[0].cols, gray[0].rows).c_str());
  for (size_t i = 0; i < gray.size(); ++i) {
    EXPECT_EQ(gst_harness_push(h.get(), make_buffer(gray[i], GST_VIDEO_FORMAT_I420, GstClockTime(i) * GST_SECOND / 30)),
              GST_FLOW_OK)
        << first_error(bus_of(h.get()));
    BufferPtr out(gst_harness_pull(h.get()));
    r.outcomes.push_back(outcome_of(out.get()));
    const guint64 joins = taken(h.get(), joiner), matches = taken(h.get(), matcher);
    r.outcomes.back().join_taken = joins > r.joins_taken;
    r.outcomes.back().match_taken = matches > r.matches_taken;
    r.joins_taken = joins;
    r.matches_taken = matches;
  }
  return r;
}

// Which frames' join (or detections) were taken: a 0/1 string.
std::string taken_frames(const ChainRun& r, bool join) {
  std::string out;
  for (const Outcome& o : r.outcomes) out += (join ? o.join_taken : o.match_taken) ? '1' : '0';
  return out;
}

std::string chain(const char* segments, const char* joiner = "", const char* matcher = "") {
  return std::string("vgbinarize ! vgellipsefinder ! vgsegmentfinder ") + segments + " ! vglinejoiner name=j " +
         joiner + " ! vgpatternmatcher name=m " + matcher;
}

}  // namespace

TEST(SharedDecision, TheJoinerAndMatcherTakeItAndTheAnalysisIsTheirOwn) {
  const std::vector<cv::Mat> f = frames();
  const ChainRun shared = run_chain(chain(""), f);
  const ChainRun apart = run_chain(chain("share-decision=false"), f);
  ASSERT_EQ(shared.outcomes.size(), f.size());
  for (size_t i = 0; i < f.size(); ++i) expect_same(shared.outcomes[i], apart.outcomes[i], "frame " + std::to_string(i));
  // The first three frames' pads are found, the close one's by the frame search.
  for (size_t i : {0, 1, 2, 4}) EXPECT_EQ(shared.outcomes[i].detections.size(), 1u) << "frame " << i;
  EXPECT_TRUE(shared.outcomes[3].detections.empty());
  // Rings on every frame but the empty one: a decision was made on each.
  for (size_t i : {0, 1, 2, 3, 4}) EXPECT_GT(shared.outcomes[i].ellipses, 0u) << "frame " << i;
  // Taken on the frames whose rings were decided on and not searched past:
  // the three pads' and the empty ring's, not the close pad's (its rings
  // matched nothing, and the frame search added segments) nor the empty
  // frame's (no ring, no decision).
  EXPECT_EQ(taken_frames(shared, true), "111100");
  EXPECT_EQ(taken_frames(shared, false), "111100");
  EXPECT_EQ(apart.joins_taken, 0u);
  EXPECT_EQ(apart.matches_taken, 0u);
}

TEST(SharedDecision, OtherSettingsAreNotTakenAndGiveTheirOwnAnswer) {
  const std::vector<cv::Mat> f = frames();
  // A matcher of its own settings: the join is taken, the detections are its own.
  const ChainRun matcher = run_chain(chain("", "", "min-score=0.95"), f);
  const ChainRun matcher_apart = run_chain(chain("share-decision=false", "", "min-score=0.95"), f);
  EXPECT_EQ(taken_frames(matcher, true), "111100");
  EXPECT_EQ(matcher.matches_taken, 0u);
  for (size_t i = 0; i < f.size(); ++i)
    expect_same(matcher.outcomes[i], matcher_apart.outcomes[i], "min-score, frame " + std::to_string(i));
  // A joiner of its own: its lines differ, and so the detections are the
  // matcher's own, but where there are no lines to differ (a ring without
  // a pad may have none).
  const ChainRun joiner = run_chain(chain("", "refine=false"), f);
  const ChainRun joiner_apart = run_chain(chain("share-decision=false", "refine=false"), f);
  EXPECT_EQ(joiner.joins_taken, 0u);
  std::string no_lines;
  for (size_t i = 0; i < f.size(); ++i) no_lines += i < 4 && joiner.outcomes[i].lines.empty() ? '1' : '0';
  EXPECT_EQ(no_lines.substr(0, 3), "000") << "the pads' lines";
  EXPECT_EQ(taken_frames(joiner, false), no_lines);
  for (size_t i = 0; i < f.size(); ++i)
    expect_same(joiner.outcomes[i], joiner_apart.outcomes[i], "refine=false, frame " + std::to_string(i));
}

TEST(SharedDecision, AColourConversionBetweenDropsItAQueueKeepsIt) {
  // The decision was made on the frame's pixels as the segment stage saw
  // them: a conversion (the joiner then reads other grey levels) drops it.
  const std::vector<cv::Mat> f = frames();
  const ChainRun converted = run_chain(
      "vgbinarize ! vgellipsefinder ! vgsegmentfinder ! videoconvert ! video/x-raw,format=BGRx ! "
      "vglinejoiner name=j ! vgpatternmatcher name=m",
      f);
  EXPECT_EQ(converted.joins_taken, 0u);
  EXPECT_EQ(converted.matches_taken, 0u);
  // vgoverlay draws on the frame: the joiner would read other pixels.
  const ChainRun drawn = run_chain(
      "vgbinarize ! vgellipsefinder ! vgsegmentfinder ! vgoverlay ! vglinejoiner name=j ! vgpatternmatcher name=m", f);
  EXPECT_EQ(drawn.joins_taken, 0u);
  EXPECT_EQ(drawn.matches_taken, 0u);
  const ChainRun queued = run_chain(chain("! queue"), f);
  EXPECT_EQ(taken_frames(queued, true), "111100");
  EXPECT_EQ(taken_frames(queued, false), "111100");
}

TEST(SharedDecision, ATrackedApproachTakesItAndFindsWhatItFindsWithout) {
  // vglandingdetector ! vgposeestimator: the tracker's predicted ring makes
  // the segment stage try the ink outlines' sides alone first; that try's
  // decision is taken too.
  std::vector<cv::Mat> f;
  for (int i = 0; i < 24; ++i) {
    vg::media::SceneParams p;
    p.pattern = vg::Pattern::Triangles;
    p.diameter_px = 120.f;
    p.center = {220.f + 6.f * float(i), 250.f - 2.f * float(i)};
    p.rotation_deg = 15.f + float(i);
    p.noise_sigma = 3.f;
    p.frame_index = uint32_t(i);
    cv::Mat gray;
    cv::cvtColor(vg::media::render_scene(p).image, gray, cv::COLOR_BGR2GRAY);
    f.push_back(gray);
  }
  const ChainRun shared = run_chain("vglandingdetector ! vgposeestimator", f, "vglinejoiner", "vgpatternmatcher");
  const ChainRun apart =
      run_chain("vglandingdetector share-decision=false ! vgposeestimator", f, "vglinejoiner", "vgpatternmatcher");
  for (size_t i = 0; i < f.size(); ++i) {
    expect_same(shared.outcomes[i], apart.outcomes[i], "frame " + std::to_string(i));
    EXPECT_EQ(shared.outcomes[i].detections.size(), 1u) << "frame " << i;
  }
  EXPECT_EQ(taken_frames(shared, true), std::string(f.size(), '1'));
  EXPECT_EQ(taken_frames(shared, false), std::string(f.size(), '1'));
  EXPECT_EQ(apart.joins_taken + apart.matches_taken, 0u);
}
