// Each landing stage under GstHarness: pixels pass unchanged, the analysis
// grows, a missing upstream stage is named, caps and sizes are checked.
#include "element_test.h"
#include "scene/scene.h"

#include "vision/binarize.h"
#include "vision/landing_detector.h"
#include "vision/ellipse_finder.h"
#include "vision/line_joiner.h"
#include "vision/pattern_matcher.h"
#include "vision/segment_finder.h"

#include <opencv2/imgproc.hpp>

#include <cmath>

using namespace vgtest;

namespace {

const char* const kChain =
    "vgbinarize ! vgellipsefinder ! vgsegmentfinder ! vglinejoiner ! vgpatternmatcher";

// Pushes one frame through the harness and returns what came out (or null).
BufferPtr run_one(GstHarness* h, const cv::Mat& gray, GstVideoFormat format,
                  GstFlowReturn* ret = nullptr) {
  gst_harness_set_src_caps_str(h, caps_for(format, gray.cols, gray.rows).c_str());
  const GstFlowReturn r = gst_harness_push(h, make_buffer(gray, format));
  if (ret) *ret = r;
  if (r != GST_FLOW_OK) return nullptr;
  return BufferPtr(gst_harness_pull(h));
}

const VgAnalysisMeta* meta_of(const BufferPtr& b) {
  return b ? gst_buffer_get_vg_analysis_meta(b.get()) : nullptr;
}

}  // namespace

TEST(Binarize, PassesThePixelsUnchangedAndAddsTheMask) {
  auto h = harness("vgbinarize");
  const cv::Mat gray = default_scene(vg::Pattern::Cross);
  GstVideoInfo info;
  gst_video_info_set_format(&info, GST_VIDEO_FORMAT_RGBx, 320, 240);
  BufferPtr in(make_buffer(gray, GST_VIDEO_FORMAT_RGBx));
  const std::vector<guint8> before = pixels(in.get(), info);

  gst_harness_set_src_caps_str(h.get(), caps_for(GST_VIDEO_FORMAT_RGBx, 320, 240).c_str());
  ASSERT_EQ(gst_harness_push(h.get(), gst_buffer_ref(in.get())), GST_FLOW_OK);
  BufferPtr out(gst_harness_pull(h.get()));
  EXPECT_EQ(pixels(out.get(), info), before);

  const VgAnalysisMeta* meta = gst_buffer_get_vg_analysis_meta(out.get());
  ASSERT_NE(meta, nullptr);
  EXPECT_TRUE(vg_analysis_meta_has_stage(meta, VG_STAGE_BINARIZE));
  GstBuffer* mask = nullptr;
  gint w = 0, hgt = 0, stride = 0;
  ASSERT_TRUE(vg_analysis_meta_get_mask(meta, &mask, &w, &hgt, &stride, nullptr, nullptr));
  EXPECT_EQ(w, 320);
  EXPECT_EQ(hgt, 240);
  GstMapInfo map;
  ASSERT_TRUE(gst_buffer_map(mask, &map, GST_MAP_READ));
  // The ring's ink (radius 0.46 D = 77 px right of the centre) and the white field.
  EXPECT_EQ(map.data[120 * stride + 160 + 77], 255);
  EXPECT_EQ(map.data[5 * stride + 5], 0);
  gst_buffer_unmap(mask, &map);
}

TEST(Binarize, TakesTheLumaPlaneOfI420AndNV12AsGray) {
  const cv::Mat gray = default_scene(vg::Pattern::Triangles);
  std::vector<std::vector<guint8>> masks;
  for (GstVideoFormat f : {GST_VIDEO_FORMAT_GRAY8, GST_VIDEO_FORMAT_I420, GST_VIDEO_FORMAT_NV12}) {
    auto h = harness("vgbinarize");
    BufferPtr out = run_one(h.get(), gray, f);
    ASSERT_NE(meta_of(out), nullptr);
    GstBuffer* mask = nullptr;
    ASSERT_TRUE(vg_analysis_meta_get_mask(meta_of(out), &mask, nullptr, nullptr, nullptr,
                                          nullptr, nullptr));
    GstMapInfo map;
    gst_buffer_map(mask, &map, GST_MAP_READ);
    masks.emplace_back(map.data, map.data + map.size);
    gst_buffer_unmap(mask, &map);
  }
  EXPECT_EQ(masks[1], masks[0]);
  EXPECT_EQ(masks[2], masks[0]);
}

