// The tracker's search region fed back upstream: vgposeestimator asks the
// detector's stages (the "vguide/search-region" event) to search only near
// its prediction; they record the region on the meta and find the pad there;
// a lost track gives the whole frame back.
#include "element_test.h"

#include "scene/scene.h"

#include <opencv2/imgproc.hpp>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>

using namespace vgtest;

namespace {

vg::media::SceneParams pad_scene(cv::Point2f centre, uint32_t frame, float diameter) {
  vg::media::SceneParams p;
  p.frame = {640, 480};
  p.pattern = vg::Pattern::Cross;
  p.diameter_px = diameter;
  p.center = centre;
  p.noise_sigma = 3;
  p.frame_index = frame;
  return p;
}

cv::Mat pad_at(cv::Point2f centre, uint32_t frame) {
  vg::media::SceneParams p;
  p.frame = {640, 480};
  p.pattern = vg::Pattern::Cross;
  p.diameter_px = 90;
  p.center = centre;
  p.noise_sigma = 3;
  p.frame_index = frame;
  cv::Mat gray;
  cv::cvtColor(vg::media::render_scene(p).image, gray, cv::COLOR_BGR2GRAY);
  return gray;
}

struct FrameResult {
  bool has_region = false;
  cv::Rect region;
  bool has_ring = false;  // the ring the tracker expected, on the meta
  cv::Point2f ring_at;
  bool found = false;
  cv::Point2f at;
};

FrameResult push(GstHarness* h, const cv::Mat& gray, int i) {
  FrameResult r;
  EXPECT_EQ(gst_harness_push(h, make_buffer(gray, GST_VIDEO_FORMAT_GRAY8, GstClockTime(i) * GST_SECOND / 30)),
            GST_FLOW_OK);
  BufferPtr out(gst_harness_pull(h));
  const VgAnalysisMeta* meta = out ? gst_buffer_get_vg_analysis_meta(out.get()) : nullptr;
  if (!meta) return r;
  gint x, y, w, hh;
  r.has_region = vg_analysis_meta_get_search_region(meta, &x, &y, &w, &hh);
  if (r.has_region) r.region = {x, y, w, hh};
  VgEllipse ring;
  r.has_ring = vg_analysis_meta_get_predicted_ring(meta, &ring);
  if (r.has_ring) r.ring_at = {ring.cx, ring.cy};
  if (vg_analysis_meta_n_detections(meta) > 0) {
    r.found = true;
    r.at = {vg_analysis_meta_get_detection(meta, 0)->x, vg_analysis_meta_get_detection(meta, 0)->y};
  }
  return r;
}

// Pushes `frames` (GRAY8, 30 a second) as fast as they are taken, pulling
// each one `ahead` frames behind with `pull` (its index), then the rest.
template <class Pull>
void push_pulling_behind(GstHarness* h, const std::vector<cv::Mat>& frames, int ahead, Pull& pull) {
  const int n = int(frames.size());
  for (int i = 0; i < n; ++i) {
    ASSERT_EQ(gst_harness_push(h, make_buffer(frames[size_t(i)], GST_VIDEO_FORMAT_GRAY8, GstClockTime(i) * GST_SECOND / 30)),
              GST_FLOW_OK);
    if (i >= ahead) {
      ASSERT_NO_FATAL_FAILURE(pull(i - ahead));
    }
  }
  for (int i = std::max(0, n - ahead); i < n; ++i) ASSERT_NO_FATAL_FAILURE(pull(i));
}

}  // namespace

