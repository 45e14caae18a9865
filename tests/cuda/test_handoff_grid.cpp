// The lines' hand-off from the joiner to the matcher on the device
// (cuda/kernels/handoff_ops.h, what CudaLineRules::run_joined runs on the
// joiner's answer where it lies) over its whole grid on the CPU, the
// threads in a shuffled order, against the host's way: the joiner's answer
// unpacked, written to the analysis meta, read back as vgpatternmatcher
// reads it and packed (match_plan.h). The same lines and intersections to
// the bit, in the same order, and the line rules find the same pads from
// them, on rendered pads near and far and on whole-frame searches.
#include "join_grid.h"
#include "kernels/handoff_ops.h"
#include "match_grid.h"
#include "scene/scene.h"
#include "handoff_host.h"
#include "vision/landing_detector.h"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <cstring>
#include <numeric>
#include <random>
#include <vector>

namespace ops = vg::cuda_ops;

namespace {


// The device's hand-off on the grid: the rules' lines, intersections and counts.
struct Handed {
  std::vector<ops::MatchLine> lines;
  std::vector<ops::MatchCrossing> crossings;
  int counts[2] = {-1, -1};
};

Handed hand_off_on_grid(const vg::cuda::JoinRaw& raw, int max_lines, int frame_slot, std::mt19937& rng) {
  Handed h;
  h.lines.assign(size_t(max_lines), ops::MatchLine{-1.f, -1.f, -1.f, -1.f, -1.f, -1.f, -7});
  h.crossings.assign(size_t(ops::kMaxJoinCrossings), ops::MatchCrossing{-1.f, -1.f, -1, -1, -7});
  const ops::HandoffWork w{&raw.header,      raw.out_lines.data(), raw.crossings.data(), max_lines, frame_slot,
                           h.lines.data(),   h.crossings.data(),   h.counts};
  std::vector<int> ids(size_t(std::max(max_lines, ops::kMaxJoinCrossings)));
  std::iota(ids.begin(), ids.end(), 0);
  std::shuffle(ids.begin(), ids.end(), rng);
  for (int i : ids) {  // as handoff_kernel: every thread all three
    ops::handoff_counts_at(w, i);
    if (i < max_lines) ops::handoff_line_at(w, i);
    ops::handoff_crossing_at(w, i);
  }
  return h;
}

}  // namespace

