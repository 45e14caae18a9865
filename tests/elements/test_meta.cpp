// The analysis meta: ids and parents, and that it travels: copies share the
// mask, queue/tee/videoconvert keep it, videoscale rescales it; pending
// lines (a GPU stage's) are made once, at the first read, as if added then.
#include "element_test.h"

#include <gst/app/gstappsink.h>
#include <gst/app/gstappsrc.h>

#include <atomic>
#include <cmath>
#include <functional>
#include <thread>

using namespace vgtest;

namespace {

struct Known {
  gint ellipse, segment, line_a, line_b, intersection, detection;
};

// A frame's analysis written by hand, as the stages would.
Known add_known_analysis(GstBuffer* buffer, GstBuffer** mask_out = nullptr) {
  VgAnalysisMeta* meta = vg_analysis_meta_get_or_add(buffer);
  Known k{};
  VgEllipse e{0, VG_ID_NONE, 100.f, 80.f, 60.f, 40.f, 30.f, 20.f};
  k.ellipse = vg_analysis_meta_add_ellipse(meta, &e);
  VgSegment s{0, k.ellipse, 90.f, 70.f, 110.f, 90.f};
  k.segment = vg_analysis_meta_add_segment(meta, &s);
  VgLine la{0, k.ellipse, 80.f, 80.f, 120.f, 80.f, 2};
  VgLine lb{0, k.ellipse, 100.f, 60.f, 100.f, 100.f, 1};
  k.line_a = vg_analysis_meta_add_line(meta, &la);
  k.line_b = vg_analysis_meta_add_line(meta, &lb);
  VgIntersection x{0, k.line_a, k.line_b, k.ellipse, 100.f, 80.f, 90.f};
  k.intersection = vg_analysis_meta_add_intersection(meta, &x);
  VgDetection d{};
  d.parent = k.ellipse;
  d.pattern = VG_PATTERN_TRIANGLES;
  d.x = 100.5f;
  d.y = 80.25f;
  d.has_heading = TRUE;
  d.heading_deg = 45.f;
  d.has_radius = TRUE;
  d.radius_px = 25.f;
  d.score = 0.9f;
  k.detection = vg_analysis_meta_add_detection(meta, &d);
  GstBuffer* mask = gst_buffer_new_allocate(nullptr, 320 * 240, nullptr);
  gst_buffer_memset(mask, 0, 0, 320 * 240);
  EXPECT_TRUE(vg_analysis_meta_set_mask(meta, mask, 320, 240, 320));
  if (mask_out) *mask_out = mask;
  gst_buffer_unref(mask);
  for (VgStage st : {VG_STAGE_BINARIZE, VG_STAGE_ELLIPSES, VG_STAGE_PATTERNS})
    vg_analysis_meta_mark_stage(meta, st);
  return k;
}

// Pushes `in` into appsrc "src" of the pipeline and returns the buffer each
// named appsink received.
std::vector<BufferPtr> run(const std::string& description, GstBuffer* in,
                           const std::vector<std::string>& sinks) {
  GError* error = nullptr;
  GstElement* pipeline = gst_parse_launch(description.c_str(), &error);
  EXPECT_EQ(error, nullptr) << (error ? error->message : "");
  if (!pipeline) return {};
  GstElement* src = gst_bin_get_by_name(GST_BIN(pipeline), "src");
  EXPECT_EQ(gst_element_set_state(pipeline, GST_STATE_PLAYING) != GST_STATE_CHANGE_FAILURE, true);
  EXPECT_EQ(gst_app_src_push_buffer(GST_APP_SRC(src), in), GST_FLOW_OK);
  gst_app_src_end_of_stream(GST_APP_SRC(src));
  std::vector<BufferPtr> out;
  for (const std::string& name : sinks) {
    GstElement* sink = gst_bin_get_by_name(GST_BIN(pipeline), name.c_str());
    GstSample* sample = gst_app_sink_try_pull_sample(GST_APP_SINK(sink), 5 * GST_SECOND);
    EXPECT_NE(sample, nullptr) << name;
    out.emplace_back(sample ? gst_buffer_ref(gst_sample_get_buffer(sample)) : nullptr);
    if (sample) gst_sample_unref(sample);
    gst_object_unref(sink);
  }
  GstBus* bus = gst_element_get_bus(pipeline);
  EXPECT_EQ(first_error(bus), "");
  gst_object_unref(bus);
  gst_element_set_state(pipeline, GST_STATE_NULL);
  gst_object_unref(src);
  gst_object_unref(pipeline);
  return out;
}

const std::string kSrc =
    "appsrc name=src format=time caps=video/x-raw,format=GRAY8,width=320,height=240,"
    "framerate=30/1 ! ";

GstBuffer* known_frame(GstBuffer** mask = nullptr) {
  GstBuffer* b = make_buffer(cv::Mat(240, 320, CV_8UC1, cv::Scalar(200)), GST_VIDEO_FORMAT_GRAY8);
  add_known_analysis(b, mask);
  return b;
}

void expect_same_entries(const VgAnalysisMeta* a, const VgAnalysisMeta* b) {
  ASSERT_NE(a, nullptr);
  ASSERT_NE(b, nullptr);
  ASSERT_EQ(vg_analysis_meta_n_ellipses(a), vg_analysis_meta_n_ellipses(b));
  ASSERT_EQ(vg_analysis_meta_n_segments(a), vg_analysis_meta_n_segments(b));
  ASSERT_EQ(vg_analysis_meta_n_lines(a), vg_analysis_meta_n_lines(b));
  ASSERT_EQ(vg_analysis_meta_n_intersections(a), vg_analysis_meta_n_intersections(b));
  ASSERT_EQ(vg_analysis_meta_n_detections(a), vg_analysis_meta_n_detections(b));
  EXPECT_EQ(memcmp(vg_analysis_meta_get_ellipse(a, 0), vg_analysis_meta_get_ellipse(b, 0),
                   sizeof(VgEllipse)), 0);
  EXPECT_EQ(memcmp(vg_analysis_meta_get_segment(a, 0), vg_analysis_meta_get_segment(b, 0),
                   sizeof(VgSegment)), 0);
  EXPECT_EQ(memcmp(vg_analysis_meta_get_line(a, 1), vg_analysis_meta_get_line(b, 1),
                   sizeof(VgLine)), 0);
  EXPECT_EQ(memcmp(vg_analysis_meta_get_intersection(a, 0),
                   vg_analysis_meta_get_intersection(b, 0), sizeof(VgIntersection)), 0);
  EXPECT_EQ(memcmp(vg_analysis_meta_get_detection(a, 0), vg_analysis_meta_get_detection(b, 0),
                   sizeof(VgDetection)), 0);
  for (VgStage st : {VG_STAGE_BINARIZE, VG_STAGE_ELLIPSES, VG_STAGE_PATTERNS})
    EXPECT_EQ(vg_analysis_meta_has_stage(a, st), vg_analysis_meta_has_stage(b, st));
}

GstBuffer* mask_of(const VgAnalysisMeta* meta) {
  GstBuffer* mask = nullptr;
  vg_analysis_meta_get_mask(meta, &mask, nullptr, nullptr, nullptr, nullptr, nullptr);
  return mask;
}

}  // namespace