TEST(SearchRegion, TheTrackersRegionNarrowsTheSearchAndTheTargetStaysFound) {
  auto h = harness("vglandingdetector ! vgposeestimator");
  gst_harness_set_src_caps_str(h.get(), caps_for(GST_VIDEO_FORMAT_GRAY8, 640, 480).c_str());
  int narrowed = 0, with_ring = 0;
  for (int i = 0; i < 40; ++i) {
    const cv::Point2f centre(200.f + 3.f * i, 240.f + 1.f * i);
    const FrameResult r = push(h.get(), pad_at(centre, uint32_t(i)), i);
    ASSERT_TRUE(r.found) << "frame " << i << " region " << r.has_region << " " << r.region;
    EXPECT_LT(cv::norm(r.at - centre), 1.0) << "frame " << i;
    if (i == 0) {
      EXPECT_FALSE(r.has_region) << "no track before the first frame";
    }
    if (r.has_region) {
      ++narrowed;
      EXPECT_TRUE(r.region.contains(cv::Point(centre))) << "frame " << i;
      EXPECT_LT(r.region.area(), 640 * 480 / 4) << "frame " << i;
    }
    if (r.has_ring) {
      // Last frame's ring moved to the prediction: within a tenth of its radius (45 px)
      // of the pad, the first frame of the track (speed not yet known) included.
      ++with_ring;
      EXPECT_LT(cv::norm(r.ring_at - centre), 5.0) << "frame " << i;
    }
  }
  EXPECT_GE(narrowed, 37) << "from the second or third frame on";
  EXPECT_GE(with_ring, 36) << "the ring is refitted where the tracker expects it";

  // The pad jumps across the frame: outside the region it is not seen, the
  // track predicts, is dropped after max-predicted frames, and the whole
  // frame is searched again.
  int lost = 0, refound_at = -1;
  for (int i = 40; i < 80 && refound_at < 0; ++i) {
    const cv::Point2f centre(520.f, 100.f);
    const FrameResult r = push(h.get(), pad_at(centre, uint32_t(i)), i);
    if (r.found && cv::norm(r.at - centre) < 1.0) refound_at = i;
    else ++lost;
  }
  ASSERT_GE(refound_at, 0) << "the pad was not found again";
  EXPECT_LE(lost, 15 + 3);
}

TEST(SearchRegion, ASeekSearchesTheWholeFrameAgain) {
  auto h = harness("vglandingdetector ! vgposeestimator");
  gst_harness_set_src_caps_str(h.get(), caps_for(GST_VIDEO_FORMAT_GRAY8, 640, 480).c_str());
  for (int i = 0; i < 10; ++i) push(h.get(), pad_at({200.f, 240.f}, uint32_t(i)), i);
  ASSERT_TRUE(push(h.get(), pad_at({200.f, 240.f}, 10), 10).has_region);
  // A seek: the frames after it may show the pad anywhere.
  ASSERT_TRUE(gst_harness_push_event(h.get(), gst_event_new_flush_start()));
  ASSERT_TRUE(gst_harness_push_event(h.get(), gst_event_new_flush_stop(TRUE)));
  GstSegment segment;
  gst_segment_init(&segment, GST_FORMAT_TIME);
  ASSERT_TRUE(gst_harness_push_event(h.get(), gst_event_new_segment(&segment)));
  const FrameResult r = push(h.get(), pad_at({520.f, 120.f}, 11), 11);
  EXPECT_FALSE(r.has_region);
  EXPECT_TRUE(r.found && cv::norm(r.at - cv::Point2f(520.f, 120.f)) < 1.0) << "found at once, not after the track drops";
  // The tracker starts afresh there: the next frame's region is around it.
  const FrameResult next = push(h.get(), pad_at({520.f, 120.f}, 12), 12);
  ASSERT_TRUE(next.has_region);
  EXPECT_TRUE(next.region.contains(cv::Point(520, 120)));
}

TEST(SearchRegion, AScaleBetweenTheDetectorAndTheTrackerIsAllowedFor) {
  // The tracker sees the frames at half size: its region is in those pixels,
  // and the detector's stages scale it back to theirs.
  auto h = harness("vglandingdetector ! videoscale ! video/x-raw,width=320,height=240 ! vgposeestimator");
  gst_harness_set_src_caps_str(h.get(), caps_for(GST_VIDEO_FORMAT_GRAY8, 640, 480).c_str());
  int narrowed = 0;
  for (int i = 0; i < 20; ++i) {
    const cv::Point2f centre(200.f + 4.f * i, 240.f);
    const FrameResult r = push(h.get(), pad_at(centre, uint32_t(i)), i);
    ASSERT_TRUE(r.found) << "frame " << i;
    EXPECT_LT(cv::norm(r.at - 0.5f * centre), 1.0) << "frame " << i << " (half-size pixels)";
    if (r.has_region) {
      ++narrowed;
      EXPECT_TRUE(r.region.contains(cv::Point(0.5f * centre))) << "frame " << i;
    }
  }
  EXPECT_GE(narrowed, 17);
}