TEST(EllipseFinder, FindsTheRingInTheMask) {
  auto h = harness("vgbinarize ! vgellipsefinder");
  BufferPtr out = run_one(h.get(), default_scene(vg::Pattern::Cross), GST_VIDEO_FORMAT_GRAY8);
  const VgAnalysisMeta* meta = meta_of(out);
  ASSERT_NE(meta, nullptr);
  ASSERT_GE(vg_analysis_meta_n_ellipses(meta), 1u);
  const VgEllipse* e = vg_analysis_meta_get_ellipse(meta, 0);
  EXPECT_NEAR(e->cx, 160, 1.0);
  EXPECT_NEAR(e->cy, 120, 1.0);
  EXPECT_NEAR(0.25 * (e->width + e->height), 200 / 1.2 / 2, 2.0);
  EXPECT_EQ(e->parent, VG_ID_NONE);
}

TEST(EllipseFinder, WithoutBinarizeUpstreamSaysToAddIt) {
  auto h = harness("vgellipsefinder");
  GstFlowReturn ret;
  run_one(h.get(), default_scene(vg::Pattern::Cross), GST_VIDEO_FORMAT_GRAY8, &ret);
  EXPECT_EQ(ret, GST_FLOW_ERROR);
  EXPECT_NE(first_error(bus_of(h.get())).find("add vgbinarize upstream"), std::string::npos);
}

TEST(SegmentFinder, WithoutEllipseFinderUpstreamSaysToAddIt) {
  auto h = harness("vgbinarize ! vgsegmentfinder");
  GstFlowReturn ret;
  run_one(h.get(), default_scene(vg::Pattern::Cross), GST_VIDEO_FORMAT_GRAY8, &ret);
  EXPECT_EQ(ret, GST_FLOW_ERROR);
  EXPECT_NE(first_error(bus_of(h.get())).find("add vgellipsefinder upstream"), std::string::npos);
}

TEST(SegmentFinder, WithFrameScopeNeedsNoRingAndTagsSegmentsWithTheFrame) {
  auto h = harness("vgsegmentfinder scope=frame");
  BufferPtr out = run_one(h.get(), default_scene(vg::Pattern::Cross), GST_VIDEO_FORMAT_GRAY8);
  const VgAnalysisMeta* meta = meta_of(out);
  ASSERT_NE(meta, nullptr);
  ASSERT_GT(vg_analysis_meta_n_segments(meta), 0u);
  for (guint i = 0; i < vg_analysis_meta_n_segments(meta); ++i)
    EXPECT_EQ(vg_analysis_meta_get_segment(meta, i)->parent, VG_ID_NONE);
}

TEST(SegmentFinder, SearchesTheFrameOnlyWhenTheMaskHasARegionAsLargeAsACloseFigure) {
  // No ring, a plus sign a third of the frame's height: the frame fallback
  // finds its sides when told to search always (frame-min-extent=0), and is
  // not run by default (the largest ink region is under half the height).
  cv::Mat frame(240, 320, CV_8UC1, cv::Scalar(235));
  cv::rectangle(frame, cv::Rect(120, 113, 80, 14), cv::Scalar(20), cv::FILLED);
  cv::rectangle(frame, cv::Rect(153, 80, 14, 80), cv::Scalar(20), cv::FILLED);
  auto segments_with = [&](const char* line) {
    auto h = harness(line);
    BufferPtr out = run_one(h.get(), frame, GST_VIDEO_FORMAT_GRAY8);
    EXPECT_NE(meta_of(out), nullptr);
    return meta_of(out) ? vg_analysis_meta_n_segments(meta_of(out)) : 0u;
  };
  EXPECT_GT(segments_with("vgbinarize ! vgellipsefinder ! vgsegmentfinder frame-min-extent=0"), 0u);
  EXPECT_EQ(segments_with("vgbinarize ! vgellipsefinder ! vgsegmentfinder"), 0u);
  // A plus sign across the frame is searched by default.
  cv::rectangle(frame, cv::Rect(20, 100, 280, 30), cv::Scalar(20), cv::FILLED);
  EXPECT_GT(segments_with("vgbinarize ! vgellipsefinder ! vgsegmentfinder"), 0u);
}