TEST(Meta, EntriesGetUniqueIdsAndKeepTheirParents) {
  BufferPtr b(gst_buffer_new());
  const Known k = add_known_analysis(b.get());
  const VgAnalysisMeta* meta = gst_buffer_get_vg_analysis_meta(b.get());
  ASSERT_NE(meta, nullptr);
  EXPECT_EQ(vg_analysis_meta_get_or_add(b.get()), meta);  // one meta per buffer
  const std::vector<gint> ids = {k.ellipse, k.segment, k.line_a, k.line_b, k.intersection,
                                 k.detection};
  for (size_t i = 1; i < ids.size(); ++i) EXPECT_NE(ids[i], ids[i - 1]);
  EXPECT_EQ(vg_analysis_meta_get_segment(meta, 0)->parent, k.ellipse);
  EXPECT_EQ(vg_analysis_meta_get_intersection(meta, 0)->parent, k.line_a);
  EXPECT_EQ(vg_analysis_meta_get_intersection(meta, 0)->line_b, k.line_b);
  EXPECT_EQ(vg_analysis_meta_find_line(meta, k.line_b)->x0, 100.f);
  EXPECT_EQ(vg_analysis_meta_find_ellipse(meta, k.line_a), nullptr);  // a line, not an ellipse
  EXPECT_EQ(vg_analysis_meta_get_detection(meta, 1), nullptr);
  guint n = 0;
  EXPECT_EQ(vg_analysis_meta_get_detections(meta, &n)->id, k.detection);
  EXPECT_EQ(n, 1u);
  EXPECT_STREQ(vg_pattern_to_string(VG_PATTERN_TRIANGLES), "triangles");
  VgPattern p;
  EXPECT_TRUE(vg_pattern_from_string("cross", &p));
  EXPECT_EQ(p, VG_PATTERN_CROSS);
  EXPECT_FALSE(vg_pattern_from_string("circle", &p));
}

