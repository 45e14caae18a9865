// The whole line joiner's kernels (cuda/kernels/line_ops.h) run on the CPU
// over their whole grids, in the order cuda_join.cu launches them, the
// threads of each kernel in a shuffled order (they must not depend on it),
// then unpacked as the device's copy back is (cuda/line_plan.h).
#pragma once

#include "kernels/line_ops.h"
#include "line_plan.h"
#include "scene/scene.h"

#include <opencv2/core.hpp>

#include <algorithm>
#include <numeric>
#include <random>
#include <vector>

namespace vg::cuda {

// The joiner's test scenes: pads near and far, tilted, with distractors;
// seeds 10-12 larger than the frame (a whole-frame search).
inline media::SceneParams join_scene(uint32_t seed) {
  media::SceneParams p;
  p.pattern = seed % 2 ? Pattern::Triangles : Pattern::Cross;
  p.diameter_px = seed >= 10 ? 500.f + 100.f * float(seed % 3) : 30.f + 28.f * float(seed);
  p.center = {300.4f + 3.f * float(seed), 230.6f};
  p.rotation_deg = 33.f * float(seed);
  p.tilt_deg = 6.f * float(seed % 6);
  p.tilt_axis_deg = 25.f;
  p.noise_sigma = 3.f;
  p.blur_sigma = 0.4f * float(seed % 3);
  p.distractors = 4;
  p.seed = seed;
  return p;
}

// The device's answer as its kernels leave it (before the copy back).
struct JoinRaw {
  cuda_ops::JoinHeader header{};
  std::vector<int> seg_next;
  std::vector<cuda_ops::JoinLine> out_lines;
  std::vector<cuda_ops::JoinCrossing> crossings;  // [kMaxJoinCrossings], in the threads' order
  JoinBack back() const { return JoinBack{header, seg_next.data(), out_lines.data(), crossings.data()}; }
};

inline void join_raw_on_grid(const JoinPack& pack, const cv::Mat& gray, std::mt19937& rng, JoinRaw& raw) {
  namespace ops = cuda_ops;
  const int n = pack.settings.segments, regions = pack.settings.regions;
  const size_t ns = static_cast<size_t>(n), nr = static_cast<size_t>(regions);
  const size_t nk = ns * static_cast<size_t>(ops::kMaxLineSamples);
  std::vector<float> length(ns);
  std::vector<int> rank(ns), order(ns), region_head(nr), sample_count(ns), index(ns);
  std::vector<int>& seg_next = raw.seg_next;
  seg_next.assign(ns, -7);
  std::vector<ops::JoinLine> lines(ns);
  std::vector<ops::JoinLine>& out_lines = raw.out_lines;
  out_lines.assign(ns, ops::JoinLine{});
  for (ops::JoinLine& l : lines) l.alive = 1;  // stale slots: kernel 1 clears them
  std::vector<ops::EdgeLine> edge(ns);
  std::vector<float> ts(nk);
  std::vector<ops::EdgePeak> peaks(nk);
  std::vector<ops::JoinCrossing>& crossings = raw.crossings;
  crossings.assign(static_cast<size_t>(ops::kMaxJoinCrossings), ops::JoinCrossing{});
  ops::JoinHeader& header = raw.header;
  header = ops::JoinHeader{};
  ops::JoinWork w{pack.segments.data(), pack.regions.data(), pack.settings, length.data(), rank.data(),
                  order.data(), lines.data(), seg_next.data(), region_head.data(), edge.data(),
                  sample_count.data(), ts.data(), peaks.data(), index.data(), out_lines.data(),
                  crossings.data(), &header, gray.data, int(gray.step), nullptr};
  auto shuffled = [&](long count) {
    std::vector<long> ids(static_cast<size_t>(count));
    std::iota(ids.begin(), ids.end(), 0L);
    std::shuffle(ids.begin(), ids.end(), rng);
    return ids;
  };
  auto add = [](int* p, int v) {
    const int old = *p;
    *p += v;
    return old;
  };
  for (long i : shuffled(n)) ops::join_length_at(w, int(i));
  for (long i : shuffled(n)) ops::join_rank_at(w, int(i));
  for (long r : shuffled(regions)) ops::join_group_region(w, int(r));
  if (pack.settings.refine && !gray.empty()) {
    for (int pass = 0; pass < 2; ++pass) {
      if (pass == 1)
        for (long r : shuffled(regions)) ops::join_merge_region(w, int(r), true);
      for (long i : shuffled(n)) ops::join_edge_setup_at(w, int(i), pass);
      for (long k : shuffled(long(n) * ops::kMaxLineSamples)) ops::join_edge_peak_at(w, k);
      for (long i : shuffled(n)) ops::join_refit_at(w, int(i));
    }
  }
  for (long i : shuffled(n)) ops::join_index_at(w, int(i), add);
  for (long k : shuffled(long(n) * n)) ops::join_crossing_at(w, k, add);
}

inline bool join_on_grid(const JoinPack& pack, const cv::Mat& gray, std::mt19937& rng, JoinResult& out) {
  JoinRaw raw;
  join_raw_on_grid(pack, gray, rng, raw);
  return unpack_join(pack, raw.back(), out);
}

}  // namespace vg::cuda