TEST(SegmentFinder, SegmentsKnowTheRingTheyWereFoundIn) {
  auto h = harness("vgbinarize ! vgellipsefinder ! vgsegmentfinder scope=ellipses");
  BufferPtr out = run_one(h.get(), default_scene(vg::Pattern::Cross), GST_VIDEO_FORMAT_GRAY8);
  const VgAnalysisMeta* meta = meta_of(out);
  ASSERT_NE(meta, nullptr);
  ASSERT_GT(vg_analysis_meta_n_segments(meta), 0u);
  for (guint i = 0; i < vg_analysis_meta_n_segments(meta); ++i)
    EXPECT_NE(vg_analysis_meta_find_ellipse(meta, vg_analysis_meta_get_segment(meta, i)->parent),
              nullptr);
}

int g_roi_warnings = 0;
void count_roi_warning(const gchar*, GLogLevelFlags, const gchar* message, gpointer) {
  if (strstr(message, "invalid roi") && strstr(message, "is not a point")) ++g_roi_warnings;
}

TEST(SegmentFinder, RoiKeepsTheSearchInsideAndAMalformedOneIsRejected) {
  // A region over the frame's left 45%: the frame search finds the left arm
  // of the cross's horizontal bar, and nothing right of the region.
  auto h = harness("vgsegmentfinder scope=frame roi=\"0,0 0.45,0 0.45,1 0,1\"");
  BufferPtr out = run_one(h.get(), default_scene(vg::Pattern::Cross), GST_VIDEO_FORMAT_GRAY8);
  const VgAnalysisMeta* meta = meta_of(out);
  ASSERT_NE(meta, nullptr);
  ASSERT_GT(vg_analysis_meta_n_segments(meta), 0u) << "the bar's left arm is inside";
  for (guint i = 0; i < vg_analysis_meta_n_segments(meta); ++i) {
    const auto* s = vg_analysis_meta_get_segment(meta, i);
    EXPECT_LT(std::max(s->x0, s->x1), 0.45 * 320 + 4) << "segment " << i;
  }
  GstElement* el = gst_element_factory_make("vgsegmentfinder", nullptr);
  g_object_set(el, "roi", "0.1,1 0.45,0.6 0.55,0.6 0.9,1", nullptr);
  const guint handler = g_log_set_handler(nullptr, G_LOG_LEVEL_WARNING, count_roi_warning, nullptr);
  g_roi_warnings = 0;
  g_object_set(el, "roi", "0.1,1 0.5", nullptr);
  g_log_remove_handler(nullptr, handler);
  EXPECT_EQ(g_roi_warnings, 1);
  gchar* roi = nullptr;
  g_object_get(el, "roi", &roi, nullptr);
  EXPECT_STREQ(roi, "0.1,1 0.45,0.6 0.55,0.6 0.9,1");
  g_free(roi);
  gst_object_unref(el);
}

TEST(LineJoiner, WithoutSegmentFinderUpstreamSaysToAddIt) {
  auto h = harness("vgbinarize ! vglinejoiner");
  GstFlowReturn ret;
  run_one(h.get(), default_scene(vg::Pattern::Cross), GST_VIDEO_FORMAT_GRAY8, &ret);
  EXPECT_EQ(ret, GST_FLOW_ERROR);
  EXPECT_NE(first_error(bus_of(h.get())).find("add vgsegmentfinder upstream"), std::string::npos);
}

TEST(PatternMatcher, WithoutLineJoinerUpstreamSaysToAddIt) {
  auto h = harness("vgbinarize ! vgpatternmatcher");
  GstFlowReturn ret;
  run_one(h.get(), default_scene(vg::Pattern::Cross), GST_VIDEO_FORMAT_GRAY8, &ret);
  EXPECT_EQ(ret, GST_FLOW_ERROR);
  EXPECT_NE(first_error(bus_of(h.get())).find("add vglinejoiner upstream"), std::string::npos);
}