TEST(Meta, TheMaskIsSetOnceAndSharedByCopies) {
  GstBuffer* mask = nullptr;
  BufferPtr b(known_frame(&mask));
  VgAnalysisMeta* meta = gst_buffer_get_vg_analysis_meta(b.get());
  GstBuffer* other = gst_buffer_new_allocate(nullptr, 320 * 240, nullptr);
  EXPECT_FALSE(vg_analysis_meta_set_mask(meta, other, 320, 240, 320));
  gst_buffer_unref(other);
  EXPECT_EQ(mask_of(meta), mask);

  BufferPtr copy(gst_buffer_copy(b.get()));
  const VgAnalysisMeta* copied = gst_buffer_get_vg_analysis_meta(copy.get());
  expect_same_entries(meta, copied);
  EXPECT_EQ(mask_of(copied), mask);  // the same pixels, not a copy
}

TEST(Meta, SurvivesQueueAndTeeAndACopyForAWritingBranch) {
  GstBuffer* mask = nullptr;
  GstBuffer* in = known_frame(&mask);
  BufferPtr reference(gst_buffer_copy(in));
  auto out = run(kSrc + "tee name=t t. ! queue ! appsink name=a sync=false "
                        "t. ! queue ! vgoverlay ! appsink name=b sync=false",
                 in, {"a", "b"});
  ASSERT_EQ(out.size(), 2u);
  const VgAnalysisMeta* ref = gst_buffer_get_vg_analysis_meta(reference.get());
  expect_same_entries(ref, gst_buffer_get_vg_analysis_meta(out[0].get()));
  expect_same_entries(ref, gst_buffer_get_vg_analysis_meta(out[1].get()));
  // The overlay drew on its own copy: the other branch's frame is untouched.
  EXPECT_NE(out[0].get(), out[1].get());
  EXPECT_EQ(mask_of(gst_buffer_get_vg_analysis_meta(out[1].get())), mask);
  GstVideoInfo info;
  gst_video_info_set_format(&info, GST_VIDEO_FORMAT_GRAY8, 320, 240);
  EXPECT_EQ(pixels(out[0].get(), info), pixels(reference.get(), info));
  EXPECT_NE(pixels(out[1].get(), info), pixels(reference.get(), info));
}

TEST(Meta, SurvivesVideoconvert) {
  BufferPtr reference(known_frame());
  for (const char* format : {"RGB", "BGRx", "I420", "NV12"}) {
    auto out = run(kSrc + "videoconvert ! video/x-raw,format=" + format +
                       " ! appsink name=out sync=false",
                   gst_buffer_copy(reference.get()), {"out"});
    ASSERT_EQ(out.size(), 1u);
    expect_same_entries(gst_buffer_get_vg_analysis_meta(reference.get()),
                        gst_buffer_get_vg_analysis_meta(out[0].get()));
  }
}