TEST(SearchRegion, TheSinkWritesIt) {
  const std::string path = std::string(g_get_tmp_dir()) + "/vguide-search-region.jsonl";
  auto h = harness(("vglandingdetector ! vgposeestimator ! vgdetectionsink location=" + path).c_str());
  gst_harness_set_src_caps_str(h.get(), caps_for(GST_VIDEO_FORMAT_GRAY8, 640, 480).c_str());
  for (int i = 0; i < 5; ++i)
    ASSERT_EQ(gst_harness_push(h.get(), make_buffer(pad_at({300.f, 240.f}, uint32_t(i)), GST_VIDEO_FORMAT_GRAY8,
                                                    GstClockTime(i) * GST_SECOND / 30)),
              GST_FLOW_OK);
  h.reset();
  FILE* f = std::fopen(path.c_str(), "r");
  ASSERT_NE(f, nullptr);
  char line[4096];
  int n = 0, with_region = 0;
  while (std::fgets(line, sizeof line, f)) {
    ++n;
    with_region += std::strstr(line, "\"search_region\": [") != nullptr;
  }
  std::fclose(f);
  std::remove(path.c_str());
  EXPECT_EQ(n, 5);
  EXPECT_GE(with_region, 3) << "every frame after the track starts";
  EXPECT_LT(with_region, 5) << "not the first frame";
}

TEST(SearchRegion, OffTheDetectorSearchesTheWholeFrame) {
  auto h = harness("vglandingdetector ! vgposeestimator search-region=false");
  gst_harness_set_src_caps_str(h.get(), caps_for(GST_VIDEO_FORMAT_GRAY8, 640, 480).c_str());
  for (int i = 0; i < 10; ++i) {
    const FrameResult r = push(h.get(), pad_at({300.f, 240.f}, uint32_t(i)), i);
    EXPECT_TRUE(r.found);
    EXPECT_FALSE(r.has_region) << "frame " << i;
  }
}

// Pipelined, frames pushed faster than the chain takes them: the tracker's
// request for "the next frame" lands on a frame up to about nine later (the
// frames in the queues and stages). The first stage moves it on by the target's motion to the
// frame it lands on, so the ring it expects is still where the pad is.
TEST(SearchRegion, PipelinedTheRegionIsMovedOnToTheFrameItLandsOn) {
  for (const char* props : {"", "pipelined=true"}) {
    auto h = harness((std::string("vglandingdetector ") + props + " ! vgposeestimator").c_str());
    gst_harness_set_src_caps_str(h.get(), caps_for(GST_VIDEO_FORMAT_GRAY8, 640, 480).c_str());
    constexpr int kFrames = 60, kAhead = 8;  // pulled 8 frames behind
    auto centre_of = [](int i) { return cv::Point2f(120.f + 7.f * float(i), 200.f + 2.f * float(i)); };
    std::vector<cv::Mat> frames;  // made first: pushed as fast as they are taken
    for (int i = 0; i < kFrames; ++i) frames.push_back(pad_at(centre_of(i), uint32_t(i)));
    int found = 0, rings = 0, near = 0, in_region = 0, late_rings = 0, late_near = 0;
    std::string missed;  // the frames without the pad, and what they had (for a failure's message)
    auto pull = [&](int i) {
      BufferPtr out(gst_harness_pull(h.get()));
      const VgAnalysisMeta* meta = out ? gst_buffer_get_vg_analysis_meta(out.get()) : nullptr;
      ASSERT_NE(meta, nullptr) << props << " frame " << i;
      gint x, y, w, hh;
      if (vg_analysis_meta_get_search_region(meta, &x, &y, &w, &hh))
        in_region += cv::Rect(x, y, w, hh).contains(cv::Point(centre_of(i))) ? 1 : 0;
      VgEllipse ring;
      if (vg_analysis_meta_get_predicted_ring(meta, &ring)) {
        const bool close = cv::norm(cv::Point2f(ring.cx, ring.cy) - centre_of(i)) < 5.0;
        ++rings;
        near += close;
        if (i >= kFrames / 2) ++late_rings, late_near += close;  // the track's speed known by then
      }
      if (vg_analysis_meta_n_detections(meta) > 0 &&
          cv::norm(cv::Point2f(vg_analysis_meta_get_detection(meta, 0)->x, vg_analysis_meta_get_detection(meta, 0)->y) -
                   centre_of(i)) < 1.0)
        ++found;
      else
        missed += " " + std::to_string(i) + " (" + std::to_string(vg_analysis_meta_n_detections(meta)) +
                  " detections, " + (vg_analysis_meta_get_search_region(meta, &x, &y, &w, &hh) ? "a region" : "no region") +
                  ")";
    };
    ASSERT_NO_FATAL_FAILURE(push_pulling_behind(h.get(), frames, kAhead, pull));
    EXPECT_EQ(found, kFrames) << props << ": missed frames" << missed;
    // From the first request on (pipelined, the frames already past the
    // first stage by then have none).
    EXPECT_GE(rings, kFrames - 12) << props;
    // Once the track's speed is known, the expected ring within 5 px of the
    // pad (which moves 7 px a frame) on every frame, however many were in
    // flight (a young track's first few depend on the threads' timing).
    EXPECT_GE(late_rings, kFrames / 2 - 2) << props;
    EXPECT_EQ(late_near, late_rings) << props;
    EXPECT_GE(near, rings / 2) << props;
    EXPECT_GE(in_region, rings) << props;
  }
}