TEST(Chain, FindsTheCrossWithEveryEntryLinkedToItsParent) {
  auto h = harness(kChain);
  BufferPtr out = run_one(h.get(), default_scene(vg::Pattern::Cross), GST_VIDEO_FORMAT_GRAY8);
  const VgAnalysisMeta* meta = meta_of(out);
  ASSERT_NE(meta, nullptr);
  for (VgStage s : {VG_STAGE_BINARIZE, VG_STAGE_ELLIPSES, VG_STAGE_SEGMENTS, VG_STAGE_LINES,
                    VG_STAGE_PATTERNS})
    EXPECT_TRUE(vg_analysis_meta_has_stage(meta, s));

  guint n = 0;
  const VgDetection* d = vg_analysis_meta_get_detections(meta, &n);
  ASSERT_EQ(n, 1u);
  EXPECT_EQ(d->pattern, VG_PATTERN_CROSS);
  EXPECT_NEAR(d->x, 160, 1.0);
  EXPECT_NEAR(d->y, 120, 1.0);
  EXPECT_FALSE(d->has_heading);
  EXPECT_TRUE(d->has_radius);
  EXPECT_NE(vg_analysis_meta_find_ellipse(meta, d->parent), nullptr);

  ASSERT_GT(vg_analysis_meta_n_intersections(meta), 0u);
  for (guint i = 0; i < vg_analysis_meta_n_intersections(meta); ++i) {
    const VgIntersection* x = vg_analysis_meta_get_intersection(meta, i);
    EXPECT_NE(vg_analysis_meta_find_line(meta, x->parent), nullptr);
    EXPECT_NE(vg_analysis_meta_find_line(meta, x->line_b), nullptr);
  }
  // Ids are unique across all kinds of entry.
  std::vector<gint> ids;
  for (guint i = 0; i < vg_analysis_meta_n_ellipses(meta); ++i)
    ids.push_back(vg_analysis_meta_get_ellipse(meta, i)->id);
  for (guint i = 0; i < vg_analysis_meta_n_segments(meta); ++i)
    ids.push_back(vg_analysis_meta_get_segment(meta, i)->id);
  for (guint i = 0; i < vg_analysis_meta_n_lines(meta); ++i)
    ids.push_back(vg_analysis_meta_get_line(meta, i)->id);
  for (guint i = 0; i < vg_analysis_meta_n_intersections(meta); ++i)
    ids.push_back(vg_analysis_meta_get_intersection(meta, i)->id);
  ids.push_back(d->id);
  std::sort(ids.begin(), ids.end());
  EXPECT_EQ(std::adjacent_find(ids.begin(), ids.end()), ids.end());

  // The same detection as a region of interest for generic tools.
  auto* roi = reinterpret_cast<GstVideoRegionOfInterestMeta*>(
      gst_buffer_get_meta(out.get(), GST_VIDEO_REGION_OF_INTEREST_META_API_TYPE));
  ASSERT_NE(roi, nullptr);
  EXPECT_STREQ(g_quark_to_string(roi->roi_type), "cross");
  EXPECT_EQ(roi->id, d->id);
  GstStructure* params = gst_video_region_of_interest_meta_get_param(roi, "vguide-detection");
  ASSERT_NE(params, nullptr);
  double score = -1;
  EXPECT_TRUE(gst_structure_get_double(params, "score", &score));
  EXPECT_FLOAT_EQ(float(score), d->score);
  EXPECT_FALSE(gst_structure_has_field(params, "heading_deg"));
}

TEST(Chain, FindsTheTrianglesHeadingUp) {
  auto h = harness(kChain);
  BufferPtr out = run_one(h.get(), default_scene(vg::Pattern::Triangles), GST_VIDEO_FORMAT_GRAY8);
  guint n = 0;
  const VgDetection* d = vg_analysis_meta_get_detections(meta_of(out), &n);
  ASSERT_EQ(n, 1u);
  EXPECT_EQ(d->pattern, VG_PATTERN_TRIANGLES);
  ASSERT_TRUE(d->has_heading);
  EXPECT_LT(std::min(d->heading_deg, 360.f - d->heading_deg), 3.f);
  auto* roi = reinterpret_cast<GstVideoRegionOfInterestMeta*>(
      gst_buffer_get_meta(out.get(), GST_VIDEO_REGION_OF_INTEREST_META_API_TYPE));
  ASSERT_NE(roi, nullptr);
  double heading = -1;
  EXPECT_TRUE(gst_structure_get_double(
      gst_video_region_of_interest_meta_get_param(roi, "vguide-detection"), "heading_deg",
      &heading));
}