TEST(Meta, VideoscaleRescalesEveryCoordinateAndRecordsTheMaskScale) {
  BufferPtr reference(known_frame());
  auto out = run(kSrc + "videoscale ! video/x-raw,width=160,height=120 ! appsink name=out sync=false",
                 gst_buffer_copy(reference.get()), {"out"});
  ASSERT_EQ(out.size(), 1u);
  const VgAnalysisMeta* m = gst_buffer_get_vg_analysis_meta(out[0].get());
  ASSERT_NE(m, nullptr);
  const VgEllipse* e = vg_analysis_meta_get_ellipse(m, 0);
  EXPECT_FLOAT_EQ(e->cx, 50.f);
  EXPECT_FLOAT_EQ(e->cy, 40.f);
  EXPECT_NEAR(e->width, 30.f, 1e-3);
  EXPECT_NEAR(e->height, 20.f, 1e-3);
  EXPECT_NEAR(e->angle_deg, 30.f, 1e-3);
  EXPECT_NEAR(e->inner_radius, 10.f, 1e-4);
  const VgSegment* s = vg_analysis_meta_get_segment(m, 0);
  EXPECT_FLOAT_EQ(s->x0, 45.f);
  EXPECT_FLOAT_EQ(s->y1, 45.f);
  EXPECT_FLOAT_EQ(vg_analysis_meta_get_line(m, 0)->x1, 60.f);
  const VgIntersection* x = vg_analysis_meta_get_intersection(m, 0);
  EXPECT_FLOAT_EQ(x->x, 50.f);
  EXPECT_NEAR(x->angle_deg, 90.f, 1e-3);
  const VgDetection* d = vg_analysis_meta_get_detection(m, 0);
  EXPECT_FLOAT_EQ(d->x, 50.25f);
  EXPECT_FLOAT_EQ(d->y, 40.125f);
  EXPECT_NEAR(d->heading_deg, 45.f, 1e-3);
  EXPECT_NEAR(d->radius_px, 12.5f, 1e-3);  // the scaled ring's mean radius
  // The mask keeps its own 320x240 pixels; one of them covers half a frame pixel.
  gint w = 0, h = 0;
  gdouble sx = 0, sy = 0;
  ASSERT_TRUE(vg_analysis_meta_get_mask(m, nullptr, &w, &h, nullptr, &sx, &sy));
  EXPECT_EQ(w, 320);
  EXPECT_EQ(h, 240);
  EXPECT_DOUBLE_EQ(sx, 0.5);
  EXPECT_DOUBLE_EQ(sy, 0.5);
}

TEST(Meta, VideoscaleToAnotherAspectTurnsHeadingsAndEllipses) {
  BufferPtr reference(known_frame());
  auto out = run(kSrc + "videoscale add-borders=false ! video/x-raw,width=640,height=240,"
                        "pixel-aspect-ratio=1/1 ! appsink name=out sync=false",
                 gst_buffer_copy(reference.get()), {"out"});
  ASSERT_EQ(out.size(), 1u);
  const VgAnalysisMeta* m = gst_buffer_get_vg_analysis_meta(out[0].get());
  ASSERT_NE(m, nullptr);
  const VgEllipse* e = vg_analysis_meta_get_ellipse(m, 0);
  EXPECT_FLOAT_EQ(e->cx, 200.f);
  EXPECT_FLOAT_EQ(e->cy, 80.f);
  EXPECT_NEAR(e->width * e->height, 2 * 60.f * 40.f, 1.0);  // the area doubles
  const VgDetection* d = vg_analysis_meta_get_detection(m, 0);
  EXPECT_FLOAT_EQ(d->x, 201.f);
  // Up-right at 45 degrees, stretched twice as wide: atan2(2, 1).
  EXPECT_NEAR(d->heading_deg, std::atan2(2.0, 1.0) * 180 / M_PI, 1e-3);
  const VgIntersection* x = vg_analysis_meta_get_intersection(m, 0);
  EXPECT_NEAR(x->angle_deg, 90.f, 1e-3);  // a horizontal and a vertical line stay so
}

// ---- pending lines (a GPU stage's, vg_analysis_meta_set_pending) ----