TEST(CudaHandoffGrid, TheJoinersAnswerOnTheDeviceIsWhatTheMatcherReadsFromTheMeta) {
  gst_init(nullptr, nullptr);  // the meta's type
  const vg::LandingParams params;
  const vg::LandingDetector detector(params);
  const vg::SegmentFinder finder(params.segments);
  std::mt19937 rng(11);
  int lines = 0, crossings = 0, frame_lines = 0, pads = 0;
  for (uint32_t seed = 1; seed <= 12; ++seed) {
    cv::Mat gray;
    cv::cvtColor(vg::media::render_scene(vg::cuda::join_scene(seed)).image, gray, cv::COLOR_BGR2GRAY);
    vg::LandingResult r;
    detector.run(gray, r);
    const std::vector<vg::Segment> frame = finder.in_frame(gray);
    const std::vector<vg::Segment>* searches[] = {&r.segments, &frame};
    for (const std::vector<vg::Segment>* segments : searches) {
      const std::string where = "seed " + std::to_string(seed) + (segments == &frame ? " (frame)" : " (rings)");
      vg::cuda::JoinPack pack;
      std::string why;
      ASSERT_TRUE(vg::cuda::pack_join(*segments, r.ellipses, gray.size(), params.join, true, pack, why)) << why;
      vg::cuda::JoinRaw raw;
      vg::cuda::join_raw_on_grid(pack, gray, rng, raw);
      vg::cuda::MatchPack expected;
      ASSERT_TRUE(vg::cuda::host_way(pack, raw.back(), r.ellipses, gray.size(), params.match, expected)) << where;

      const int max_lines = int(pack.segments.size());
      const Handed h = hand_off_on_grid(raw, max_lines, pack.frame_slot, rng);
      ASSERT_EQ(h.counts[0], int(expected.lines.size())) << where;
      ASSERT_EQ(h.counts[1], int(expected.crossings.size())) << where;
      for (size_t k = 0; k < expected.lines.size(); ++k) {
        const ops::MatchLine &e = expected.lines[k], &d = h.lines[k];
        EXPECT_EQ(std::memcmp(&e, &d, sizeof e), 0)
            << where << " line " << k << ": (" << e.px << ", " << e.py << ") dir (" << e.dx << ", " << e.dy
            << ") to " << e.t1 << " region " << e.region << " / device (" << d.px << ", " << d.py << ") dir ("
            << d.dx << ", " << d.dy << ") to " << d.t1 << " region " << d.region;
        frame_lines += e.region == vg::kFrameRegion;
      }
      for (size_t i = 0; i < expected.crossings.size(); ++i) {
        const ops::MatchCrossing &e = expected.crossings[i], &d = h.crossings[i];
        EXPECT_EQ(std::memcmp(&e, &d, sizeof e), 0) << where << " intersection " << i << ": lines " << e.a << ", "
                                                   << e.b << " / device " << d.a << ", " << d.b;
      }
      lines += int(expected.lines.size());
      crossings += int(expected.crossings.size());

      // The rules on the handed-off lines, their counts the device's (as
      // run_joined gives them: the pack's own lines left empty).
      vg::cuda::MatchPack regions;
      vg::cuda::pack_match({}, {}, r.ellipses, gray.size(), params.match, regions);
      std::vector<ops::MatchScratch> scratch(regions.regions.size());
      std::vector<ops::MatchAnswer> answers(regions.regions.size());
      ops::MatchWork w{h.lines.data(), h.crossings.data(), regions.regions.data(), regions.settings,
                       gray.data,      int(gray.step),     scratch.data(),         answers.data()};
      w.counts = h.counts;
      const ops::MatchWork counted = ops::counted(w);
      for (int reg = 0; reg < int(regions.regions.size()); ++reg) ops::match_region_at(counted, reg);
      std::vector<std::vector<vg::Detection>> device;
      ASSERT_TRUE(vg::cuda::unpack_match(regions, answers.data(), device, nullptr, h.counts[1])) << where;
      const std::vector<std::vector<vg::Detection>> host = vg::cuda::match_on_grid(expected, gray, rng);
      ASSERT_EQ(device.size(), host.size()) << where;
      for (size_t reg = 0; reg < host.size(); ++reg) {
        ASSERT_EQ(device[reg].size(), host[reg].size()) << where << " region " << reg;
        for (size_t k = 0; k < host[reg].size(); ++k) {
          EXPECT_EQ(device[reg][k].center, host[reg][k].center) << where;
          EXPECT_EQ(device[reg][k].heading_deg, host[reg][k].heading_deg) << where;
          EXPECT_EQ(device[reg][k].intersections, host[reg][k].intersections) << where;
          pads += 1;
        }
      }
    }
  }
  EXPECT_GT(lines, 100);
  EXPECT_GT(crossings, 200);
  EXPECT_GT(frame_lines, 20) << "the whole frame's lines, in its region";
  EXPECT_GE(pads, 10);
}

TEST(CudaHandoffGrid, CountsPastWhatTheJoinerKeptAreCut) {
  vg::cuda::JoinRaw raw;
  raw.header.lines = 9;  // more than its 4 segments could give
  raw.header.crossings = ops::kMaxJoinCrossings + 5;
  raw.out_lines.assign(4, ops::JoinLine{});
  raw.crossings.assign(size_t(ops::kMaxJoinCrossings), ops::JoinCrossing{});
  std::mt19937 rng(2);
  // Only the counts matter here: every crossing the same pair, ranks collide.
  const ops::HandoffWork w{&raw.header, raw.out_lines.data(), raw.crossings.data(), 4, 0, nullptr, nullptr, nullptr};
  EXPECT_EQ(ops::handoff_lines(w), 4);
  EXPECT_EQ(ops::handoff_crossings(w), ops::kMaxJoinCrossings);
  raw.header.lines = -3;
  raw.header.crossings = -1;
  EXPECT_EQ(ops::handoff_lines(w), 0);
  EXPECT_EQ(ops::handoff_crossings(w), 0);
}