TEST(Chain, FindsWhatTheLandingDetectorFindsOnTheSameFrame) {
  // The elements are adapters: through GStreamer the five stages give what
  // vg::LandingDetector gives on the same gray image.
  const std::vector<cv::Mat> frames = {
      default_scene(vg::Pattern::Cross), default_scene(vg::Pattern::Triangles),
      scene(vg::Pattern::Triangles, {320, 240}, 90, {100.3f, 150.6f}),
      scene(vg::Pattern::Cross, {320, 240}, 400, {170.f, 110.f})};  // larger than the frame
  for (size_t i = 0; i < frames.size(); ++i) {
    vg::LandingResult expected;
    vg::LandingDetector().run(frames[i], expected);
    auto h = harness(kChain);
    BufferPtr out = run_one(h.get(), frames[i], GST_VIDEO_FORMAT_I420);
    guint n = 0;
    const VgDetection* d = vg_analysis_meta_get_detections(meta_of(out), &n);
    ASSERT_EQ(n, expected.detections.size()) << "frame " << i;
    EXPECT_EQ(vg_analysis_meta_n_ellipses(meta_of(out)), expected.ellipses.size());
    EXPECT_EQ(vg_analysis_meta_n_segments(meta_of(out)), expected.segments.size());
    EXPECT_EQ(vg_analysis_meta_n_lines(meta_of(out)), expected.joined.lines.size());
    for (guint k = 0; k < n; ++k) {
      const vg::Detection& e = expected.detections[k];
      EXPECT_STREQ(vg_pattern_to_string(d[k].pattern), vg::pattern_name(e.pattern));
      EXPECT_FLOAT_EQ(d[k].x, e.center.x) << "frame " << i;
      EXPECT_FLOAT_EQ(d[k].y, e.center.y) << "frame " << i;
      EXPECT_FLOAT_EQ(d[k].score, e.score) << "frame " << i;
      EXPECT_EQ(bool(d[k].has_heading), e.heading_deg.has_value());
      EXPECT_EQ(bool(d[k].has_radius), e.radius_px.has_value());
    }
  }
}

TEST(Chain, FindsNothingOnAnEmptyFrame) {
  auto h = harness(kChain);
  BufferPtr out = run_one(h.get(), cv::Mat(240, 320, CV_8UC1, cv::Scalar(255)),
                          GST_VIDEO_FORMAT_GRAY8);
  ASSERT_NE(meta_of(out), nullptr);
  EXPECT_EQ(vg_analysis_meta_n_detections(meta_of(out)), 0u);
  EXPECT_TRUE(vg_analysis_meta_has_stage(meta_of(out), VG_STAGE_PATTERNS));
}

// ---- formats, caps, sizes ----

static const char* const kStages[] = {"vgbinarize", "vgellipsefinder", "vgsegmentfinder",
                                      "vglinejoiner", "vgpatternmatcher", "vgoverlay"};

TEST(Caps, EveryStageAcceptsEachSupportedFormatAndRefusesYUY2) {
  for (const char* name : kStages) {
    GstElement* e = gst_element_factory_make(name, nullptr);
    ASSERT_NE(e, nullptr) << name;
    GstPad* sink = gst_element_get_static_pad(e, "sink");
    for (GstVideoFormat f : supported_formats()) {
      GstCaps* caps = gst_caps_from_string(caps_for(f, 64, 48).c_str());
      EXPECT_TRUE(gst_pad_query_accept_caps(sink, caps))
          << name << " " << gst_video_format_to_string(f);
      gst_caps_unref(caps);
    }
    GstCaps* yuy2 = gst_caps_from_string(caps_for(GST_VIDEO_FORMAT_YUY2, 64, 48).c_str());
    EXPECT_FALSE(gst_pad_query_accept_caps(sink, yuy2)) << name;
    gst_caps_unref(yuy2);
    gst_object_unref(sink);
    gst_object_unref(e);
  }
}

TEST(Caps, TheChainFindsThePatternInEveryFormat) {
  for (GstVideoFormat f : supported_formats()) {
    auto h = harness(kChain);
    BufferPtr out = run_one(h.get(), default_scene(vg::Pattern::Cross), f);
    ASSERT_NE(meta_of(out), nullptr) << gst_video_format_to_string(f);
    EXPECT_EQ(vg_analysis_meta_n_detections(meta_of(out)), 1u) << gst_video_format_to_string(f);
  }
}