namespace {

struct PendingLines {
  std::atomic<int> resolved{0}, destroyed{0};
  gint ellipse = VG_ID_NONE;
  int lines = 2;
  int delay_ms = 0;
};

// Adds what add_known_analysis adds after its segment: `lines` lines, one
// intersection of the first two.
void add_lines(VgAnalysisMeta* meta, gint ellipse, int lines) {
  std::vector<gint> ids;
  for (int i = 0; i < lines; ++i) {
    VgLine l{0, ellipse, 80.f + float(i), 80.f, 120.f, 80.f + float(i), 1 + i % 3};
    ids.push_back(vg_analysis_meta_add_line(meta, &l));
  }
  if (lines >= 2) {
    VgIntersection x{0, ids[0], ids[1], ellipse, 100.f, 80.f, 90.f};
    vg_analysis_meta_add_intersection(meta, &x);
  }
}

void resolve_lines(VgAnalysisMeta* meta, gpointer data) {
  auto* p = static_cast<PendingLines*>(data);
  if (p->delay_ms) g_usleep(gulong(p->delay_ms) * 1000);
  add_lines(meta, p->ellipse, p->lines);
  ++p->resolved;
}

void destroy_lines(gpointer data) { ++static_cast<PendingLines*>(data)->destroyed; }

// An ellipse and a segment added, the lines left pending.
VgAnalysisMeta* with_pending(GstBuffer* buffer, PendingLines& p) {
  VgAnalysisMeta* meta = vg_analysis_meta_get_or_add(buffer);
  VgEllipse e{0, VG_ID_NONE, 100.f, 80.f, 60.f, 40.f, 30.f, 20.f};
  p.ellipse = vg_analysis_meta_add_ellipse(meta, &e);
  VgSegment s{0, p.ellipse, 90.f, 70.f, 110.f, 90.f};
  vg_analysis_meta_add_segment(meta, &s);
  vg_analysis_meta_set_pending(meta, resolve_lines, &p, destroy_lines);
  return meta;
}

void expect_same_lines(const VgAnalysisMeta* a, const VgAnalysisMeta* b) {
  ASSERT_EQ(vg_analysis_meta_n_lines(a), vg_analysis_meta_n_lines(b));
  for (guint i = 0; i < vg_analysis_meta_n_lines(a); ++i)
    EXPECT_EQ(memcmp(vg_analysis_meta_get_line(a, i), vg_analysis_meta_get_line(b, i), sizeof(VgLine)), 0) << i;
  ASSERT_EQ(vg_analysis_meta_n_intersections(a), vg_analysis_meta_n_intersections(b));
  for (guint i = 0; i < vg_analysis_meta_n_intersections(a); ++i)
    EXPECT_EQ(memcmp(vg_analysis_meta_get_intersection(a, i), vg_analysis_meta_get_intersection(b, i),
                     sizeof(VgIntersection)), 0) << i;
}

}  // namespace

TEST(MetaPending, LinesAreMadeAtTheFirstReadWithTheIdsOfLinesAddedAtOnce) {
  PendingLines p;
  BufferPtr lazy(gst_buffer_new());
  VgAnalysisMeta* meta = with_pending(lazy.get(), p);
  // The ellipses and segments are read as they are: still pending.
  EXPECT_EQ(vg_analysis_meta_n_ellipses(meta), 1u);
  EXPECT_EQ(vg_analysis_meta_get_segment(meta, 0)->parent, p.ellipse);
  EXPECT_NE(vg_analysis_meta_find_ellipse(meta, p.ellipse), nullptr);
  EXPECT_TRUE(vg_analysis_meta_is_pending(meta));
  EXPECT_EQ(p.resolved, 0);
  EXPECT_EQ(vg_analysis_meta_peek_pending(meta, resolve_lines), &p);
  EXPECT_EQ(vg_analysis_meta_peek_pending(meta, nullptr), nullptr);  // not its function

  // A detection added after: the lines' ids come first, as if added at once.
  VgDetection d{};
  d.parent = p.ellipse;
  const gint detection = vg_analysis_meta_add_detection(meta, &d);
  EXPECT_EQ(p.resolved, 1);
  EXPECT_FALSE(vg_analysis_meta_is_pending(meta));

  BufferPtr eager(gst_buffer_new());
  VgAnalysisMeta* at_once = vg_analysis_meta_get_or_add(eager.get());
  VgEllipse e{0, VG_ID_NONE, 100.f, 80.f, 60.f, 40.f, 30.f, 20.f};
  const gint ellipse = vg_analysis_meta_add_ellipse(at_once, &e);
  VgSegment s{0, ellipse, 90.f, 70.f, 110.f, 90.f};
  vg_analysis_meta_add_segment(at_once, &s);
  add_lines(at_once, ellipse, 2);
  EXPECT_EQ(vg_analysis_meta_add_detection(at_once, &d), detection);
  expect_same_lines(meta, at_once);
  // Read again: made once.
  EXPECT_EQ(vg_analysis_meta_n_lines(meta), 2u);
  EXPECT_EQ(p.resolved, 1);
  // Its data lives as long as the meta (a stage after may read it there).
  EXPECT_EQ(vg_analysis_meta_peek_pending(meta, resolve_lines), &p);
  EXPECT_EQ(p.destroyed, 0);
  lazy.reset();
  EXPECT_EQ(p.destroyed, 1);
}