TEST(SearchRegion, PipelinedAGrowingRingIsGrownOnToTheFrameItLandsOn) {
  // A camera descending onto the pad: the ring grows 4% a frame. The ring
  // the tracker expects is grown by the ring's own rate to the frame it
  // lands on (frames in flight: pipelined, 8 of them here), so the stages
  // refit it where it is: before, last frame's size arrived 8 frames late,
  // 27% small, past the refit's quarter.
  for (const char* props : {"", "pipelined=true"}) {
    auto h = harness((std::string("vglandingdetector ") + props + " ! vgposeestimator").c_str());
    gst_harness_set_src_caps_str(h.get(), caps_for(GST_VIDEO_FORMAT_GRAY8, 640, 480).c_str());
    constexpr int kFrames = 48, kAhead = 8;
    std::vector<vg::media::SceneParams> scenes;
    std::vector<cv::Mat> frames;
    for (int i = 0; i < kFrames; ++i) {
      scenes.push_back(pad_scene({300.f + 1.5f * float(i), 230.f + 0.5f * float(i)}, uint32_t(i),
                                 50.f * std::pow(1.04f, float(i))));
      cv::Mat gray;
      cv::cvtColor(vg::media::render_scene(scenes.back()).image, gray, cv::COLOR_BGR2GRAY);
      frames.push_back(gray);
    }
    int found = 0, late_rings = 0, late_sized = 0;
    double worst = 0;
    auto pull = [&](int i) {
      BufferPtr out(gst_harness_pull(h.get()));
      const VgAnalysisMeta* meta = out ? gst_buffer_get_vg_analysis_meta(out.get()) : nullptr;
      ASSERT_NE(meta, nullptr) << props << " frame " << i;
      found += vg_analysis_meta_n_detections(meta) > 0 ? 1 : 0;
      VgEllipse ring;
      if (i >= kFrames / 2 && vg_analysis_meta_get_predicted_ring(meta, &ring)) {
        const double truth = vg::media::scene_truth(scenes[size_t(i)]).radius_px;
        const double off = std::abs(0.25 * (ring.width + ring.height) / truth - 1.0);
        worst = std::max(worst, off);
        ++late_rings;
        late_sized += off < 0.12 ? 1 : 0;
      }
    };
    ASSERT_NO_FATAL_FAILURE(push_pulling_behind(h.get(), frames, kAhead, pull));
    std::printf("%s: %d of %d frames with the pad; the expected ring's size within %.1f%% on the last %d\n",
                *props ? props : "unpipelined", found, kFrames, 100.0 * worst, late_rings);
    EXPECT_EQ(found, kFrames) << props;
    EXPECT_GE(late_rings, kFrames / 2 - 2) << props;
    EXPECT_EQ(late_sized, late_rings) << props << ": the expected ring's size within 12% of the pad's (worst "
                                      << 100.0 * worst << "%)";
  }
}