TEST(Caps, AnUnsupportedFormatIsNotNegotiatedAndTheErrorListsTheFormats) {
  for (const char* name : kStages) {
    auto h = harness(name);
    GstFlowReturn ret;
    run_one(h.get(), cv::Mat(48, 64, CV_8UC1, cv::Scalar(255)), GST_VIDEO_FORMAT_YUY2, &ret);
    EXPECT_EQ(ret, GST_FLOW_NOT_NEGOTIATED) << name;
    const std::string error = first_error(bus_of(h.get()));
    EXPECT_NE(error.find("cannot take"), std::string::npos) << name << ": " << error;
    EXPECT_NE(error.find("GRAY8, I420, NV12, RGB, BGR, RGBA, BGRA, RGBx, BGRx"),
              std::string::npos) << error;
  }
}

TEST(Caps, FramesSmallerThan16x16AreAnError) {
  for (const char* name : kStages) {
    auto h = harness(name);
    GstFlowReturn ret;
    run_one(h.get(), cv::Mat(8, 8, CV_8UC1, cv::Scalar(255)), GST_VIDEO_FORMAT_GRAY8, &ret);
    EXPECT_NE(ret, GST_FLOW_OK) << name;
    const std::string error = first_error(bus_of(h.get()));
    EXPECT_NE(error.find("8x8 are too small"), std::string::npos) << name << ": " << error;
  }
  auto h = harness("vgbinarize");
  EXPECT_NE(run_one(h.get(), cv::Mat(16, 16, CV_8UC1, cv::Scalar(255)), GST_VIDEO_FORMAT_GRAY8),
            nullptr);
}

// ---- properties ----

namespace {

int g_range_warnings = 0;
void count_warning(const gchar*, GLogLevelFlags, const gchar* message, gpointer) {
  if (strstr(message, "out of range")) ++g_range_warnings;
}

// The element's own properties (not GstObject's or the base classes').
std::vector<GParamSpec*> own_properties(GstElement* e) {
  guint n = 0;
  GParamSpec** all = g_object_class_list_properties(G_OBJECT_GET_CLASS(e), &n);
  std::vector<GParamSpec*> out;
  for (guint i = 0; i < n; ++i)
    if (all[i]->owner_type == G_OBJECT_TYPE(e)) out.push_back(all[i]);
  g_free(all);
  return out;
}

}  // namespace

TEST(Properties, DefaultsAreTheAlgorithmsDefaultsAndBlurbsStateThem) {
  GstElement* b = gst_element_factory_make("vgbinarize", nullptr);
  GstElement* e = gst_element_factory_make("vgellipsefinder", nullptr);
  GstElement* s = gst_element_factory_make("vgsegmentfinder", nullptr);
  GstElement* j = gst_element_factory_make("vglinejoiner", nullptr);
  GstElement* m = gst_element_factory_make("vgpatternmatcher", nullptr);
  gint blur = 0, hough = 0;
  gfloat min_radius = 0, angle = 0, min_score = 0;
  g_object_get(b, "blur-size", &blur, nullptr);
  g_object_get(e, "min-radius", &min_radius, nullptr);
  g_object_get(s, "hough-threshold", &hough, nullptr);
  g_object_get(j, "angle-tolerance", &angle, nullptr);
  g_object_get(m, "min-score", &min_score, nullptr);
  EXPECT_EQ(blur, vg::BinarizeParams{}.blur_size);
  EXPECT_EQ(min_radius, vg::EllipseParams{}.min_radius);
  EXPECT_EQ(hough, vg::SegmentParams{}.hough_threshold);
  EXPECT_EQ(angle, vg::JoinParams{}.angle_tolerance_deg);
  EXPECT_EQ(min_score, vg::MatchParams{}.min_score);

  for (GstElement* el : {b, e, s, j, m}) {
    for (GParamSpec* p : own_properties(el)) {
      gchar* lower = g_ascii_strdown(g_param_spec_get_blurb(p), -1);
      const std::string blurb = lower;
      g_free(lower);
      EXPECT_NE(blurb.find("default"), std::string::npos) << p->name << ": " << blurb;
      if (G_IS_PARAM_SPEC_INT(p) || G_IS_PARAM_SPEC_FLOAT(p) || G_IS_PARAM_SPEC_DOUBLE(p)) {
        EXPECT_NE(blurb.find("range"), std::string::npos) << p->name;
      }
      // A fresh element holds each property's declared default.
      GValue v = G_VALUE_INIT;
      g_value_init(&v, p->value_type);
      g_object_get_property(G_OBJECT(el), p->name, &v);
      EXPECT_EQ(g_param_values_cmp(p, &v, g_param_spec_get_default_value(p)), 0) << p->name;
      g_value_unset(&v);
    }
    gst_object_unref(el);
  }
}