TEST(MetaPending, EachReaderOfLinesMakesThem) {
  // Every way to the lines, intersections and detections makes them first.
  using Read = std::function<void(const VgAnalysisMeta*)>;
  const std::vector<std::pair<const char*, Read>> reads = {
      {"n_lines", [](const VgAnalysisMeta* m) { vg_analysis_meta_n_lines(m); }},
      {"get_line", [](const VgAnalysisMeta* m) { vg_analysis_meta_get_line(m, 0); }},
      {"find_line", [](const VgAnalysisMeta* m) { vg_analysis_meta_find_line(m, 2); }},
      {"n_intersections", [](const VgAnalysisMeta* m) { vg_analysis_meta_n_intersections(m); }},
      {"get_intersection", [](const VgAnalysisMeta* m) { vg_analysis_meta_get_intersection(m, 0); }},
      {"n_detections", [](const VgAnalysisMeta* m) { vg_analysis_meta_n_detections(m); }},
      {"get_detections", [](const VgAnalysisMeta* m) { vg_analysis_meta_get_detections(m, nullptr); }},
  };
  for (const auto& [name, read] : reads) {
    PendingLines p;
    BufferPtr b(gst_buffer_new());
    const VgAnalysisMeta* meta = with_pending(b.get(), p);
    read(meta);
    EXPECT_EQ(p.resolved, 1) << name;
    EXPECT_EQ(vg_analysis_meta_n_lines(meta), 2u) << name;
  }
}

TEST(MetaPending, ACopyHasTheLinesAndNothingPending) {
  PendingLines p;
  BufferPtr b(gst_buffer_new());
  const VgAnalysisMeta* meta = with_pending(b.get(), p);
  BufferPtr copy(gst_buffer_copy(b.get()));
  const VgAnalysisMeta* copied = gst_buffer_get_vg_analysis_meta(copy.get());
  EXPECT_EQ(p.resolved, 1);
  EXPECT_FALSE(vg_analysis_meta_is_pending(copied));
  EXPECT_EQ(vg_analysis_meta_peek_pending(copied, resolve_lines), nullptr);
  expect_same_lines(meta, copied);
  EXPECT_EQ(vg_analysis_meta_n_lines(copied), 2u);
  copy.reset();
  EXPECT_EQ(p.destroyed, 0);  // the copy does not own it
}

TEST(MetaPending, ReadersOnTwoThreadsSeeAllTheLinesMadeOnce) {
  // A tee's branches read the one buffer's meta at once: the second reader
  // waits for the first's lines, never sees some of them.
  for (int round = 0; round < 20; ++round) {
    PendingLines p;
    p.lines = 200;
    p.delay_ms = 5;
    BufferPtr b(gst_buffer_new());
    const VgAnalysisMeta* meta = with_pending(b.get(), p);
    std::atomic<bool> go{false};
    guint seen[2] = {0, 0};
    auto reader = [&](int k) {
      while (!go) std::this_thread::yield();
      seen[k] = vg_analysis_meta_n_lines(meta);
    };
    std::thread t0(reader, 0), t1(reader, 1);
    go = true;
    t0.join();
    t1.join();
    EXPECT_EQ(seen[0], 200u) << round;
    EXPECT_EQ(seen[1], 200u) << round;
    EXPECT_EQ(p.resolved, 1) << round;
  }
}

TEST(MetaPending, ASecondPendingMakesTheFirstsLinesFirst) {
  PendingLines first, second;
  BufferPtr b(gst_buffer_new());
  VgAnalysisMeta* meta = with_pending(b.get(), first);
  second.ellipse = first.ellipse;
  second.lines = 3;
  vg_analysis_meta_set_pending(meta, resolve_lines, &second, destroy_lines);
  EXPECT_EQ(first.resolved, 1);
  EXPECT_EQ(first.destroyed, 1);  // replaced
  EXPECT_EQ(vg_analysis_meta_n_lines(meta), 5u);
  EXPECT_EQ(second.resolved, 1);
}