TEST(Properties, OutOfRangeValuesAreRejectedAndTheOldValueKept) {
  const guint handler = g_log_set_handler("GLib-GObject", G_LOG_LEVEL_WARNING, count_warning, nullptr);
  for (const char* name : kStages) {
    GstElement* el = gst_element_factory_make(name, nullptr);
    for (GParamSpec* p : own_properties(el)) {
      GValue before = G_VALUE_INIT, bad = G_VALUE_INIT, after = G_VALUE_INIT;
      g_value_init(&before, p->value_type);
      g_value_init(&after, p->value_type);
      g_object_get_property(G_OBJECT(el), p->name, &before);
      if (G_IS_PARAM_SPEC_INT(p)) {
        g_value_init(&bad, G_TYPE_INT);
        g_value_set_int(&bad, G_PARAM_SPEC_INT(p)->maximum + 1);
        if (G_PARAM_SPEC_INT(p)->maximum == G_MAXINT) continue;
      } else if (G_IS_PARAM_SPEC_FLOAT(p)) {
        g_value_init(&bad, G_TYPE_FLOAT);
        g_value_set_float(&bad, G_PARAM_SPEC_FLOAT(p)->maximum * 2 + 1);
      } else if (G_IS_PARAM_SPEC_DOUBLE(p)) {
        g_value_init(&bad, G_TYPE_DOUBLE);
        g_value_set_double(&bad, G_PARAM_SPEC_DOUBLE(p)->maximum * 2 + 1);
      } else {
        continue;
      }
      const int warnings_before = g_range_warnings;
      g_object_set_property(G_OBJECT(el), p->name, &bad);
      EXPECT_EQ(g_range_warnings, warnings_before + 1) << name << "." << p->name;
      g_object_get_property(G_OBJECT(el), p->name, &after);
      EXPECT_EQ(g_param_values_cmp(p, &before, &after), 0) << name << "." << p->name;
      g_value_unset(&before);
      g_value_unset(&bad);
      g_value_unset(&after);
    }
    gst_object_unref(el);
  }
  g_log_remove_handler("GLib-GObject", handler);
}

TEST(Properties, BlurredMinCorrelationTurnsTheBlurredComparisonOnAndOff) {
  // Frame 557 of the quality benchmark's first set: a cross 18.5 px across,
  // blurred by 1.4 px, that only the drawing seen through blur finds.
  const vg::media::Scene scene = vg::media::render_scene(vg::media::make_benchmark_set(1, 600, {640, 480}).at(557));
  cv::Mat gray;
  cv::cvtColor(scene.image, gray, cv::COLOR_BGR2GRAY);
  const char* chain = "vgbinarize ! vgellipsefinder ! vgsegmentfinder ! vglinejoiner ! vgpatternmatcher";
  auto on = harness(chain);
  BufferPtr found = run_one(on.get(), gray, GST_VIDEO_FORMAT_GRAY8);
  ASSERT_EQ(vg_analysis_meta_n_detections(meta_of(found)), 1u);
  auto off = harness((std::string(chain) + " blurred-min-correlation=0").c_str());
  found = run_one(off.get(), gray, GST_VIDEO_FORMAT_GRAY8);
  EXPECT_EQ(vg_analysis_meta_n_detections(meta_of(found)), 0u);
}

TEST(Properties, ChangeWhatTheStageDoes) {
  // Looking only for triangles, the cross is not reported.
  auto h = harness(
      "vgbinarize ! vgellipsefinder ! vgsegmentfinder ! vglinejoiner ! "
      "vgpatternmatcher patterns=triangles");
  BufferPtr out = run_one(h.get(), default_scene(vg::Pattern::Cross), GST_VIDEO_FORMAT_GRAY8);
  EXPECT_EQ(vg_analysis_meta_n_detections(meta_of(out)), 0u);
  // Rings larger than the ring in the frame are the only ones kept.
  auto big = harness("vgbinarize ! vgellipsefinder min-radius=120");
  out = run_one(big.get(), default_scene(vg::Pattern::Cross), GST_VIDEO_FORMAT_GRAY8);
  EXPECT_EQ(vg_analysis_meta_n_ellipses(meta_of(out)), 0u);
}