namespace {

// A tracked frame's ring left pending (vgcudaellipsefinder's refit): the
// ring and nothing else yet.
struct PendingRing {
  int resolved = 0, destroyed = 0;
};

void resolve_ring(VgAnalysisMeta* meta, gpointer data) {
  VgEllipse e{0, VG_ID_NONE, 100.f, 80.f, 60.f, 40.f, 30.f, 20.f};
  vg_analysis_meta_add_ellipse(meta, &e);
  ++static_cast<PendingRing*>(data)->resolved;
}

void destroy_ring(gpointer data) { ++static_cast<PendingRing*>(data)->destroyed; }

}  // namespace

TEST(MetaPending, PendingEllipsesAreMadeByEachReaderOfEllipses) {
  using Read = std::function<gint(const VgAnalysisMeta*)>;
  const std::vector<std::pair<const char*, Read>> reads = {
      {"n_ellipses", [](const VgAnalysisMeta* m) { return gint(vg_analysis_meta_n_ellipses(m)); }},
      {"get_ellipse",
       [](const VgAnalysisMeta* m) {
         const VgEllipse* e = vg_analysis_meta_get_ellipse(m, 0);
         return e ? e->id + 1 : VG_ID_NONE;  // the first id is 0
       }},
      {"find_ellipse",
       [](const VgAnalysisMeta* m) {
         const VgEllipse* e = vg_analysis_meta_find_ellipse(m, 0);
         return e ? e->id + 1 : VG_ID_NONE;
       }},
      {"n_lines", [](const VgAnalysisMeta* m) { return gint(vg_analysis_meta_n_lines(m)) + 1; }},
  };
  for (const auto& [name, read] : reads) {
    PendingRing p;
    BufferPtr b(gst_buffer_new());
    VgAnalysisMeta* meta = vg_analysis_meta_get_or_add(b.get());
    vg_analysis_meta_set_pending_ellipses(meta, resolve_ring, &p, destroy_ring);
    EXPECT_TRUE(vg_analysis_meta_is_pending(meta)) << name;
    EXPECT_EQ(vg_analysis_meta_peek_pending(meta, resolve_ring), &p) << name;
    EXPECT_EQ(p.resolved, 0) << name;
    // The ring is there at the first read, whichever reader it is.
    EXPECT_EQ(read(meta), 1) << name;
    EXPECT_EQ(p.resolved, 1) << name;
    EXPECT_FALSE(vg_analysis_meta_is_pending(meta)) << name;
    EXPECT_EQ(vg_analysis_meta_n_ellipses(meta), 1u) << name;
    EXPECT_EQ(p.resolved, 1) << name;  // made once
    b.reset();
    EXPECT_EQ(p.destroyed, 1) << name;
  }
}

TEST(MetaPending, APendingJoinAfterAPendingRingLeavesTheEllipsesAsTheyAre) {
  // The joiner's pending replaces the refit's once the ring is made: reading
  // the ellipses then makes no lines (the matcher reads them where they lie
  // first, before its wait).
  PendingRing ring;
  PendingLines lines;
  BufferPtr b(gst_buffer_new());
  VgAnalysisMeta* meta = vg_analysis_meta_get_or_add(b.get());
  vg_analysis_meta_set_pending_ellipses(meta, resolve_ring, &ring, destroy_ring);
  ASSERT_EQ(vg_analysis_meta_n_ellipses(meta), 1u);
  lines.ellipse = vg_analysis_meta_get_ellipse(meta, 0)->id;
  vg_analysis_meta_set_pending(meta, resolve_lines, &lines, destroy_lines);
  EXPECT_EQ(ring.destroyed, 1);  // replaced
  EXPECT_EQ(vg_analysis_meta_n_ellipses(meta), 1u);
  EXPECT_NE(vg_analysis_meta_find_ellipse(meta, lines.ellipse), nullptr);
  EXPECT_EQ(lines.resolved, 0);
  EXPECT_TRUE(vg_analysis_meta_is_pending(meta));
  EXPECT_EQ(vg_analysis_meta_n_lines(meta), 2u);
  EXPECT_EQ(lines.resolved, 1);
}
